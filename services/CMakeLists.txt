# Each service: a pure core library, one IDL<->core conversion file and a thin main.
# While services are being brought up, a folder without its CMakeLists.txt is skipped.
foreach(service disturb estimator planner wbc loop bag)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${service}/CMakeLists.txt)
    add_subdirectory(${service})
  endif()
endforeach()

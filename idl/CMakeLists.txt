# Messages: idl/ is the one source of truth; C++ is generated at build time by fastddsgen.
find_program(FASTDDSGEN fastddsgen REQUIRED)

set(STORK_IDL_FILES
  common
  sensor_data
  ground_truth
  joint_command
  robot_state
  swing_plan
  wbc_diagnostics
  disturbance
  disturbance_report
)

set(gen_dir ${CMAKE_CURRENT_BINARY_DIR}/stork_msgs)
file(MAKE_DIRECTORY ${gen_dir})
set(gen_sources)
foreach(name IN LISTS STORK_IDL_FILES)
  set(idl ${CMAKE_CURRENT_SOURCE_DIR}/${name}.idl)
  set(outs ${gen_dir}/${name}.h ${gen_dir}/${name}.cxx
           ${gen_dir}/${name}PubSubTypes.h ${gen_dir}/${name}PubSubTypes.cxx)
  add_custom_command(
    OUTPUT ${outs}
    COMMAND ${FASTDDSGEN} -replace -I ${CMAKE_CURRENT_SOURCE_DIR} -d ${gen_dir} ${idl}
    DEPENDS ${idl} ${CMAKE_CURRENT_SOURCE_DIR}/common.idl
    COMMENT "fastddsgen ${name}.idl"
    VERBATIM)
  list(APPEND gen_sources ${gen_dir}/${name}.cxx ${gen_dir}/${name}PubSubTypes.cxx)
endforeach()

add_library(stork_msgs STATIC ${gen_sources})
# Generated code is not ours to fix: no warnings for it, and its headers are system headers.
target_compile_options(stork_msgs PRIVATE -w)
target_include_directories(stork_msgs SYSTEM PUBLIC ${gen_dir} ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(stork_msgs PUBLIC fastcdr fastrtps)

# The IDL text of every type, for the recorder's MCAP schema records (self-contained per type).
set(STORK_IDL_DIR ${CMAKE_CURRENT_SOURCE_DIR} CACHE INTERNAL "")

# ---- stork_simbody_model (owner: dynamics/model developer) ----------------------------------
# Simbody model of a URDF robot, shared by the simulator and the dynamics tests (as an oracle).
add_library(stork_simbody_model STATIC simbody_model.cc)
target_include_directories(stork_simbody_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(stork_simbody_model SYSTEM PUBLIC ${Simbody_INCLUDE_DIR})
target_link_libraries(stork_simbody_model
  PUBLIC ${Simbody_LIBRARIES} Eigen3::Eigen
  PRIVATE urdfdom::urdfdom_model stork_warnings)
# ---- end stork_simbody_model ----------------------------------------------------------------

# ---- stork_simbody_model (owner: dynamics/model developer) ----------------------------------
# Simbody model of a URDF robot, shared by the simulator and the dynamics tests (as an oracle).
add_library(stork_simbody_model STATIC simbody_model.cc)
target_include_directories(stork_simbody_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(stork_simbody_model SYSTEM PUBLIC ${Simbody_INCLUDE_DIR})
target_link_libraries(stork_simbody_model
  PUBLIC ${Simbody_LIBRARIES} Eigen3::Eigen
  PRIVATE urdfdom::urdfdom_model stork_model stork_warnings)
# Debian's Simbody is built without NDEBUG, and SimTKcommon's StateImpl.h changes the layout of
# CacheEntryInfo under NDEBUG; inline copies compiled with -DNDEBUG (CMake Release) crash inside
# realizeTopology(). Everything that includes <Simbody.h> must be compiled without NDEBUG, so the
# option is PUBLIC here, on the one library every Simbody user links.
target_compile_options(stork_simbody_model PUBLIC -UNDEBUG)
# ---- end stork_simbody_model ----------------------------------------------------------------

# ---- stork_sim_core (owner: simulator developer) --------------------------------------------
# The simulator core: no middleware. stork-sim's main (sim/main.cc) wires it to DDS.
add_library(stork_sim_core STATIC
  sim_config.cc
  contact_forces.cc
  integrator.cc
  survival.cc
  safe_mode.cc
  simulator.cc)
target_include_directories(stork_sim_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(stork_sim_core
  PUBLIC stork_simbody_model ${Simbody_LIBRARIES} stork_types stork_config Eigen3::Eigen
  PRIVATE urdfdom::urdfdom_model stork_warnings)
# -UNDEBUG comes PUBLIC from stork_simbody_model (see there).
# ---- end stork_sim_core ---------------------------------------------------------------------

# ---- stork-sim process (owner: DDS developer) -----------------------------------------------
# The thin DDS shell around stork_sim_core: sim/main.cc and the IDL <-> core conversions.
if(TARGET stork_sim_core)
  add_library(stork_sim_conversions STATIC sim_conversions.cc)
  target_link_libraries(stork_sim_conversions
    PUBLIC stork_sim_core stork_dds
    PRIVATE stork_warnings)
  add_executable(stork-sim main.cc)
  target_compile_definitions(stork-sim PRIVATE
    STORK_SOURCE_DIR="${STORK_SOURCE_DIR}" STORK_URDF="${STORK_URDF}")
  target_link_libraries(stork-sim PRIVATE
    stork_sim_conversions stork_sim_core stork_dds stork_config stork_log stork_rt CLI11::CLI11
    stork_warnings)
endif()
# ---- end stork-sim process ------------------------------------------------------------------

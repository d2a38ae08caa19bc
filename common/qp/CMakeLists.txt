# stork_qp: dense convex QP (Goldfarb-Idnani dual active set) and the hierarchical QP cascade.
add_library(stork_qp STATIC
  dense_qp.cc
  hierarchical_qp.cc
  qp_residuals.cc)
target_include_directories(stork_qp PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(stork_qp PUBLIC Eigen3::Eigen PRIVATE stork_warnings)

# bench_qp: TP-MPC-shaped dense QP (with Clp as the reference) and a WBC-shaped hierarchy.
find_package(PkgConfig REQUIRED)
pkg_check_modules(STORK_CLP REQUIRED IMPORTED_TARGET clp)
add_executable(bench_qp bench_qp.cc)
target_link_libraries(bench_qp PRIVATE stork_qp PkgConfig::STORK_CLP stork_warnings)

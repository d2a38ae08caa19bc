# common/qp: dense QP, hierarchical QP and the Maros-Meszaros set (with Clp as the reference).
find_package(PkgConfig REQUIRED)
pkg_check_modules(STORK_CLP REQUIRED IMPORTED_TARGET clp)

foreach(name dense_qp hierarchical_qp maros_meszaros)
  add_executable(test_${name} unit/test_${name}.cc)
  target_link_libraries(test_${name} PRIVATE Catch2::Catch2WithMain stork_qp stork_test_support
                        stork_warnings)
  catch_discover_tests(test_${name} TEST_PREFIX "qp:")
endforeach()
target_link_libraries(test_maros_meszaros PRIVATE PkgConfig::STORK_CLP)

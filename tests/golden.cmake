# Golden replay (owner: experiments developer; docs/experiments.md): the committed recording in
# tests/data/golden/ must be reproduced bit for bit by the estimator, planner and WBC cores.
# `test_golden_replay --refresh` (deploy/stork golden refresh) rewrites it on purpose.
if(TARGET stork_loop AND TARGET stork_mcap AND TARGET stork_bag_core AND TARGET stork_dds)
  add_executable(test_golden_replay integration/test_golden_replay.cc)
  target_link_libraries(test_golden_replay PRIVATE
    stork_loop stork_dds stork_msgs stork_bag_core stork_mcap stork_test_support Catch2::Catch2
    stork_warnings)
  catch_discover_tests(test_golden_replay PROPERTIES TIMEOUT 300)
endif()

# `deploy/stork experiment stalls` on a small set: argument errors, summary.json / report.md.
if(TARGET stork-loop)
  add_test(NAME "experiment stalls: bad arguments exit 2 naming them; summary.json counts every run"
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/experiments/stalls_check.sh ${STORK_SOURCE_DIR} ${CMAKE_BINARY_DIR})
  set_tests_properties("experiment stalls: bad arguments exit 2 naming them; summary.json counts every run"
                       PROPERTIES TIMEOUT 120)
endif()

# ---- fuzz smoke test (docs/robustness.md) ------------------------------------------------------
# Runs tests/fuzz/run_fuzzers.sh: a separate clang build (libFuzzer, ASan, UBSan) of the config,
# URDF and MCAP fuzz targets in <build>/fuzz, then each target for STORK_FUZZ_SECONDS seconds (all
# three at once; default 60 when CI=true, else 10). Fails on any crash, leak, timeout or sanitizer
# report and prints the reproducer. Needs clang-14 and libclang-rt-14-dev (deploy/debian-packages.txt).
find_program(STORK_FUZZ_CLANGXX clang++-14)
if(STORK_FUZZ_CLANGXX)
  add_test(NAME fuzz_smoke
    COMMAND bash -c [[
      d="${STORK_FUZZ_SECONDS:-}"
      if [ -z "$d" ]; then if [ "${CI:-}" = true ]; then d=60; else d=10; fi; fi
      exec "$0" "$d"
    ]] ${STORK_SOURCE_DIR}/tests/fuzz/run_fuzzers.sh)
  set_tests_properties(fuzz_smoke PROPERTIES
    ENVIRONMENT "STORK_FUZZ_BUILD_DIR=${CMAKE_BINARY_DIR}/fuzz;STORK_FUZZ_CXX=${STORK_FUZZ_CLANGXX}"
    TIMEOUT 900 LABELS fuzz)
else()
  message(STATUS "clang++-14 not found: the fuzz_smoke test is not registered")
endif()

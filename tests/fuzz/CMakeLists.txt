# libFuzzer targets of Stork's input parsers (docs/robustness.md). A standalone project, built with
# clang and -fsanitize=fuzzer,address,undefined, apart from the normal build:
#
#   cmake -S tests/fuzz -B build-fuzz -DCMAKE_CXX_COMPILER=clang++-14 && cmake --build build-fuzz
#   tests/fuzz/run_fuzzers.sh 60          # configures, builds and runs all three
#
# It compiles only the parsers under test and what they call (no Fast DDS, no Simbody), from the
# source files of their libraries; the lists below follow the libraries' CMakeLists.txt.
cmake_minimum_required(VERSION 3.22)
project(stork_fuzz LANGUAGES CXX)

if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "tests/fuzz needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++-14")
endif()
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

get_filename_component(STORK_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(urdfdom REQUIRED)
find_package(zstd REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)

# Assertions stay on (RelWithDebInfo defines NDEBUG): an Eigen or library assertion is a finding.
string(REPLACE "-DNDEBUG" "" CMAKE_CXX_FLAGS_RELWITHDEBINFO "${CMAKE_CXX_FLAGS_RELWITHDEBINFO}")

# Sanitizers on everything compiled here; libFuzzer's main only on the fuzz targets. Any UB report
# aborts, so libFuzzer records it as a crash with a reproducer.
set(sanitize -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
add_library(fuzz_flags INTERFACE)
target_compile_options(fuzz_flags INTERFACE ${sanitize} -fsanitize=fuzzer-no-link -Wall -Wextra)
target_link_options(fuzz_flags INTERFACE ${sanitize})

# --- the code under test (instrumented) --------------------------------------------------------
add_library(fuzz_config_loaders STATIC
  ${STORK_ROOT}/common/config/config.cc
  ${STORK_ROOT}/sim/sim_config.cc
  ${STORK_ROOT}/services/estimator/estimator_config.cc
  ${STORK_ROOT}/services/planner/planner_config.cc
  ${STORK_ROOT}/services/planner/tpmpc.cc
  ${STORK_ROOT}/services/planner/hold_reference.cc
  ${STORK_ROOT}/common/qp/dense_qp.cc)
target_include_directories(fuzz_config_loaders PUBLIC
  ${STORK_ROOT}/common ${STORK_ROOT} ${STORK_ROOT}/services/estimator
  ${STORK_ROOT}/services/planner)
target_link_libraries(fuzz_config_loaders PUBLIC yaml-cpp Eigen3::Eigen fuzz_flags)
# The WBC's loader, once the WBC has landed.
if(EXISTS ${STORK_ROOT}/services/wbc/wbc_config.cc)
  target_sources(fuzz_config_loaders PRIVATE ${STORK_ROOT}/services/wbc/wbc_config.cc)
  target_include_directories(fuzz_config_loaders PUBLIC ${STORK_ROOT}/services/wbc)
  target_compile_definitions(fuzz_config_loaders PUBLIC STORK_FUZZ_HAVE_WBC=1)
endif()

add_library(fuzz_model STATIC ${STORK_ROOT}/common/model/model.cc ${STORK_ROOT}/common/model/urdf_checks.cc
  ${STORK_ROOT}/common/dynamics/dynamics.cc)
target_include_directories(fuzz_model PUBLIC ${STORK_ROOT}/common)
target_link_libraries(fuzz_model PUBLIC urdfdom::urdfdom_model Eigen3::Eigen fuzz_flags)

add_library(fuzz_mcap_lib STATIC
  ${STORK_ROOT}/services/bag/crc32.cc
  ${STORK_ROOT}/services/bag/mcap_types.cc
  ${STORK_ROOT}/services/bag/mcap_compression.cc
  ${STORK_ROOT}/services/bag/mcap_writer.cc
  ${STORK_ROOT}/services/bag/mcap_reader.cc
  ${STORK_ROOT}/services/bag/mcap_recover.cc)
target_include_directories(fuzz_mcap_lib PUBLIC ${STORK_ROOT}/services/bag)
target_link_libraries(fuzz_mcap_lib PUBLIC fuzz_flags PRIVATE zstd::libzstd_shared PkgConfig::LZ4)

# --- fuzz targets ------------------------------------------------------------------------------
foreach(name fuzz_config fuzz_urdf fuzz_mcap)
  add_executable(${name} ${name}.cc)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()
target_link_libraries(fuzz_config PRIVATE fuzz_config_loaders)
target_link_libraries(fuzz_urdf PRIVATE fuzz_model urdfdom::urdfdom_model)
target_include_directories(fuzz_urdf PRIVATE ${STORK_ROOT}/common)
target_link_libraries(fuzz_mcap PRIVATE fuzz_mcap_lib)

# Writes the MCAP seeds of corpus/mcap/ (run by hand when the format changes; the seeds are
# committed): make_mcap_seeds OUTDIR
add_executable(make_mcap_seeds make_mcap_seeds.cc)
target_link_libraries(make_mcap_seeds PRIVATE fuzz_mcap_lib)

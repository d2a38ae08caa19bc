cmake_minimum_required(VERSION 3.22)
project(stork VERSION 0.1.0 LANGUAGES CXX)

# Release by default: the controllers have 1 kHz budgets.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
# Every executable (processes, tests, benchmarks) lands in build/bin, where deploy/stork finds it.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(STORK_WARNINGS_AS_ERRORS "Treat warnings in Stork's own code as errors" OFF)
option(STORK_BUILD_TESTS "Build the tests" ON)
option(STORK_BUILD_BENCH "Build the benchmarks" ON)

# Warnings apply to Stork's own targets through this interface library; generated code opts out.
add_library(stork_warnings INTERFACE)
target_compile_options(stork_warnings INTERFACE -Wall -Wextra -Wpedantic)
if(STORK_WARNINGS_AS_ERRORS)
  target_compile_options(stork_warnings INTERFACE -Werror)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(Simbody 3.7 REQUIRED CONFIG)
find_package(urdfdom REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(Threads REQUIRED)

# Where the shipped robot and configs live, for defaults and tests.
set(STORK_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})
set(STORK_URDF ${CMAKE_CURRENT_SOURCE_DIR}/sim/models/stork_biped.urdf)

add_subdirectory(idl)
add_subdirectory(common)
add_subdirectory(sim)
add_subdirectory(services)

if(STORK_BUILD_TESTS)
  find_package(Catch2 2 REQUIRED)
  include(CTest)
  include(Catch)
  enable_testing()
  add_subdirectory(tests)
endif()
if(STORK_BUILD_BENCH)
  add_subdirectory(bench)
endif()

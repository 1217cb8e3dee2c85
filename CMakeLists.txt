cmake_minimum_required(VERSION 3.22)
project(mapless VERSION 0.1.0 LANGUAGES CXX)

# Mapless multi-robot exploration with deep reinforcement learning over DDS.
# One library target per folder; thin executables; tests under BUILD_TESTING.

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Every executable in build/bin, so that `mapless launch` finds mapless-sim and mapless-agent beside it.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# Tuning for the CPU that builds (AVX2/AVX-512 and FMA for Eigen): about 2.5x faster training here.
# Off for cross builds and for binaries meant to run on other machines.
if(CMAKE_CROSSCOMPILING)
  set(_mapless_native_default OFF)
else()
  set(_mapless_native_default ON)
endif()
option(MAPLESS_NATIVE "Compile for the building machine's CPU (-march=native)" ${_mapless_native_default})
if(MAPLESS_NATIVE)
  add_compile_options(-march=native)
endif()

# Sanitizer builds (deploy/sanitize.sh): every target instrumented.
set(MAPLESS_SANITIZE "" CACHE STRING "Sanitizers for every target: address,undefined or thread (empty: none)")
if(MAPLESS_SANITIZE)
  # Line tables are all a sanitizer's stack trace needs, and compile a sixth faster than full -g.
  add_compile_options(-fsanitize=${MAPLESS_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all
                      $<IF:$<CXX_COMPILER_ID:Clang>,-gline-tables-only,-g1>)
  add_link_options(-fsanitize=${MAPLESS_SANITIZE})
endif()
# libFuzzer targets in tests/fuzz (clang only); the libraries get coverage instrumentation.
option(MAPLESS_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
if(MAPLESS_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "MAPLESS_FUZZ needs clang (CXX=clang++-14); this is ${CMAKE_CXX_COMPILER_ID}")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# The agent alone, for inference on a robot's board (deploy/build-aarch64.sh): the exploration
# module, the policy and the DDS agent; no simulator, trainer, CLI, benchmark or DDS test tools.
option(MAPLESS_AGENT_ONLY "Build only mapless-agent and its unit tests" OFF)

include(CTest)

find_package(Protobuf REQUIRED)
# CLI11 (command lines) is header-only: found by its header, which serves the cross build too.
find_path(MAPLESS_CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)
add_library(mapless_cli11 INTERFACE)
target_include_directories(mapless_cli11 SYSTEM INTERFACE $<BUILD_INTERFACE:${MAPLESS_CLI11_INCLUDE_DIR}>)
if(NOT MAPLESS_AGENT_ONLY)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(YAMLCPP REQUIRED IMPORTED_TARGET yaml-cpp)
  find_package(PNG REQUIRED)
  find_package(nlohmann_json 3.10 REQUIRED)  # JSON written and read by the CLI and the benchmarks
endif()

# Warnings for our own targets only (generated code is compiled without them).
add_library(mapless_warnings INTERFACE)
# -Wno-maybe-uninitialized: GCC 12 false positives inside Eigen's AVX-512 kernels.
target_compile_options(mapless_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
  $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)

add_subdirectory(idl)
add_subdirectory(common)
add_subdirectory(agent)
if(NOT MAPLESS_AGENT_ONLY)
  add_subdirectory(simulator)
  add_subdirectory(trainer)
  add_subdirectory(view)
endif()
add_subdirectory(dds)
if(NOT MAPLESS_AGENT_ONLY)
  add_subdirectory(cli)
  option(MAPLESS_PYTHON "Build the Python module when pybind11 and Debian's Python with numpy are found" ON)
  if(MAPLESS_PYTHON)
    add_subdirectory(python)
  endif()
endif()

include(cmake/MaplessInstall.cmake)

if(BUILD_TESTING)
  add_subdirectory(tests)
endif()

# `cmake --install`: the agent, its profiles and the deploy assets for a robot (deploy/robot/).
include(GNUInstallDirs)
install(TARGETS mapless-agent RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY deploy/profiles/ DESTINATION ${CMAKE_INSTALL_DATADIR}/mapless/profiles)
install(DIRECTORY deploy/robot/ DESTINATION ${CMAKE_INSTALL_DATADIR}/mapless/robot)

cmake_minimum_required(VERSION 3.20)
# The whole tree: the core package (cpp/tablegrasp, its own CMake project), the command-line tool,
# examples, tests and benchmarks.
project(tablegrasp_tree LANGUAGES CXX)

# Release unless the user chose a build type.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")

option(TABLEGRASP_BUILD_TESTS "Build the GoogleTest suite" ON)
option(TABLEGRASP_BUILD_BENCH "Build the Google Benchmark suite" ON)
option(TABLEGRASP_NATIVE "Optimize for this machine's CPU (-march=native)" OFF)
option(TABLEGRASP_BUILD_PYTHON "Build the Python module (needs pybind11-dev and python3-dev)" ON)
option(TABLEGRASP_BUILD_ROS "Build the ROS node and `tablegrasp to-bag` when Debian's ROS 1 is present" ON)
option(TABLEGRASP_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer (scripts/sanitize)" OFF)
option(TABLEGRASP_BUILD_FUZZ "Build the libFuzzer targets (clang; scripts/fuzz)" OFF)
option(TABLEGRASP_WITH_PCL "Compare against PCL in the benchmarks (never needed by the library)" OFF)

find_package(CLI11 REQUIRED)
if(TABLEGRASP_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
endif()
if(TABLEGRASP_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()

# Every error is fatal (-fno-sanitize-recover): a test that trips a sanitizer fails.
if(TABLEGRASP_SANITIZE)
  set(sanitize_flags -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_compile_options(${sanitize_flags})
  add_link_options(${sanitize_flags})
endif()

# The fuzz targets' build: every library instrumented for coverage and checked by ASan and UBSan.
if(TABLEGRASP_BUILD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "TABLEGRASP_BUILD_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++-14")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

if(TABLEGRASP_NATIVE)
  add_compile_options(-march=native)
endif()

add_subdirectory(cpp/tablegrasp)
if(TABLEGRASP_BUILD_ROS)
  add_subdirectory(ros)  # before apps: the CLI's to-bag links its bag writer
endif()
add_subdirectory(apps)
add_subdirectory(examples)

if(TABLEGRASP_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(TABLEGRASP_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(TABLEGRASP_BUILD_BENCH)
  add_subdirectory(bench)
endif()

if(TABLEGRASP_BUILD_PYTHON)
  add_subdirectory(python)
endif()

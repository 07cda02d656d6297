cmake_minimum_required(VERSION 3.22)
# Build time on two cores. RelWithDebInfo keeps line tables only (-g1): backtraces, perf and the
# sanitizers still name file and line, and full -g cost a fifth of the compile time. Set before
# project(), so a cache given on the command line still wins.
set(CMAKE_CXX_FLAGS_RELWITHDEBINFO_INIT "-O2 -g1 -DNDEBUG")
set(CMAKE_C_FLAGS_RELWITHDEBINFO_INIT "-O2 -g1 -DNDEBUG")
project(datethin
  VERSION 0.1.0
  DESCRIPTION "Motion stack for a Medjool date thinning robot: DDS services, bunch model, perception, learned TDMP"
  LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

# Unity sources (up to 8 files of a target compiled as one): the headers every room shares (Cyclone,
# spdlog, nlohmann-json, CLI11, Eigen, OpenCV, GoogleTest) are parsed and their templates
# instantiated once per batch, not once per file. -DCMAKE_UNITY_BUILD=OFF builds file by file.
if(NOT DEFINED CMAKE_UNITY_BUILD)
  set(CMAKE_UNITY_BUILD ON)
endif()

# Every program lands in build/bin, every library in build/lib.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

option(DATETHIN_WERROR "Treat warnings as errors (CI sets this)" OFF)
option(DATETHIN_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(DATETHIN_BUILD_TESTS "Build unit and topic-level tests" ON)
option(DATETHIN_BUILD_BENCH "Build benchmarks under bench/" ON)
option(DATETHIN_BUILD_FUZZ "Build the libFuzzer targets under fuzz/ (clang; the fuzz preset) instead of services" OFF)
option(DATETHIN_TSAN "Build with ThreadSanitizer (the tsan preset: only DDS-free libraries and their threaded tests)" OFF)

include(cmake/DatethinOptions.cmake)

find_package(CycloneDDS REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(nlohmann_json 3 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

# The contract first: every other room depends on the generated topic types.
add_subdirectory(idl)

# Each folder under common/ and services/ is one room with its own CMakeLists.txt.
# Discovered, so a new library or service needs no edit here.
datethin_add_rooms(${CMAKE_SOURCE_DIR}/common)
if(DATETHIN_BUILD_FUZZ)
  # The fuzz build: the libraries and the fuzz targets only (build the `fuzzers` target).
  enable_testing()
  add_subdirectory(fuzz)
  return()
endif()
datethin_add_rooms(${CMAKE_SOURCE_DIR}/services)

if(DATETHIN_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()

if(DATETHIN_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(EXISTS ${CMAKE_SOURCE_DIR}/bench/CMakeLists.txt)
    add_subdirectory(bench)
  endif()
endif()

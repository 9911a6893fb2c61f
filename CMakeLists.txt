cmake_minimum_required(VERSION 3.18)
project(SkinMesh VERSION 0.1.0 LANGUAGES CXX)

# Release by default: the mesher and the benchmarks are meaningless at -O0.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")

option(SKINMESH_BUILD_TESTS "Build the GoogleTest suites" ON)
option(SKINMESH_WERROR "Treat warnings in SkinMesh's own code as errors" OFF)
option(SKINMESH_FUZZ "Build only the molecule readers and their libFuzzer targets (tests/fuzz; clang)" OFF)

# Warnings apply to our targets only; third-party headers are included as SYSTEM.
add_library(skinmesh_warnings INTERFACE)
target_compile_options(skinmesh_warnings INTERFACE -Wall -Wextra -Wpedantic $<$<CXX_COMPILER_ID:GNU>:-Wshadow=local>)
if(SKINMESH_WERROR)
  target_compile_options(skinmesh_warnings INTERFACE -Werror)
endif()

find_package(CGAL REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(ZLIB REQUIRED)
find_package(CLI11 CONFIG QUIET)
find_package(nlohmann_json 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(tsl-robin-map REQUIRED)

set(SKINMESH_SHARED_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared" CACHE PATH
    "Folder with the shared molecules (data/molecules) used by tests and benchmarks")

if(SKINMESH_FUZZ)
  # The readers alone, instrumented for libFuzzer and checked by ASan and UBSan; the meshers
  # are not needed to fuzz them. UBSan reports stay recoverable so that tests/fuzz/ubsan.supp
  # can silence third-party headers; the targets halt on every other report.
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SKINMESH_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  add_subdirectory(grid)
  add_subdirectory(io)
  add_subdirectory(tests/fuzz)
  return()
endif()

add_subdirectory(grid)
add_subdirectory(io)
add_subdirectory(surface)
add_subdirectory(volume)
add_subdirectory(apps)
add_subdirectory(examples/apbs)

if(SKINMESH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

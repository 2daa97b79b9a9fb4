cmake_minimum_required(VERSION 3.25)
project(facefarm VERSION 0.1.0 LANGUAGES CXX)

# One build for the whole tool; Release unless the user asks otherwise, because
# every render test and benchmark is meaningless in an unoptimised build.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(FACEFARM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(FACEFARM_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
# Reliability builds (README "Guarantees"): the whole suite under ASan + UBSan
# (scripts/test-sanitizers), and libFuzzer targets of every input reader (scripts/fuzz).
option(FACEFARM_SANITIZE "Build everything with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(FACEFARM_FUZZ "Build the libFuzzer targets in tests/fuzz (needs clang; implies ASan + UBSan)" OFF)

# Dependencies: Debian packages only (see README "Dependencies").
# OpenSubdiv's and OpenImageIO's CMake configs are broken in Debian 12, hence
# find_library / pkg-config for those two.
find_package(PkgConfig REQUIRED)
find_package(embree 3 REQUIRED)
# OpenImageIO only in the tests (reading what facefarm writes): linked into the render
# process it loads ~250 shared libraries at start, ~0.5 s CPU per farm task.
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
find_package(PNG REQUIRED)
find_package(Freetype REQUIRED)
find_package(OpenEXR REQUIRED)
find_package(TBB REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json REQUIRED)
find_library(OSD_CPU osdCPU REQUIRED)
find_path(OSD_INCLUDE opensubdiv/version.h REQUIRED)

add_compile_options(-Wall -Wextra -Wno-unused-parameter)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_compile_options(-Wno-restrict)  # a g++ 12 false positive; clang has no such warning
endif()
if(FACEFARM_SANITIZE OR FACEFARM_FUZZ)
  # Any UB report fails the run (no recovery), with full stacks.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()
if(FACEFARM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "FACEFARM_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++-14)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

add_subdirectory(anim)
add_subdirectory(renderer)

if(FACEFARM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(FACEFARM_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

cmake_minimum_required(VERSION 3.25)
project(regard VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "3D eye-tracking studies and Attention Textures")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(REGARD_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(REGARD_BUILD_TESTS "Build the unit and integration tests" ON)
option(REGARD_BUILD_BENCH "Build the Google Benchmark programs" ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(Dependencies)
include(RegardTargets)

if(REGARD_BUILD_TESTS)
  enable_testing()
  include(GoogleTest)
  add_subdirectory(tests/support)
endif()

# Layers, left to right in DESIGN.md: a layer only links layers to its left.
add_subdirectory(core)
add_subdirectory(ingest)
add_subdirectory(fixations)
add_subdirectory(scene)
add_subdirectory(gaze)
add_subdirectory(app)
if(REGARD_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(REGARD_BUILD_TESTS)
  add_subdirectory(tests)
endif()

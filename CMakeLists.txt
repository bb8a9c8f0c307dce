cmake_minimum_required(VERSION 3.25)
project(Fabrica VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FABRICA_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FABRICA_BUILD_TESTS "Build the GoogleTest suites" ON)
option(FABRICA_BUILD_BENCH "Build the benchmarks in bench/" ON)
option(FABRICA_FUZZ "Build the libFuzzer targets of tests/fuzz/ (clang; scripts/fuzz.sh)" OFF)

include(cmake/FabricaOptions.cmake)

find_package(Threads REQUIRED)
find_package(glm REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# Modules, in dependency order: everything leans on illustrate/, the core.
add_subdirectory(illustrate)
add_subdirectory(extract)
add_subdirectory(glrender)
add_subdirectory(exporters)
add_subdirectory(cli)

if(FABRICA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FABRICA_BUILD_TESTS OR FABRICA_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(FABRICA_BUILD_BENCH)
  add_subdirectory(bench)
endif()

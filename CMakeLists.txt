cmake_minimum_required(VERSION 3.20)
project(acerac VERSION 0.1.0 LANGUAGES CXX)

set(ACERAC_MASTER_PROJECT OFF)
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
    set(ACERAC_MASTER_PROJECT ON)
endif()

option(ACERAC_BUILD_TESTS "Build the Catch2 test suite" ${ACERAC_MASTER_PROJECT})
option(ACERAC_BUILD_BENCH "Build the benchmark programs" ${ACERAC_MASTER_PROJECT})
option(ACERAC_WERROR "Treat compiler warnings as errors" OFF)
option(ACERAC_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(AceracWarnings)
include(AceracDependencies)

# Where the CLI finds its default config files when run from the build tree.
set(ACERAC_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})

add_subdirectory(acerac)
add_subdirectory(envs)
add_subdirectory(baselines)
add_subdirectory(experiments)

if(ACERAC_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
endif()

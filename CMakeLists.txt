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
option(ACERAC_FUZZERS "Build libFuzzer targets of the readers (clang; tests/robust/fuzz)" OFF)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Position-independent code everywhere: the core libraries are shared, and one precompiled LibTorch
# header is reused by every target, which needs the same code-model flags in all of them.
add_compile_options(-fPIC)
if(ACERAC_FUZZERS)
    if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
        message(FATAL_ERROR "ACERAC_FUZZERS needs clang (the `fuzz` preset)")
    endif()
    # Coverage for libFuzzer in everything the fuzzers link.
    add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
    add_link_options(-fsanitize=address,undefined)
endif()
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(GNUInstallDirs)
include(AceracWarnings)
include(AceracDependencies)
include(AceracComponents)
include(AceracForwardingHeaders)

# Where the CLI finds its default config files when run from the build tree.
set(ACERAC_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})

add_subdirectory(acerac)
add_subdirectory(envs)
add_subdirectory(baselines)
acerac_define_components()  # every algorithm and env folder above has registered itself
add_subdirectory(experiments)

# The CMake package an installed acerac provides: find_package(acerac) gives acerac::core and
# acerac_add_plugin() (cmake/AceracPlugin.cmake; docs/extending.md#out-of-tree-plugins).
include(CMakePackageConfigHelpers)
set(ACERAC_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/acerac)
install(EXPORT acerac-targets NAMESPACE acerac:: DESTINATION ${ACERAC_CMAKE_DIR})
configure_package_config_file(cmake/aceracConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/aceracConfig.cmake INSTALL_DESTINATION ${ACERAC_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/aceracConfigVersion.cmake
    COMPATIBILITY SameMinorVersion)
# A complete out-of-tree algorithm to start from (docs/extending.md#writing-the-agent).
install(DIRECTORY tests/install/toy_plugin/ DESTINATION ${CMAKE_INSTALL_DATADIR}/acerac/examples/toy_plugin)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/aceracConfig.cmake
    ${CMAKE_CURRENT_BINARY_DIR}/aceracConfigVersion.cmake cmake/AceracPlugin.cmake
    DESTINATION ${ACERAC_CMAKE_DIR})

if(ACERAC_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
endif()
if(ACERAC_FUZZERS)
    add_subdirectory(tests/robust/fuzz)
endif()

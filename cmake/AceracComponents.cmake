# How algorithms and environments join the build: each folder calls one function, and everything
# that runs agents or envs (the acerac program, tests, benchmarks) links `acerac::components`,
# which holds every registered component whole (their static registrations would otherwise be
# dropped by the linker, as nothing names them).

# acerac_register_component(target): links `target` (a static library whose sources register envs
# or agents) into acerac::components.
function(acerac_register_component target)
    set_property(GLOBAL APPEND PROPERTY ACERAC_COMPONENTS ${target})
endfunction()

# acerac_add_agent(NAME name SOURCES ... [TESTS ...] [LIBS ...])
#   The algorithm `name` in the folder that calls it: a library of SOURCES (one of which has
#   ACERAC_REGISTER_AGENT("name", ...)), its per-env defaults in ./configs/<Env>.ini, and its
#   Catch2 TESTS built into the test binary test_<name>.
function(acerac_add_agent)
    cmake_parse_arguments(A "" "NAME" "SOURCES;TESTS;LIBS" ${ARGN})
    if(NOT A_NAME OR NOT A_SOURCES)
        message(FATAL_ERROR "acerac_add_agent needs NAME and SOURCES")
    endif()
    set(target acerac_agent_${A_NAME})
    add_library(${target} STATIC ${A_SOURCES})
    add_library(acerac::agent_${A_NAME} ALIAS ${target})
    target_link_libraries(${target} PUBLIC acerac::agent acerac::noise ${A_LIBS})
    target_compile_definitions(${target} PRIVATE
        ACERAC_AGENT_CONFIG_DIR="${CMAKE_CURRENT_SOURCE_DIR}/configs")
    acerac_use_torch_pch(${target})
    acerac_set_warnings(${target})
    acerac_register_component(${target})
    if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/configs)
        install(DIRECTORY configs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/acerac/configs/${A_NAME}
                OPTIONAL)
    endif()
    if(A_TESTS)
        list(TRANSFORM A_TESTS PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
        set_property(GLOBAL APPEND PROPERTY ACERAC_AGENT_TEST_NAMES ${A_NAME})
        set_property(GLOBAL PROPERTY ACERAC_AGENT_TESTS_${A_NAME} ${A_TESTS})
    endif()
endfunction()

# acerac_define_components(): after every folder has been added, defines acerac::components.
function(acerac_define_components)
    get_property(components GLOBAL PROPERTY ACERAC_COMPONENTS)
    add_library(acerac_components INTERFACE)
    add_library(acerac::components ALIAS acerac_components)
    # What runs the components needs the whole core too (the trainer, the run files).
    target_link_libraries(acerac_components INTERFACE acerac::core)
    foreach(c IN LISTS components)
        target_link_libraries(acerac_components INTERFACE "$<LINK_LIBRARY:WHOLE_ARCHIVE,${c}>")
    endforeach()
endfunction()

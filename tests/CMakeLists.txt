include(Catch)  # catch_discover_tests (Debian's catch2 package)

# One Catch2 main shared by every test binary.
add_library(acerac_catch_main OBJECT catch_main.cpp)
target_link_libraries(acerac_catch_main PUBLIC Catch2::Catch2)

# acerac_add_test(name SOURCES ... LIBS ...): a Catch2 binary registered with ctest. Tests tagged
# [.slow] (or any hidden tag) are skipped by ctest; run them from the benchmarks.
function(acerac_add_test name)
    cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
    add_executable(${name} ${T_SOURCES} $<TARGET_OBJECTS:acerac_catch_main>)
    target_link_libraries(${name} PRIVATE Catch2::Catch2 ${T_LIBS})
    target_compile_definitions(${name} PRIVATE
        ACERAC_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
        ACERAC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    # Torch tests share the core's precompiled LibTorch headers (most of their compile time).
    foreach(lib acerac::components acerac::core)
        if(lib IN_LIST T_LIBS)
            acerac_use_torch_pch(${name})
            break()
        endif()
    endforeach()
    acerac_set_warnings(${name})
    # Every Catch2 case is its own ctest test, so CI names the case that failed. A case whose
    # name the discovery cannot pass back (a ';' splits it into CMake list items) would run no
    # test and exit 0: "No tests ran" fails it instead.
    catch_discover_tests(${name} TEST_PREFIX "${name}: " DISCOVERY_TIMEOUT 60
        PROPERTIES FAIL_REGULAR_EXPRESSION "No tests ran")
endfunction()

add_subdirectory(core)
add_subdirectory(bullet)

# Config files of every algorithm through the CLI's own reader and flag binding.
acerac_add_test(test_configs SOURCES cli/test_configs.cpp cli/test_run_config.cpp cli/test_run_setup.cpp
    LIBS acerac_cli_commands acerac::components)
# The run setup through the library against the real `acerac train --print-config`.
add_dependencies(test_configs acerac)
target_compile_definitions(test_configs PRIVATE ACERAC_CLI="$<TARGET_FILE:acerac>")

# The command line end to end, and source formatting.
add_test(NAME cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_cli.sh $<TARGET_FILE:acerac>)
# The benchmarks' command lines (bad arguments refused in one line, a tiny run prints its row).
if(TARGET env_bench AND TARGET update_bench)
    add_test(NAME bench_args COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_bench_args.sh
        $<TARGET_FILE:env_bench> $<TARGET_FILE:update_bench>)
endif()
# Every docs/FILE.md#anchor the sources cite exists; nothing cites material outside the repository.
add_test(NAME doc_links COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_doc_links.py ${PROJECT_SOURCE_DIR})
# The core's rooms: who may include what (docs/extending.md#the-cores-rooms); and that the check
# catches each kind of broken rule.
add_test(NAME rooms COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_rooms.py ${PROJECT_SOURCE_DIR})
add_test(NAME rooms_rules COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_check_rooms.py)
find_program(CLANG_FORMAT clang-format)
if(CLANG_FORMAT)
    add_test(NAME clang_format COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_format.sh
             ${PROJECT_SOURCE_DIR})
endif()

# Each algorithm's own tests (acerac_add_agent(... TESTS ...)), one binary per algorithm. They may
# run the real `acerac` program (ACERAC_CLI).
get_property(_agents GLOBAL PROPERTY ACERAC_AGENT_TEST_NAMES)
foreach(agent IN LISTS _agents)
    get_property(_sources GLOBAL PROPERTY ACERAC_AGENT_TESTS_${agent})
    acerac_add_test(test_${agent} SOURCES ${_sources} LIBS acerac::components)
    add_dependencies(test_${agent} acerac)
    target_compile_definitions(test_${agent} PRIVATE ACERAC_CLI="$<TARGET_FILE:acerac>")
endforeach()
add_subdirectory(learning)
add_subdirectory(render)
# --noise on every algorithm: trains with what it accepts, refuses the rest (docs/noise.md).
add_test(NAME noise_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_noise_cli.sh $<TARGET_FILE:acerac>)
add_subdirectory(robust)
add_test(NAME resume COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_resume.sh $<TARGET_FILE:acerac>)
add_test(NAME sweep COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep/test_sweep.sh $<TARGET_FILE:acerac>)
# The experiment scripts' shared parts: committed runs adopted on a fresh machine, collection.
add_test(NAME sweep_common COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep/test_sweep_common.sh)
set_tests_properties(sweep PROPERTIES RUN_SERIAL TRUE)
add_test(NAME smoke_bullet COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_smoke_bullet.sh
         $<TARGET_FILE:acerac>)
# Python/shell tools: scripts/plot --published, scripts/report in a headless browser.
add_test(NAME plot_published COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_plot_published.py)
# scripts/plot never draws a blank figure, and reads a run, a sweep or loose run folders.
add_test(NAME plot COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_plot.py)
add_test(NAME report_browser COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_report.py
         $<TARGET_FILE:acerac>)
add_test(NAME compare_noise COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_compare_noise.py)
# docs/checkpoints.md's Python reader, run on a real checkpoint.
add_test(NAME checkpoint_numpy COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_checkpoint_numpy.py
         $<TARGET_FILE:acerac>)
# Behaviour identity across refactorings: 14 short runs' results and checkpoint records against
# committed CRCs, written by the release build (other optimisation levels round differently).
if(CMAKE_BUILD_TYPE STREQUAL "Release" AND NOT ACERAC_SANITIZE)
    add_test(NAME behaviour_identity COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/identity/identity_digest.py
             $<TARGET_FILE:acerac>)
endif()
# The evidence tables (issue: the paper's comparison at 250k) against an independent reading.
add_test(NAME evidence_tables COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_evidence_tables.py)
# The zoo tables (issue: gSDE and the zoo settings) on fake runs, and the committed block current.
add_test(NAME zoo_tables COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_zoo_tables.py)
# The recorded runs the README quotes: complete, repeatable configs, the table equal to the data.
add_test(NAME recorded_results COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_recorded_results.py
         $<TARGET_FILE:acerac>)
# Every command in the README's code blocks parses (--dry-run or --help): a first copy and paste works.
add_test(NAME readme_commands COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_readme_commands.py
         $<TARGET_FILE:acerac>)
# Installed like a library: cmake --install, an out-of-tree algorithm via find_package(acerac).
add_test(NAME install COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/test_install.sh
         ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(install PROPERTIES TIMEOUT 900)

# The acerac command-line program: one file per subcommand, linked with every registered
# algorithm and environment (acerac::components).
add_subdirectory(render)  # the offscreen renderer and video/frame encoders

add_library(acerac_cli_commands STATIC
    cli/command_line.cpp
    cli/cmd_algos.cpp
    cli/cmd_envs.cpp
    cli/cmd_evaluate.cpp
    cli/cmd_replay.cpp
    cli/cmd_rollout.cpp
    cli/cmd_tools.cpp
    cli/cmd_train.cpp
    cli/option_flags.cpp
    cli/plugins.cpp
    cli/recording.cpp
    cli/run_loading.cpp)
target_link_libraries(acerac_cli_commands PUBLIC acerac::core acerac::render CLI11::CLI11)
# `acerac plot` and the other tools run the source tree's scripts from the build tree, their
# installed copies (below) once installed.
target_compile_definitions(acerac_cli_commands PRIVATE
    ACERAC_SCRIPTS_SOURCE_DIR="${PROJECT_SOURCE_DIR}/scripts"
    ACERAC_PUBLISHED_SOURCE_DIR="${PROJECT_SOURCE_DIR}/experiments/published")
acerac_use_torch_pch(acerac_cli_commands)
acerac_set_warnings(acerac_cli_commands)

add_executable(acerac cli/main.cpp)
target_link_libraries(acerac PRIVATE acerac_cli_commands acerac::components)
acerac_use_torch_pch(acerac)
# Out-of-tree algorithms are loaded with --plugin (dlopen).
target_link_libraries(acerac_cli_commands PRIVATE ${CMAKE_DL_LIBS})
# The installed program finds the core libraries in <prefix>/lib.
set_target_properties(acerac PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
install(TARGETS acerac RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(PROGRAMS ${PROJECT_SOURCE_DIR}/scripts/plot ${PROJECT_SOURCE_DIR}/scripts/sweep
                 ${PROJECT_SOURCE_DIR}/scripts/report ${PROJECT_SOURCE_DIR}/scripts/compare_noise
        DESTINATION ${CMAKE_INSTALL_DATADIR}/acerac/scripts)
install(FILES ${PROJECT_SOURCE_DIR}/scripts/published_rule.py
              ${PROJECT_SOURCE_DIR}/scripts/marked_block.py
        DESTINATION ${CMAKE_INSTALL_DATADIR}/acerac/scripts)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/experiments/published/
        DESTINATION ${CMAKE_INSTALL_DATADIR}/acerac/published)
acerac_set_warnings(acerac)

if(ACERAC_BUILD_BENCH)
    add_subdirectory(bench)
endif()

# Torch-free core: env interface, env registry, string helpers. Physics code links only this.
# The two core libraries are shared, so the program, the tests and out-of-tree plugins see one
# registry of envs and agents.
add_library(acerac_env_core SHARED core/config_file.cpp core/csv_reader.cpp core/env_registry.cpp
    core/install_dirs.cpp core/memory_budget.cpp core/run_lock.cpp core/strings.cpp)
add_library(acerac::env_core ALIAS acerac_env_core)
target_include_directories(acerac_env_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(acerac_env_core PUBLIC cxx_std_17)
acerac_set_warnings(acerac_env_core)

# The framework core with LibTorch: VecEnv, Agent interface, registry and shared agent plumbing,
# replay, MLP, exploration noise processes (core/noise/), trainer and its parts (core/training/).
add_library(acerac_core SHARED
    core/agent.cpp
    core/archive.cpp
    core/checkpoint_file.cpp
    core/compute_threads.cpp
    core/learning_agent.cpp
    core/metrics.cpp
    core/mlp.cpp
    core/noise/ar1.cpp
    core/noise/colored.cpp
    core/noise/noise.cpp
    core/off_policy.cpp
    core/on_policy.cpp
    core/replay.cpp
    core/run_files.cpp
    core/smoothness.cpp
    core/tensor_archive.cpp
    core/thread_pool.cpp
    core/time_scale.cpp
    core/trainer.cpp
    core/training/checkpoint.cpp
    core/training/episode_tracker.cpp
    core/training/evaluation.cpp
    core/training/finite_checks.cpp
    core/training/progress_line.cpp
    core/training/run_writers.cpp
    core/training/stop_signals.cpp
    core/vec_env.cpp)
add_library(acerac::core ALIAS acerac_core)
target_link_libraries(acerac_core PUBLIC acerac::env_core acerac::torch spdlog::spdlog Threads::Threads
    PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json ZLIB::ZLIB ${CMAKE_DL_LIBS})
# LibTorch headers dominate compile time; one precompiled header shared by every torch target.
# No <target>_EXPORTS define (the core exports everything): with it the header could not be reused.
set_target_properties(acerac_core PROPERTIES DEFINE_SYMBOL "")
target_precompile_headers(acerac_core PRIVATE core/torch_pch.h)
acerac_set_warnings(acerac_core)

# Installed as a library (docs/extending.md#out-of-tree-plugins): the two core libraries, their
# headers and a CMake package, so out-of-tree algorithms build with find_package(acerac).
set_target_properties(acerac_env_core PROPERTIES EXPORT_NAME env_core
    INSTALL_RPATH "$ORIGIN")
set_target_properties(acerac_core PROPERTIES EXPORT_NAME core INSTALL_RPATH "$ORIGIN")
install(TARGETS acerac_env_core acerac_core acerac_torch EXPORT acerac-targets
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY core/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/acerac/core
    FILES_MATCHING PATTERN "*.h")

# The ACERAC algorithm itself (noise process, window sampler, agent).
add_subdirectory(algorithm)

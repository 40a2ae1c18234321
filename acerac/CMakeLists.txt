# The core, one library per room (docs/extending.md#the-cores-rooms), bottom floor first. Each
# links only the rooms below it. The libraries are shared, so the program, the tests and
# out-of-tree plugins see one registry of envs and one of agents.

# LibTorch headers dominate compile time: one precompiled header, built once here and reused by
# every torch target (acerac_use_torch_pch). No <target>_EXPORTS define in the shared libraries
# (they export everything): with it the header could not be reused.
add_library(acerac_torch_pch OBJECT core/torch_pch.cpp)
target_link_libraries(acerac_torch_pch PUBLIC acerac::torch spdlog::spdlog)
target_precompile_headers(acerac_torch_pch PRIVATE core/torch_pch.h)
acerac_set_warnings(acerac_torch_pch)
# The header is only reused under the same definitions, so every torch target links what it does.
function(acerac_use_torch_pch target)
    target_link_libraries(${target} PRIVATE acerac::torch spdlog::spdlog)
    target_precompile_headers(${target} REUSE_FROM acerac_torch_pch)
endfunction()

# acerac_add_core_library(ROOM SOURCES ... [PUBLIC libs] [PRIVATE libs] [TORCH]): the library
# acerac::ROOM (libacerac_ROOM.so) of acerac/core/ROOM-ish sources.
function(acerac_add_core_library room)
    cmake_parse_arguments(L "TORCH" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
    set(target acerac_${room})
    add_library(${target} SHARED ${L_SOURCES})
    add_library(acerac::${room} ALIAS ${target})
    target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
        $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
    target_compile_features(${target} PUBLIC cxx_std_17)
    target_link_libraries(${target} PUBLIC ${L_PUBLIC} PRIVATE ${L_PRIVATE})
    set_target_properties(${target} PROPERTIES EXPORT_NAME ${room} DEFINE_SYMBOL ""
        INSTALL_RPATH "$ORIGIN")
    if(L_TORCH)
        acerac_use_torch_pch(${target})
    endif()
    acerac_set_warnings(${target})
    set_property(GLOBAL APPEND PROPERTY ACERAC_CORE_LIBRARIES ${target})
endfunction()

# Torch-free: small utilities and the text formats (config files, CSV) the run reads.
acerac_add_core_library(base
    SOURCES core/base/config_file.cpp core/base/csv_reader.cpp core/base/install_dirs.cpp
            core/base/memory_budget.cpp core/base/stop_signals.cpp core/base/strings.cpp
            core/base/thread_pool.cpp
    PUBLIC Threads::Threads)
# Torch-free: the env interface and registry; physics and the renderer link only this.
acerac_add_core_library(env SOURCES core/env/env_registry.cpp core/env/time_feature.cpp
    core/env/action_clip.cpp
    PUBLIC acerac::base)
# The record format every saved state uses (checkpoint files, their safe loading).
acerac_add_core_library(archive TORCH
    SOURCES core/archive/checkpoint_file.cpp core/archive/state_archive.cpp
            core/archive/tensor_archive.cpp
    PUBLIC acerac::base acerac::torch PRIVATE nlohmann_json::nlohmann_json ZLIB::ZLIB)
# The vectorised env layer: the env room's LibTorch part.
acerac_add_core_library(vec_env TORCH SOURCES core/env/vec_env.cpp
    PUBLIC acerac::env acerac::archive)
# What an algorithm builds on: agent bases, replay, MLP, metrics, options, seeding.
acerac_add_core_library(agent TORCH
    SOURCES core/agent/agent.cpp core/agent/learning_agent.cpp core/agent/metrics.cpp
            core/agent/mlp.cpp core/agent/off_policy.cpp core/agent/on_policy.cpp
            core/agent/normalization.cpp core/agent/options.cpp core/agent/replay.cpp
            core/agent/twin_q.cpp
    PUBLIC acerac::vec_env spdlog::spdlog PRIVATE Eigen3::Eigen)
# Exploration noise processes (white, AR(1), OU, coloured) for any agent.
acerac_add_core_library(noise TORCH
    SOURCES core/noise/ar1.cpp core/noise/colored.cpp core/noise/gsde.cpp core/noise/noise.cpp
    PUBLIC acerac::agent)
# The training run: trainer and its parts, run files and lock, time scale, smoothness, threads.
acerac_add_core_library(run TORCH
    SOURCES core/run/checkpoint.cpp core/run/compute_threads.cpp core/run/config_writer.cpp
            core/run/episode_tracker.cpp core/run/evaluation.cpp core/run/finite_checks.cpp
            core/run/progress_line.cpp core/run/run_files.cpp core/run/run_lock.cpp
            core/run/run_config.cpp core/run/run_setup.cpp core/run/run_writers.cpp core/run/smoothness.cpp
            core/run/time_scale.cpp core/run/trainer.cpp
    PUBLIC acerac::agent PRIVATE ${CMAKE_DL_LIBS})

# The whole core, for the program, the tests and plugins that want everything.
add_library(acerac_core INTERFACE)
add_library(acerac::core ALIAS acerac_core)
target_link_libraries(acerac_core INTERFACE acerac::run acerac::noise)
set_target_properties(acerac_core PROPERTIES EXPORT_NAME core)
# The torch-free part under its old name (deprecated: use acerac::env or acerac::base).
add_library(acerac_env_core INTERFACE)
add_library(acerac::env_core ALIAS acerac_env_core)
target_link_libraries(acerac_env_core INTERFACE acerac::env)
set_target_properties(acerac_env_core PROPERTIES EXPORT_NAME env_core)

# Installed as a library (docs/extending.md#out-of-tree-plugins): the core libraries, their
# headers (by room) and a CMake package, so out-of-tree algorithms build with find_package(acerac).
get_property(_core_libraries GLOBAL PROPERTY ACERAC_CORE_LIBRARIES)
install(TARGETS ${_core_libraries} acerac_core acerac_env_core acerac_torch EXPORT acerac-targets
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY core/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/acerac/core
    FILES_MATCHING PATTERN "*.h")
acerac_install_forwarding_headers()

# The ACERAC algorithm itself (noise process, window sampler, agent).
add_subdirectory(algorithm)

# Forwarding headers for the core's old flat paths (docs/extending.md#the-cores-rooms): release
# 0.1 moved every core header into a room; a plugin that still includes an old path, say
# <acerac/core/agent.h>, keeps building for one release through an installed header that includes
# the new one. Pairs of (old path, new path) below acerac/core/, without ".h".
set(ACERAC_FORWARDED_HEADERS
    strings base/strings
    memory_budget base/memory_budget
    thread_pool base/thread_pool
    install_dirs base/install_dirs
    run_failure base/run_failure
    training/stop_signals base/stop_signals
    config_file base/config_file
    csv_reader base/csv_reader
    tensor_archive archive/tensor_archive
    archive archive/state_archive
    checkpoint_file archive/checkpoint_file
    env env/env
    scene env/scene
    env_registry env/env_registry
    vec_env env/vec_env
    agent agent/agent
    learning_agent agent/learning_agent
    off_policy agent/off_policy
    on_policy agent/on_policy
    replay agent/replay
    mlp agent/mlp
    metrics agent/metrics
    options agent/options
    option_checks agent/option_checks
    seeding agent/seeding
    trainer run/trainer
    run_files run/run_files
    run_lock run/run_lock
    time_scale run/time_scale
    smoothness run/smoothness
    compute_threads run/compute_threads
    training/checkpoint run/checkpoint
    training/episode_tracker run/episode_tracker
    training/evaluation run/evaluation
    training/finite_checks run/finite_checks
    training/progress_line run/progress_line
    training/run_writers run/run_writers
)

# acerac_install_forwarding_headers(): writes one forwarding header per pair into the build tree
# and installs it at the old path.
function(acerac_install_forwarding_headers)
    set(pairs ${ACERAC_FORWARDED_HEADERS})
    list(LENGTH pairs n)
    math(EXPR last "${n} - 1")
    foreach(i RANGE 0 ${last} 2)
        math(EXPR j "${i} + 1")
        list(GET pairs ${i} old)
        list(GET pairs ${j} new)
        set(file ${CMAKE_CURRENT_BINARY_DIR}/forwarding/acerac/core/${old}.h)
        file(CONFIGURE OUTPUT ${file} CONTENT
"// Deprecated path: this header moved to acerac/core/${new}.h. It forwards there until acerac
// 0.2 and is then removed (docs/extending.md#the-cores-rooms).
#pragma once
#include \"acerac/core/${new}.h\"
")
        get_filename_component(dir ${old} DIRECTORY)
        install(FILES ${file} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/acerac/core/${dir})
    endforeach()
endfunction()

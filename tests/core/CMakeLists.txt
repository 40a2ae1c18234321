acerac_add_test(test_core
    SOURCES test_agent_plumbing.cpp test_pendulum.cpp test_smoothness.cpp test_vec_env.cpp test_replay.cpp
        test_thread_pool.cpp test_mlp.cpp test_run_files.cpp test_training.cpp test_options.cpp
        test_normalization.cpp test_twin_q.cpp test_time_feature.cpp
    LIBS acerac::components)
# The exploration noise processes (acerac/core/noise/) and their window likelihoods.
acerac_add_test(test_noise SOURCES test_ar1_noise.cpp test_noise_processes.cpp test_gsde.cpp
    LIBS acerac::core)

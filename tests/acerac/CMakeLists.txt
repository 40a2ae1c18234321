acerac_add_test(test_acerac
    SOURCES test_ar1_noise.cpp test_window_sampler.cpp test_acerac_agent.cpp
    LIBS acerac::registrations)

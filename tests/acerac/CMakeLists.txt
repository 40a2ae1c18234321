acerac_add_test(test_acerac
    SOURCES test_ar1_noise.cpp test_window_sampler.cpp test_acerac_agent.cpp test_acerac_learn.cpp
    LIBS acerac::registrations)
# The [learn] test runs the real `acerac train` program.
add_dependencies(test_acerac acerac)
target_compile_definitions(test_acerac PRIVATE ACERAC_CLI="$<TARGET_FILE:acerac>")

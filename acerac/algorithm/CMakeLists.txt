# The ACERAC algorithm: the episode-respecting window sampler and the agent registered as
# `acerac` (its AR(1) noise and window matrices are in the core, acerac/core/noise/), with the
# paper's value critic and the authors' later noise-value critic (noise_value_critic.cpp).
acerac_add_agent(NAME acerac
    SOURCES window_sampler.cpp acerac_agent.cpp noise_value_critic.cpp
    TESTS tests/test_window_sampler.cpp tests/test_acerac_agent.cpp
          tests/test_acerac_learn.cpp tests/test_noise_value_critic.cpp)

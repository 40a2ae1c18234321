# The ACERAC algorithm: AR(1) noise and its window matrices, the episode-respecting window
# sampler, and the agent registered as `acerac`.
add_library(acerac_algorithm ar1_noise.cpp window_sampler.cpp acerac_agent.cpp)
add_library(acerac::algorithm ALIAS acerac_algorithm)
target_link_libraries(acerac_algorithm PUBLIC acerac::core)
target_precompile_headers(acerac_algorithm REUSE_FROM acerac_core)
acerac_set_warnings(acerac_algorithm)
set_property(GLOBAL APPEND PROPERTY ACERAC_AGENT_LIBRARIES acerac::algorithm)


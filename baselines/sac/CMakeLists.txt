# Soft Actor-Critic baseline (registered as `sac` by experiments/registrations.cpp).
add_library(acerac_sac sac.cpp)
add_library(acerac::sac ALIAS acerac_sac)
target_link_libraries(acerac_sac PUBLIC acerac::core)
target_precompile_headers(acerac_sac REUSE_FROM acerac_core)
acerac_set_warnings(acerac_sac)
set_property(GLOBAL APPEND PROPERTY ACERAC_AGENT_LIBRARIES acerac::sac)

# PPO-clip baseline (registered as `ppo` by experiments/registrations.cpp).
add_library(acerac_ppo ppo.cpp)
add_library(acerac::ppo ALIAS acerac_ppo)
target_link_libraries(acerac_ppo PUBLIC acerac::core)
target_precompile_headers(acerac_ppo REUSE_FROM acerac_core)
acerac_set_warnings(acerac_ppo)
set_property(GLOBAL APPEND PROPERTY ACERAC_AGENT_LIBRARIES acerac::ppo)

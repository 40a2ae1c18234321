# One folder per baseline algorithm; each becomes part of acerac_baselines.
add_library(acerac_baselines random/random_agent.cpp)
add_library(acerac::baselines ALIAS acerac_baselines)
target_link_libraries(acerac_baselines PUBLIC acerac::core)
target_precompile_headers(acerac_baselines REUSE_FROM acerac_core)
acerac_set_warnings(acerac_baselines)

# ACER baseline (registered as `acer` by experiments/registrations.cpp).
add_library(acerac_acer acer.cpp)
add_library(acerac::acer ALIAS acerac_acer)
target_link_libraries(acerac_acer PUBLIC acerac::core)
target_precompile_headers(acerac_acer REUSE_FROM acerac_core)
acerac_set_warnings(acerac_acer)
set_property(GLOBAL APPEND PROPERTY ACERAC_AGENT_LIBRARIES acerac::acer)

# Classic control: Pendulum (Gymnasium Pendulum-v1).
add_library(acerac_envs_classic STATIC pendulum.cpp)
add_library(acerac::envs_classic ALIAS acerac_envs_classic)
target_link_libraries(acerac_envs_classic PUBLIC acerac::env)
acerac_set_warnings(acerac_envs_classic)
acerac_register_component(acerac_envs_classic)

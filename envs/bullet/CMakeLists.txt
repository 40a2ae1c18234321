# PyBullet's locomotion envs on Debian's float64 Bullet. Torch-free, so it compiles fast.
add_library(acerac_envs_bullet STATIC
    mjcf_loader.cpp
    bullet_world.cpp
    locomotion_env.cpp
    locomotion_configs.cpp
    bullet_scene.cpp
    register.cpp)
add_library(acerac::envs_bullet ALIAS acerac_envs_bullet)
target_link_libraries(acerac_envs_bullet
    PUBLIC acerac::env acerac::bullet
    PRIVATE tinyxml2::tinyxml2)
target_compile_definitions(acerac_envs_bullet PRIVATE
    ACERAC_BULLET_ROBOT_DIR="${CMAKE_CURRENT_SOURCE_DIR}/robots")
acerac_set_warnings(acerac_envs_bullet)
acerac_register_component(acerac_envs_bullet)
install(DIRECTORY robots/ DESTINATION ${CMAKE_INSTALL_DATADIR}/acerac/robots)

if(ACERAC_BUILD_BENCH)
    add_executable(bullet_step_bench bench/bullet_step_bench.cpp)
    target_link_libraries(bullet_step_bench PRIVATE acerac::envs_bullet)
    acerac_set_warnings(bullet_step_bench)
endif()

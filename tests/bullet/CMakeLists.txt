acerac_add_test(test_bullet_envs
    SOURCES test_loader.cpp test_parity.cpp test_episodes.cpp test_time_scale.cpp
    LIBS acerac::envs_bullet)
add_executable(bullet_parity_probe parity_probe.cpp)
target_link_libraries(bullet_parity_probe PRIVATE acerac::envs_bullet)
target_compile_definitions(bullet_parity_probe PRIVATE ACERAC_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")

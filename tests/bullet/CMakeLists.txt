acerac_add_test(test_bullet_envs
    SOURCES test_loader.cpp test_parity.cpp test_episodes.cpp test_time_scale.cpp test_state.cpp
        test_action_clip.cpp
    LIBS acerac::envs_bullet)
acerac_add_test(test_bullet_no_alloc
    SOURCES test_no_alloc.cpp
    LIBS acerac::envs_bullet)

# Unit, contract and Pendulum-learning tests of the SAC, PPO and ACER baselines. Only the
# algorithms whose folders exist are compiled in.
set(_baseline_tests)
foreach(algo sac ppo acer)
    if(EXISTS ${PROJECT_SOURCE_DIR}/baselines/${algo}/CMakeLists.txt)
        list(APPEND _baseline_tests test_${algo}.cpp)
    endif()
endforeach()
acerac_add_test(test_baselines SOURCES ${_baseline_tests} LIBS acerac::registrations)
target_precompile_headers(test_baselines REUSE_FROM acerac_core)

# Benchmark programs: they print figures and ratios measured in the same run (never timed tests).
add_executable(blas_check blas_check.cpp)
target_link_libraries(blas_check PRIVATE acerac::core)
acerac_use_torch_pch(blas_check)
acerac_set_warnings(blas_check)

add_executable(env_bench env_bench.cpp)
target_link_libraries(env_bench PRIVATE acerac::components)
acerac_use_torch_pch(env_bench)
acerac_set_warnings(env_bench)

add_executable(update_bench update_bench.cpp)
target_link_libraries(update_bench PRIVATE acerac::components)
acerac_use_torch_pch(update_bench)
acerac_set_warnings(update_bench)

add_executable(checkpoint_bench checkpoint_bench.cpp)
target_link_libraries(checkpoint_bench PRIVATE acerac::components)
acerac_use_torch_pch(checkpoint_bench)
acerac_set_warnings(checkpoint_bench)

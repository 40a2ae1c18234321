# libFuzzer targets for the readers (not in the default build): configure with Debian's clang and
# -DACERAC_FUZZERS=ON (the `fuzz` preset), build a target and run it on its seeds, e.g.
#   cmake --preset fuzz && cmake --build --preset fuzz --target fuzz_config
#   build/fuzz/tests/robust/fuzz/fuzz_config -max_total_time=60 -dict=... \
#       /tmp/corpus acerac/algorithm/configs
# A crash it finds goes to tests/robust/corpus/<kind>/ (replayed by test_robust's [fuzz] cases).
function(acerac_add_fuzzer name source)
    add_executable(${name} ${source})
    target_link_libraries(${name} PRIVATE ${ARGN})
    target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
endfunction()
acerac_add_fuzzer(fuzz_config fuzz_config.cpp acerac::base)
acerac_add_fuzzer(fuzz_csv fuzz_csv.cpp acerac::base)
acerac_add_fuzzer(fuzz_mjcf fuzz_mjcf.cpp acerac::envs_bullet)
acerac_add_fuzzer(fuzz_checkpoint fuzz_checkpoint.cpp acerac::archive)  # seeds: corpus/checkpoint

# Robustness: run-folder locks, malformed files, absurd sizes, failed writes, non-finite numbers,
# and seeded mutation fuzzing of every reader (config, CSV, MJCF robot, checkpoint).
# corpus/ holds inputs that once broke a reader.
acerac_add_test(test_robust
    SOURCES test_robust.cpp test_fuzz.cpp test_non_finite.cpp test_int_options.cpp
        test_cli_errors.cpp
    LIBS acerac_cli_commands acerac::components)
target_compile_definitions(test_robust PRIVATE
    ACERAC_CORPUS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/corpus")
add_test(NAME robust_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_robust_cli.sh
         $<TARGET_FILE:acerac>)
add_test(NAME robust_write_failure COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_write_failure.sh
         $<TARGET_FILE:acerac>)
add_test(NAME write_volume COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_write_volume.sh
         $<TARGET_FILE:acerac>)
if(ACERAC_SANITIZE)
    # LeakSanitizer is on in the sanitizer job: a program that leaks must fail there.
    add_executable(lsan_probe lsan_probe.cpp)
    acerac_set_warnings(lsan_probe)
    # (It aborts, as abort_on_error asks: the shell turns that into this test's success.)
    add_test(NAME "sanitizers: a leak fails the run (LeakSanitizer on)"
             COMMAND sh -c "\"$0\"; [ $? -ne 0 ]" $<TARGET_FILE:lsan_probe>)
endif()
add_test(NAME resume_shapes COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_resume_shapes.sh
         $<TARGET_FILE:acerac>)

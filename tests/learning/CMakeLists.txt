# Long learning runs through the real `acerac train` (hidden [.slow] tags: ctest only checks that
# the binary builds and runs). Run: build/release/tests/learning/test_learning "[.slow]"
acerac_add_test(test_learning SOURCES test_hopper.cpp)
target_include_directories(test_learning PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(test_learning acerac)
target_compile_definitions(test_learning PRIVATE ACERAC_CLI="$<TARGET_FILE:acerac>")

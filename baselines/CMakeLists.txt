# One folder per baseline algorithm. random is built here; every other folder has its own
# CMakeLists.txt defining a library that it appends to the ACERAC_AGENT_LIBRARIES property, so
# the acerac binary links it (see experiments/CMakeLists.txt).
add_library(acerac_baselines random/random_agent.cpp)
add_library(acerac::baselines ALIAS acerac_baselines)
target_link_libraries(acerac_baselines PUBLIC acerac::core)
target_precompile_headers(acerac_baselines REUSE_FROM acerac_core)
acerac_set_warnings(acerac_baselines)

foreach(algo sac ppo acer)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${algo}/CMakeLists.txt)
        add_subdirectory(${algo})
    endif()
endforeach()

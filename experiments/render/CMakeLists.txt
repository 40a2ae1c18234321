# Offscreen CPU rendering of the envs' scenes and recording them (MP4/GIF through ffmpeg, PNG
# through libpng). Torch-free: it needs only the Env interface.
find_package(PNG REQUIRED)  # libpng-dev

add_library(acerac_render
    camera.cpp
    encoders.cpp
    font.cpp
    frame.cpp
    overlay.cpp
    rasterizer.cpp
    recorder.cpp)
add_library(acerac::render ALIAS acerac_render)
target_link_libraries(acerac_render PUBLIC acerac::env PRIVATE PNG::PNG)
acerac_set_warnings(acerac_render)

if(ACERAC_BUILD_BENCH AND TARGET acerac_envs_bullet)
    add_executable(render_bench bench/render_bench.cpp)
    target_link_libraries(render_bench PRIVATE acerac::render acerac::envs_bullet
                          acerac::envs_classic)
    acerac_set_warnings(render_bench)
endif()

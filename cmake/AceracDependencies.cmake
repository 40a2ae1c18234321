# Every dependency comes from a Debian 12 package (scripts/setup installs them).
find_package(Threads REQUIRED)
find_package(Torch REQUIRED)          # libtorch-dev (LibTorch 1.13, CPU)
find_package(Eigen3 REQUIRED NO_MODULE)  # libeigen3-dev
find_package(CLI11 REQUIRED)          # libcli11-dev
find_package(spdlog REQUIRED)         # libspdlog-dev
find_package(tinyxml2 REQUIRED)       # libtinyxml2-dev (robot files)
find_package(nlohmann_json 3 REQUIRED)  # nlohmann-json3-dev (checkpoint headers; the core's own)
find_package(ZLIB REQUIRED)           # zlib1g-dev (CRC-32 of checkpoints)
if(ACERAC_BUILD_TESTS)
    find_package(Catch2 2 REQUIRED)   # catch2 (v2, catch2/catch.hpp)
endif()

# Bullet, float64 build (as PyBullet). Debian ships BulletConfig-float64.cmake with variables only,
# so we wrap it into one imported target.
find_package(Bullet REQUIRED CONFIG NAMES Bullet CONFIGS BulletConfig-float64.cmake)
if(NOT BULLET_DEFINITIONS MATCHES "BT_USE_DOUBLE_PRECISION")
    message(FATAL_ERROR "found a single-precision Bullet (${BULLET_DEFINITIONS}); need the float64 build")
endif()
if(NOT TARGET acerac::bullet)
    add_library(acerac_bullet INTERFACE)
    add_library(acerac::bullet ALIAS acerac_bullet)
    target_compile_definitions(acerac_bullet INTERFACE BT_USE_DOUBLE_PRECISION)
    target_include_directories(acerac_bullet SYSTEM INTERFACE ${BULLET_ROOT_DIR}/${BULLET_INCLUDE_DIR})
    set(_bullet_libs LinearMath Bullet3Common BulletCollision BulletDynamics BulletWorldImporter
        BulletFileLoader)
    foreach(lib IN LISTS _bullet_libs)
        find_library(ACERAC_BULLET_${lib} NAMES ${lib}-float64 REQUIRED
                     PATHS ${BULLET_ROOT_DIR}/${BULLET_LIBRARY_DIRS})
        # Link order matters for static-style resolution: importers before dynamics before math.
        list(PREPEND _bullet_paths ${ACERAC_BULLET_${lib}})
    endforeach()
    target_link_libraries(acerac_bullet INTERFACE ${_bullet_paths})
endif()

# LibTorch as one imported target; TORCH_LIBRARIES carries its flags.
if(NOT TARGET acerac::torch)
    add_library(acerac_torch INTERFACE)
    add_library(acerac::torch ALIAS acerac_torch)
    target_link_libraries(acerac_torch INTERFACE ${TORCH_LIBRARIES})
    target_include_directories(acerac_torch SYSTEM INTERFACE ${TORCH_INCLUDE_DIRS})
    set_target_properties(acerac_torch PROPERTIES EXPORT_NAME torch)
endif()

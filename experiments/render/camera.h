// Cameras for the renderer: PyBullet's tracking camera (yaw/pitch/distance around a target, z
// up, vertical field of view) and the head-on orthographic view of the planar scenes.
#pragma once

#include <array>

#include "acerac/core/env/scene.h"

namespace acerac::render {

using Vec3 = std::array<double, 3>;

// The tracking camera, in PyBullet's convention (computeViewMatrixFromYawPitchRoll with z up):
// yaw 0 looks along +y (a side view of robots walking along +x), negative pitch looks down.
// The defaults are those of PyBullet's locomotion envs' rgb_array rendering.
struct CameraOptions {
    double distance = 3.0;  // metres from the target
    double yaw = 0.0;       // degrees about +z
    double pitch = -30.0;   // degrees; -90 looks straight down
    double fov = 60.0;      // vertical field of view, degrees
};

// Throws std::invalid_argument naming the bad value (distance <= 0, |pitch| >= 90, fov outside
// (0, 180), non-finite numbers).
void check_camera_options(const CameraOptions& options);

// A camera with its orthonormal frame. Pixel (x, y) (y down) looks along the ray
// origin(x, y) + t * direction(x, y), where t is the depth along `forward`.
struct Camera {
    Vec3 eye{{0, 0, 0}};
    Vec3 forward{{0, 1, 0}}, right{{1, 0, 0}}, up{{0, 0, 1}};
    bool orthographic = false;
    // Half the image height at unit depth (perspective: tan(fov / 2)) or in metres (orthographic).
    double half_height = 1.0;
    int width = 1, height = 1;

    // Image-plane offsets of the centre of pixel column x / row y, in units of `right` / `up`.
    double u(double x) const { return (2.0 * x / width - 1.0) * half_height * width / height; }
    double v(double y) const { return (1.0 - 2.0 * y / height) * half_height; }
};

Camera tracking_camera(const CameraOptions& options, const Vec3& target, int width, int height);
// Looks along +y at the x-z plane; the image is 2 * half_extent high, centred on `centre`.
Camera planar_camera(const Vec3& centre, double half_extent, int width, int height);
// The camera a scene asks for (tracking or planar).
Camera scene_camera(const Scene& scene, const CameraOptions& options, int width, int height);

}  // namespace acerac::render

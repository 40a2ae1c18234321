// What an environment shows: a torch-free list of primitive shapes at their world poses, filled
// by Env::describe_scene and drawn by the renderer (experiments/render). World frame: z up, the
// floor is the plane z = 0.
#pragma once

#include <array>
#include <vector>

namespace acerac {

enum class ShapeKind {
    kSphere,    // radius
    kCapsule,   // radius; the segment between its sphere centres runs along local z, ±half_length
    kCylinder,  // radius; flat caps at local z = ±half_length
    kBox,       // half_extents along local x, y, z
};

// sRGB components in [0, 1].
struct Colour {
    float r = 0.5f, g = 0.5f, b = 0.5f;
};

struct SceneShape {
    ShapeKind kind = ShapeKind::kSphere;
    double radius = 0.0;
    double half_length = 0.0;
    std::array<double, 3> half_extents{{0, 0, 0}};
    Colour colour;
    std::array<double, 3> position{{0, 0, 0}};  // world position of the shape's centre
    // Local-to-world rotation, row-major: world = rotation * local + position.
    std::array<double, 9> rotation{{1, 0, 0, 0, 1, 0, 0, 0, 1}};
    int part = 0;  // which body of the env the shape belongs to (e.g. a link index)
};

struct Scene {
    enum class View {
        kTracking,  // 3-D, checkerboard floor at z = 0, the camera follows `focus`
        kPlanar,    // 2-D: the x-z plane seen head-on (orthographic), no floor, fixed view
    };
    View view = View::kTracking;
    std::vector<SceneShape> shapes;
    std::array<double, 3> focus{{0, 0, 0}};  // what the camera looks at (e.g. the torso)
    double planar_half_extent = 1.0;         // kPlanar: half the visible height, in metres
};

}  // namespace acerac

// The offscreen CPU renderer of a Scene: every shape is ray-cast exactly (sphere, capsule,
// cylinder, box) over the screen rectangle its bounding box projects to, with a z-buffer across
// shapes and the floor, one directional light (ambient + diffuse) and the shapes' shadows on
// a checkerboard floor. Single-threaded; reuses its buffers, so steady-state frames allocate
// nothing.
#pragma once

#include <vector>

#include "acerac/core/env/scene.h"
#include "experiments/render/camera.h"
#include "experiments/render/image.h"

namespace acerac::render {

struct RenderOptions {
    double checker_size = 0.5;  // floor squares, metres: motion over the floor shows
    bool shadows = true;
    double ambient = 0.35;  // share of the light that reaches faces turned away from it
};

class SceneRenderer {
  public:
    explicit SceneRenderer(const RenderOptions& options = {}) : options_(options) {}

    // Draws `scene` into `target`, whose size must be the camera's.
    void render(const Scene& scene, const Camera& camera, const ImageView& target);

    // Depth along the camera's forward axis of each pixel of the last render (row-major; +inf
    // where nothing was hit), and the index of the shape seen there (-1: floor or background).
    const std::vector<float>& depth() const { return depth_; }
    const std::vector<int>& shape_index() const { return shape_index_; }

  private:
    void draw_background(const Scene& scene, const Camera& camera, const ImageView& target);
    void draw_shadows(const Scene& scene, const Camera& camera, const ImageView& target);
    void draw_shape(const SceneShape& shape, int index, const Camera& camera,
                    const ImageView& target);

    RenderOptions options_;
    Vec3 light_{{0, 0, 1}};  // unit vector towards the light, world frame
    std::vector<float> depth_;
    std::vector<int> shape_index_;
    std::vector<uint8_t> shadow_;
};

}  // namespace acerac::render

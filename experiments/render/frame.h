// One video frame: the scene on top, rendered from the env's camera, and (with the overlay) the
// status text over it and the action strip under it.
#pragma once

#include "acerac/core/env/scene.h"
#include "experiments/render/camera.h"
#include "experiments/render/image.h"
#include "experiments/render/overlay.h"
#include "experiments/render/rasterizer.h"

namespace acerac::render {

struct FrameOptions {
    int width = 480, height = 360;  // the whole frame, strip included
    CameraOptions camera;
    RenderOptions render;
    bool overlay = true;
};

// Throws std::invalid_argument naming the bad value (sizes below 16 pixels or above 8192, bad
// camera options).
void check_frame_options(const FrameOptions& options);

class FrameRenderer {
  public:
    explicit FrameRenderer(const FrameOptions& options);

    // Renders the frame into `out` (resized to width x height). `status` and `actions` are
    // drawn when the overlay is on (both must then be given); `strip_seconds` labels the strip.
    void render(const Scene& scene, const StatusText* status, const ActionHistory* actions,
                double strip_seconds, Image& out);

    const FrameOptions& options() const { return options_; }
    // Rows of the frame the scene occupies (the strip takes the rest).
    int scene_height() const { return scene_height_; }
    // The camera and depth of the last frame's scene (for tests).
    const Camera& camera() const { return camera_; }
    const SceneRenderer& scene_renderer() const { return renderer_; }

  private:
    FrameOptions options_;
    int scene_height_;
    SceneRenderer renderer_;
    Camera camera_;
};

}  // namespace acerac::render

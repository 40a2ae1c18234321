// The renderer against independent computations: the torso where a textbook projection puts it,
// silhouette areas from the shapes' sizes, the z-buffer, the scenes against the robot files, and
// determinism of whole frames.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <vector>

#include "envs/bullet/locomotion_env.h"
#include "envs/classic/pendulum.h"
#include "experiments/render/encoders.h"
#include "experiments/render/frame.h"
#include "experiments/render/overlay.h"
#include "experiments/render/rasterizer.h"
#include "experiments/render/recorder.h"

using namespace acerac;
using envs::bullet::locomotion_config;
using envs::bullet::LocomotionEnv;

namespace {

constexpr double kPi = 3.14159265358979323846;

struct Pixel {
    double x = 0, y = 0;
};

// The OpenGL pipeline PyBullet's getCameraImage uses, written out independently of the
// renderer's ray casting: eye from the yaw/pitch Euler rotation of (0, -distance, 0), a
// gluLookAt view matrix, a gluPerspective projection, then NDC to pixel coordinates.
Pixel project_gl(const std::array<double, 3>& p, const std::array<double, 3>& target,
                 const render::CameraOptions& cam, int width, int height) {
    const double yaw = cam.yaw * kPi / 180, pitch = cam.pitch * kPi / 180;
    const double rz[3][3] = {
        {std::cos(yaw), -std::sin(yaw), 0}, {std::sin(yaw), std::cos(yaw), 0}, {0, 0, 1}};
    const double rx[3][3] = {
        {1, 0, 0}, {0, std::cos(pitch), -std::sin(pitch)}, {0, std::sin(pitch), std::cos(pitch)}};
    double rot[3][3] = {};
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            for (int k = 0; k < 3; ++k) rot[i][j] += rz[i][k] * rx[k][j];
    double eye[3], up[3];
    for (int i = 0; i < 3; ++i) {
        eye[i] = target[i] + rot[i][1] * -cam.distance;
        up[i] = rot[i][2];
    }
    double f[3], s[3], u[3];
    double fl = 0;
    for (int i = 0; i < 3; ++i) f[i] = target[i] - eye[i], fl += f[i] * f[i];
    for (double& c : f) c /= std::sqrt(fl);
    s[0] = f[1] * up[2] - f[2] * up[1];
    s[1] = f[2] * up[0] - f[0] * up[2];
    s[2] = f[0] * up[1] - f[1] * up[0];
    const double sl = std::sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
    for (double& c : s) c /= sl;
    u[0] = s[1] * f[2] - s[2] * f[1];
    u[1] = s[2] * f[0] - s[0] * f[2];
    u[2] = s[0] * f[1] - s[1] * f[0];
    double view[4] = {0, 0, 0, 1};  // view-space point
    for (int i = 0; i < 3; ++i) {
        view[0] += s[i] * (p[i] - eye[i]);
        view[1] += u[i] * (p[i] - eye[i]);
        view[2] += -f[i] * (p[i] - eye[i]);
    }
    const double aspect = static_cast<double>(width) / height;
    const double focal = 1.0 / std::tan(cam.fov * kPi / 360);
    const double near = 0.1, far = 100;
    const double clip[4] = {focal / aspect * view[0], focal * view[1],
                            (far + near) / (near - far) * view[2] + 2 * far * near / (near - far),
                            -view[2]};
    return {(clip[0] / clip[3] + 1) / 2 * width, (1 - clip[1] / clip[3]) / 2 * height};
}

// The silhouette of a sphere or capsule by splatting: dense points on its surface, each projected
// with project_gl, mark the quarter-pixel cell they land in. Independent of the renderer's ray
// casting; the marked region is the silhouette grown by under a quarter pixel all round, so its
// centroid is the silhouette's to about a tenth of a pixel.
Pixel splat_centroid(const SceneShape& s, const std::array<double, 3>& target,
                     const render::CameraOptions& cam, int width, int height) {
    constexpr int kSub = 4;
    const int fine_w = width * kSub, fine_h = height * kSub;
    std::vector<char> mask(static_cast<size_t>(fine_w) * fine_h, 0);
    auto mark = [&](double lx, double ly, double lz) {
        std::array<double, 3> w;
        for (int i = 0; i < 3; ++i) {
            w[i] = s.position[i] + s.rotation[i * 3] * lx + s.rotation[i * 3 + 1] * ly +
                   s.rotation[i * 3 + 2] * lz;
        }
        const Pixel p = project_gl(w, target, cam, width, height);
        const int x = static_cast<int>(std::floor(p.x * kSub));
        const int y = static_cast<int>(std::floor(p.y * kSub));
        if (x >= 0 && x < fine_w && y >= 0 && y < fine_h) {
            mask[static_cast<size_t>(y) * fine_w + x] = 1;
        }
    };
    const double h = s.kind == ShapeKind::kCapsule ? s.half_length : 0.0;
    const int n = 800;  // under 2 mm between points: every cell (3 mm here) gets some
    for (int i = 0; i <= n; ++i) {
        const double theta = kPi * i / n;  // polar angle from +z
        for (int j = 0; j < n; ++j) {
            const double phi = 2 * kPi * j / n;
            const double x = s.radius * std::sin(theta) * std::cos(phi);
            const double y = s.radius * std::sin(theta) * std::sin(phi);
            const double z = s.radius * std::cos(theta);
            mark(x, y, z + (z >= 0 ? h : -h));  // the two end caps
            if (h > 0) {                        // the side, at height by i
                mark(s.radius * std::cos(phi), s.radius * std::sin(phi), (2.0 * i / n - 1.0) * h);
            }
        }
    }
    Pixel c;
    long count = 0;
    for (int y = 0; y < fine_h; ++y) {
        for (int x = 0; x < fine_w; ++x) {
            if (!mask[static_cast<size_t>(y) * fine_w + x]) continue;
            c.x += (x + 0.5) / kSub, c.y += (y + 0.5) / kSub, ++count;
        }
    }
    c.x /= count, c.y /= count;
    return c;
}

// The renderer lights every surface ambient + diffuse, which scales all three channels: the
// torso's colour (0.93, 0.55, 0.15) keeps its channel ratios.
bool is_torso_colour(const uint8_t* p) {
    if (p[0] < 40) return false;
    const double g = p[1] / static_cast<double>(p[0]), b = p[2] / static_cast<double>(p[0]);
    return std::fabs(g - 0.55 / 0.93) < 0.04 && std::fabs(b - 0.15 / 0.93) < 0.05;
}

struct Blob {
    Pixel centroid;
    long pixels = 0;
};

template <class Predicate>
Blob find_blob(const render::Image& image, int rows, Predicate keep) {
    Blob b;
    for (int y = 0; y < rows; ++y) {
        for (int x = 0; x < image.width; ++x) {
            if (!keep(x, y)) continue;
            b.centroid.x += x + 0.5, b.centroid.y += y + 0.5, ++b.pixels;
        }
    }
    if (b.pixels) b.centroid.x /= b.pixels, b.centroid.y /= b.pixels;
    return b;
}

std::unique_ptr<LocomotionEnv> stepped_env(const std::string& name, uint64_t seed, int steps) {
    auto env = std::make_unique<LocomotionEnv>(locomotion_config(name));
    std::vector<float> obs(env->spec().obs_dim);
    env->reset(seed, obs.data());
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> uniform(-1, 1);
    std::vector<double> a(env->spec().act_dim);
    for (int i = 0; i < steps; ++i) {
        for (double& x : a) x = uniform(rng);
        env->step(a.data(), obs.data());
    }
    return env;
}

render::FrameOptions scene_only(int width = 480, int height = 360) {
    render::FrameOptions o;
    o.width = width;
    o.height = height;
    o.overlay = false;
    return o;
}

// One shape seen head-on by the planar camera (4 m high image, 100 pixels per metre).
render::SceneRenderer render_single(const SceneShape& shape, render::Image& image) {
    Scene scene;
    scene.view = Scene::View::kPlanar;
    scene.planar_half_extent = 2.0;
    scene.shapes = {shape};
    image.resize(400, 400);
    render::SceneRenderer renderer;
    renderer.render(scene, render::planar_camera(scene.focus, 2.0, 400, 400),
                    render::band(image, 0, 400));
    return renderer;
}

std::array<double, 9> rotation_about_y(double angle) {
    const double c = std::cos(angle), s = std::sin(angle);
    return {{c, 0, s, 0, 1, 0, -s, 0, c}};
}

}  // namespace

TEST_CASE("the torso is drawn where an independent projection of its position puts it",
          "[render]") {
    for (const char* name : {"Hopper", "Walker2D", "Ant"}) {
        INFO(name);
        auto env = stepped_env(name, 3, 12);
        Scene scene;
        REQUIRE(env->describe_scene(scene));
        const int torso = env->world().model().link_index(env->config().torso);
        const btVector3 com = env->world().link_position(torso);
        // Look past the torso so that it lands off the image centre.
        scene.focus = {{com.x() + 0.5, com.y() + 0.2, com.z() - 0.3}};
        render::FrameOptions options = scene_only();
        options.camera.yaw = 20;
        options.camera.pitch = -15;
        options.camera.distance = 3.5;
        const Pixel expected =
            project_gl({{com.x(), com.y(), com.z()}}, scene.focus, options.camera, 480, 360);
        render::FrameRenderer renderer(options);
        render::Image image;
        auto torso_blob = [&] {
            renderer.render(scene, nullptr, nullptr, 2.0, image);
            return find_blob(image, image.height,
                             [&](int x, int y) { return is_torso_colour(image.pixel(x, y)); });
        };
        // The whole robot: limbs in front of the torso hide bits of it.
        const Blob blob = torso_blob();
        REQUIRE(blob.pixels > 100);
        CHECK(std::fabs(blob.centroid.x - expected.x) < 3.5);
        CHECK(std::fabs(blob.centroid.y - expected.y) < 3.5);
        // The torso's shape alone, against its splatted silhouette (perspective moves a
        // silhouette's centroid off the projected centre by up to a pixel or two).
        std::vector<SceneShape> torso_shapes;
        for (const SceneShape& s : scene.shapes) {
            if (s.part == torso) torso_shapes.push_back(s);
        }
        REQUIRE(torso_shapes.size() == 1);
        scene.shapes = torso_shapes;
        const Blob alone = torso_blob();
        const Pixel splat = splat_centroid(torso_shapes[0], scene.focus, options.camera, 480, 360);
        INFO(name << ": centroid off by (" << blob.centroid.x - expected.x << ", "
                  << blob.centroid.y - expected.y << ") px, alone (" << alone.centroid.x - splat.x
                  << ", " << alone.centroid.y - splat.y << ") from the splat");
        CHECK(std::fabs(alone.centroid.x - splat.x) < 0.35);
        CHECK(std::fabs(alone.centroid.y - splat.y) < 0.35);
        CHECK(std::fabs(alone.centroid.x - expected.x) < 2.0);
        CHECK(std::fabs(alone.centroid.y - expected.y) < 2.0);
        // Off centre by much more than the tolerance, so the test tells places apart.
        CHECK(std::hypot(expected.x - 240, expected.y - 180) > 30);
    }
}

TEST_CASE("the default camera follows the torso from the side", "[render]") {
    auto env = stepped_env("Walker2D", 5, 20);
    Scene scene;
    REQUIRE(env->describe_scene(scene));
    render::FrameRenderer renderer(scene_only());
    render::Image image;
    renderer.render(scene, nullptr, nullptr, 2.0, image);
    const render::Camera& cam = renderer.camera();
    // Yaw 0, pitch -30: the eye 3 m away along -y, raised by 3 sin 30 = 1.5 m.
    const int torso = env->world().model().link_index("torso");
    const btVector3 com = env->world().link_position(torso);
    CHECK(cam.eye[0] == Approx(com.x()).margin(1e-9));
    CHECK(cam.eye[1] == Approx(com.y() - 3 * std::cos(kPi / 6)).margin(1e-9));
    CHECK(cam.eye[2] == Approx(com.z() + 1.5).margin(1e-9));
    const Blob blob = find_blob(image, image.height,
                                [&](int x, int y) { return is_torso_colour(image.pixel(x, y)); });
    CHECK(std::fabs(blob.centroid.x - 240) < 2.5);
    CHECK(std::fabs(blob.centroid.y - 180) < 2.5);
}

TEST_CASE("each shape covers the silhouette its size gives", "[render]") {
    // 100 pixels per metre; areas in pixels. Rotations about y turn the shapes in the image
    // plane, so the silhouettes keep their areas.
    struct Case {
        const char* what;
        SceneShape shape;
        double area;
    };
    std::vector<Case> cases;
    SceneShape s;
    s.kind = ShapeKind::kSphere;
    s.radius = 0.5;
    s.position = {{0.3, 0.0, -0.2}};
    cases.push_back({"sphere", s, kPi * 50 * 50});
    s.kind = ShapeKind::kCapsule;
    s.radius = 0.2;
    s.half_length = 0.6;
    s.rotation = rotation_about_y(0.7);
    cases.push_back({"capsule", s, 4 * 20 * 60 + kPi * 20 * 20});
    s.kind = ShapeKind::kCylinder;
    cases.push_back({"cylinder side-on", s, 4 * 20 * 60});
    s.rotation = {{1, 0, 0, 0, 0, -1, 0, 1, 0}};  // axis towards the camera
    cases.push_back({"cylinder end-on", s, kPi * 20 * 20});
    s.kind = ShapeKind::kBox;
    s.half_extents = {{0.5, 0.3, 0.25}};
    s.rotation = rotation_about_y(-0.4);
    cases.push_back({"box", s, 4 * 50 * 25});
    for (const Case& c : cases) {
        INFO(c.what);
        render::Image image;
        const render::SceneRenderer r = render_single(c.shape, image);
        const Blob blob = find_blob(image, 400, [&](int x, int y) {
            return r.shape_index()[static_cast<size_t>(y) * 400 + x] == 0;
        });
        CHECK(blob.pixels == Approx(c.area).epsilon(0.015));
        CHECK(blob.centroid.x == Approx(200 + 100 * c.shape.position[0]).margin(0.3));
        CHECK(blob.centroid.y == Approx(200 - 100 * c.shape.position[2]).margin(0.3));
    }
}

TEST_CASE("the z-buffer shows the nearer shape whatever the drawing order", "[render]") {
    SceneShape far_sphere, near_sphere;
    far_sphere.radius = near_sphere.radius = 0.5;
    far_sphere.position = {{-0.2, 0.0, 0.0}};
    near_sphere.position = {{0.2, -1.0, 0.0}};  // the planar camera looks along +y
    for (bool near_first : {false, true}) {
        Scene scene;
        scene.view = Scene::View::kPlanar;
        scene.planar_half_extent = 2.0;
        scene.shapes = near_first ? std::vector<SceneShape>{near_sphere, far_sphere}
                                  : std::vector<SceneShape>{far_sphere, near_sphere};
        const int near_index = near_first ? 0 : 1;
        render::Image image;
        image.resize(400, 400);
        render::SceneRenderer r;
        r.render(scene, render::planar_camera({{0, 0, 0}}, 2.0, 400, 400), band(image, 0, 400));
        auto owner = [&](double wx) {
            return r.shape_index()[200 * 400 + static_cast<int>(200 + 100 * wx)];
        };
        CHECK(owner(0.0) == near_index);       // both cover it
        CHECK(owner(-0.6) == 1 - near_index);  // only the far one
        CHECK(owner(0.6) == near_index);
        CHECK(r.depth()[200 * 400 + 200] < r.depth()[200 * 400 + 140]);
    }
}

TEST_CASE("the Bullet scene holds every geom of the robot file at its place", "[render]") {
    const std::map<std::string, size_t> geoms = {
        {"Hopper", 4}, {"Walker2D", 7}, {"HalfCheetah", 8}, {"Ant", 13}};
    for (const auto& [name, count] : geoms) {
        LocomotionEnv env(locomotion_config(name));
        std::vector<float> obs(env.spec().obs_dim);
        env.reset_to_joint_positions(std::vector<double>(env.spec().act_dim, 0.0), obs.data());
        Scene scene;
        REQUIRE(env.describe_scene(scene));
        CHECK(scene.shapes.size() == count);
        CHECK(scene.view == Scene::View::kTracking);
    }
    // Hopper at zero joint angles stands as hopper.xml writes it (global coordinates).
    LocomotionEnv hopper(locomotion_config("Hopper"));
    std::vector<float> obs(hopper.spec().obs_dim);
    hopper.reset_to_joint_positions({0, 0, 0}, obs.data());
    Scene scene;
    hopper.describe_scene(scene);
    auto axis = [](const SceneShape& s) {  // local z in the world: column 2 of the rotation
        return std::array<double, 3>{{s.rotation[2], s.rotation[5], s.rotation[8]}};
    };
    const SceneShape& torso = scene.shapes.front();  // fromto 0 0 1.45 0 0 1.05, size 0.05
    CHECK(torso.kind == ShapeKind::kCapsule);
    CHECK(torso.radius == Approx(0.05));
    CHECK(torso.half_length == Approx(0.2));
    CHECK(torso.position[2] == Approx(1.25));
    CHECK(std::fabs(axis(torso)[2]) == Approx(1.0));
    const SceneShape& foot = scene.shapes.back();  // fromto -0.13 0 0.1 0.26 0 0.1, size 0.06
    CHECK(foot.radius == Approx(0.06));
    CHECK(foot.half_length == Approx(0.195));
    CHECK(foot.position[0] == Approx(0.065));
    CHECK(foot.position[2] == Approx(0.1));
    CHECK(std::fabs(axis(foot)[0]) == Approx(1.0));
    CHECK(scene.focus[2] == Approx(1.25));
}

TEST_CASE("Pendulum's 2-D scene is the rod at its angle", "[render]") {
    envs::Pendulum pendulum;
    pendulum.set_state(0.7, 0.0);
    Scene scene;
    REQUIRE(pendulum.describe_scene(scene));
    CHECK(scene.view == Scene::View::kPlanar);
    const SceneShape& rod = scene.shapes.at(0);
    // Gymnasium draws theta = 0 upright, positive theta counter-clockwise: tip (-sin, cos).
    CHECK(rod.position[0] == Approx(-0.5 * std::sin(0.7)));
    CHECK(rod.position[2] == Approx(0.5 * std::cos(0.7)));
    CHECK(rod.rotation[2] == Approx(-std::sin(0.7)));
    CHECK(rod.rotation[8] == Approx(std::cos(0.7)));

    render::FrameRenderer renderer(scene_only(400, 400));
    render::Image image;
    renderer.render(scene, nullptr, nullptr, 2.0, image);
    const Blob red = find_blob(image, 400, [&](int x, int y) {
        const uint8_t* p = image.pixel(x, y);
        return p[0] > 60 && p[1] < p[0] * 0.5 && p[2] < p[0] * 0.5;
    });
    // The pivot dot (a disc at the origin, in front) hides that much of the rod's near end:
    // the visible red is the rod's silhouette minus the disc.
    const SceneShape& pivot = scene.shapes.at(1);
    const double rod_area = 4 * rod.radius * rod.half_length + kPi * rod.radius * rod.radius;
    const double dot_area = kPi * pivot.radius * pivot.radius;
    const double shift = rod_area / (rod_area - dot_area);
    const double px_per_m = 200 / scene.planar_half_extent;
    CHECK(red.pixels == Approx((rod_area - dot_area) * px_per_m * px_per_m).epsilon(0.02));
    CHECK(red.centroid.x == Approx(200 + px_per_m * rod.position[0] * shift).margin(0.5));
    CHECK(red.centroid.y == Approx(200 - px_per_m * rod.position[2] * shift).margin(0.5));
}

TEST_CASE("frames are identical while the robot stays and change when it moves", "[render]") {
    render::FrameRenderer renderer(scene_only());
    render::Image a, b;
    Scene scene;
    auto env = stepped_env("HalfCheetah", 2, 5);
    env->describe_scene(scene);
    renderer.render(scene, nullptr, nullptr, 2.0, a);
    env->describe_scene(scene);
    renderer.render(scene, nullptr, nullptr, 2.0, b);
    CHECK(a.rgb == b.rgb);
    std::vector<float> obs(env->spec().obs_dim);
    const std::vector<double> action(env->spec().act_dim, 1.0);
    env->step(action.data(), obs.data());
    env->describe_scene(scene);
    renderer.render(scene, nullptr, nullptr, 2.0, b);
    long changed = 0;
    for (size_t i = 0; i < a.rgb.size(); i += 3) changed += a.rgb[i] != b.rgb[i];
    CHECK(changed > 500);

    // Pendulum upright at rest with no torque is an equilibrium: stepping leaves it, and its
    // frame, exactly as they were.
    envs::Pendulum pendulum;
    pendulum.set_state(0.0, 0.0);
    render::FrameRenderer planar(scene_only());
    pendulum.describe_scene(scene);
    planar.render(scene, nullptr, nullptr, 2.0, a);
    const double zero = 0.0;
    float pobs[3];
    pendulum.step(&zero, pobs);
    pendulum.describe_scene(scene);
    planar.render(scene, nullptr, nullptr, 2.0, b);
    CHECK(a.rgb == b.rgb);
    pendulum.set_state(0.05, 0.0);
    pendulum.describe_scene(scene);
    planar.render(scene, nullptr, nullptr, 2.0, b);
    CHECK(a.rgb != b.rgb);
}

TEST_CASE("the same seed gives the same frames, another seed others", "[render]") {
    auto film = [](uint64_t seed) {
        LocomotionEnv env(locomotion_config("Walker2D"));
        std::vector<float> obs(env.spec().obs_dim);
        env.reset(seed, obs.data());
        render::FrameRenderer renderer(render::FrameOptions{});
        render::ActionHistory history(env.spec().act_dim, 122);
        render::StatusText status{"WALKER2D", 1, 0, 0.0, 0.0};
        std::mt19937_64 rng(seed);
        std::uniform_real_distribution<double> uniform(-1, 1);
        std::vector<double> a(env.spec().act_dim);
        std::vector<std::vector<uint8_t>> frames;
        Scene scene;
        render::Image image;
        for (int i = 0; i < 15; ++i) {
            for (double& x : a) x = uniform(rng);
            const StepOutcome out = env.step(a.data(), obs.data());
            history.push(a.data());
            status.step += 1;
            status.episode_return += out.reward;
            env.describe_scene(scene);
            renderer.render(scene, &status, &history, 2.0, image);
            frames.push_back(image.rgb);
        }
        return frames;
    };
    const auto first = film(11), again = film(11), other = film(12);
    CHECK(first == again);
    CHECK(first.front() != other.front());
}

TEST_CASE("the action strip plots each dimension in its lane at its value", "[render]") {
    // Five samples of a 10-sample window: the right 4/9 of the width.
    render::ActionHistory history(2, 10);
    for (int i = 0; i < 5; ++i) {
        const double a[2] = {0.5, -1.0};
        history.push(a);
    }
    CHECK(history.size() == 5);
    render::Image image;
    image.resize(200, 91);
    const render::ImageView view = band(image, 0, 91);
    render::draw_action_strip(view, history, 2.0);
    // Lanes below an 11-row title: (91 - 11) / 2 = 40 rows each; value a sits at
    // lane centre - a * (lane / 2 - 1).
    const int rows[2] = {static_cast<int>(std::lround(11 + 20 - 0.5 * 19)),
                         static_cast<int>(std::lround(11 + 40 + 20 + 1.0 * 19))};
    for (int j = 0; j < 2; ++j) {
        const uint8_t* probe = view.pixel(150, rows[j]);
        const uint8_t* left = view.pixel(0, rows[j]);  // older than the history: empty
        CHECK(probe[0] + probe[1] + probe[2] > 300);
        CHECK(left[0] + left[1] + left[2] < 120);
    }

    // The ring buffer keeps the newest `capacity` values, by age.
    render::ActionHistory ring(1, 4);
    for (int i = 1; i <= 6; ++i) {
        const double v = i / 10.0;
        ring.push(&v);
    }
    CHECK(ring.size() == 4);
    CHECK(ring.at(0, 0) == Approx(0.6));
    CHECK(ring.at(3, 0) == Approx(0.3));
    const double too_big = 3.0;
    ring.push(&too_big);
    CHECK(ring.at(0, 0) == 1.0);  // clipped to the normalised box
}

TEST_CASE("frame rates become exact fractions", "[render]") {
    const render::Rational bullet = render::to_rational(1.0 / 0.0165);
    CHECK(bullet.num == 2000);
    CHECK(bullet.den == 33);
    const render::Rational skip2 = render::to_rational(1.0 / (2 * 0.0165));
    CHECK(skip2.num == 1000);
    CHECK(skip2.den == 33);
    CHECK(render::to_rational(20.0).str() == "20/1");
    CHECK(render::to_rational(29.97).str() == "2997/100");
    CHECK_THROWS_AS(render::to_rational(0.0), std::invalid_argument);
}

TEST_CASE("video formats come from the extension", "[render]") {
    CHECK(render::record_format_of("a/b.mp4") == render::RecordFormat::kMp4);
    CHECK(render::record_format_of("B.GIF") == render::RecordFormat::kGif);
    CHECK_THROWS_WITH(render::record_format_of("clip.avi"), Catch::Contains("clip.avi"));
}

TEST_CASE("PNG frames: one for the reset state and one every k steps", "[render]") {
    char dir_template[] = "/tmp/acerac_render_test_XXXXXX";
    REQUIRE(mkdtemp(dir_template));
    const std::string dir = std::string(dir_template) + "/frames";
    envs::Pendulum pendulum;
    render::RecordOptions options;
    options.frame_skip = 3;
    options.frame.width = 64;
    options.frame.height = 48;
    render::Recorder recorder(pendulum.spec(), dir, render::RecordFormat::kPngFrames, options);
    CHECK(recorder.frame_rate().value() == Approx(20.0 / 3));
    float obs[3];
    pendulum.reset(1, obs);
    recorder.begin_episode(pendulum);
    const double a = 0.3;
    for (int i = 0; i < 10; ++i) {
        const StepOutcome out = pendulum.step(&a, obs);
        recorder.after_step(pendulum, &a, out.reward);
    }
    recorder.finish();
    CHECK(recorder.frames() == 1 + 10 / 3);
    long files = 0;
    for (int i = 0; i < 10; ++i) {
        char name[64];
        std::snprintf(name, sizeof name, "/frame_%06d.png", i);
        files += std::ifstream(dir + name).good();
    }
    CHECK(files == 4);
    std::filesystem::remove_all(dir_template);
}

TEST_CASE("the overlay numbers episodes from 0 as the rollout and evaluate CSVs do", "[render]") {
    char dir_template[] = "/tmp/acerac_render_test_XXXXXX";
    REQUIRE(mkdtemp(dir_template));
    envs::Pendulum pendulum;
    render::RecordOptions options;
    options.frame.width = 64;
    options.frame.height = 48;
    render::Recorder recorder(pendulum.spec(), std::string(dir_template) + "/frames",
                              render::RecordFormat::kPngFrames, options);
    render::StatusText none;
    none.label = "PENDULUM";
    CHECK(render::status_first_line(none) == "PENDULUM");  // no episode yet, no number
    float obs[3];
    for (int episode = 0; episode < 2; ++episode) {
        pendulum.reset(episode, obs);
        recorder.begin_episode(pendulum);
        CHECK(recorder.status().episode == episode);
        CHECK_THAT(render::status_first_line(recorder.status()),
                   Catch::EndsWith("  EPISODE " + std::to_string(episode)));
    }
    recorder.finish();
    std::filesystem::remove_all(dir_template);
}

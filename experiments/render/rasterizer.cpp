#include "experiments/render/rasterizer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace acerac::render {
namespace {

constexpr double kNear = 0.05;  // metres in front of the eye
constexpr float kFar = std::numeric_limits<float>::infinity();

struct V3 {
    double x, y, z;
};
inline V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline V3 operator*(double s, V3 a) { return {s * a.x, s * a.y, s * a.z}; }
inline double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline V3 v3(const Vec3& a) { return {a[0], a[1], a[2]}; }

// Rotation (row-major, local to world) applied and inverted.
struct Rotation {
    const double* m;
    V3 apply(V3 a) const {
        return {m[0] * a.x + m[1] * a.y + m[2] * a.z, m[3] * a.x + m[4] * a.y + m[5] * a.z,
                m[6] * a.x + m[7] * a.y + m[8] * a.z};
    }
    V3 inverse(V3 a) const {
        return {m[0] * a.x + m[3] * a.y + m[6] * a.z, m[1] * a.x + m[4] * a.y + m[7] * a.z,
                m[2] * a.x + m[5] * a.y + m[8] * a.z};
    }
};

// Ray-shape intersections in the shape's local frame: the nearest t > t_min of o + t d on the
// surface, with the unit outward normal there. `d` need not be unit length.
bool hit_sphere(V3 o, V3 d, double r, double t_min, double& t, V3& n) {
    const double a = dot(d, d), b = dot(o, d), c = dot(o, o) - r * r;
    const double disc = b * b - a * c;
    if (disc < 0) return false;
    t = (-b - std::sqrt(disc)) / a;
    if (t < t_min) return false;
    n = (1.0 / r) * (o + t * d);
    return true;
}

// The infinite cylinder x^2 + y^2 = r^2: entry t, or false if the ray misses it. `parallel`:
// the ray runs along the axis inside it.
bool hit_side(V3 o, V3 d, double r, double& t, bool& parallel) {
    const double a = d.x * d.x + d.y * d.y, b = o.x * d.x + o.y * d.y;
    const double c = o.x * o.x + o.y * o.y - r * r;
    parallel = a < 1e-18;
    if (parallel) return c <= 0;
    const double disc = b * b - a * c;
    if (disc < 0) return false;
    t = (-b - std::sqrt(disc)) / a;
    return true;
}

// The part shared by capsules and cylinders of half-height h along z: a hit on the side within
// |z| <= h (true, t and n set), or else the end the ray enters through (`cap`, +-h; false).
// `missed`: the ray misses the infinite side, or its side hit lies behind t_min.
bool hit_side_within(V3 o, V3 d, double r, double h, double t_min, double& t, V3& n, double& cap,
                     bool& missed) {
    bool parallel = false;
    missed = !hit_side(o, d, r, t, parallel);
    if (missed) return false;
    if (parallel) {
        cap = d.z < 0 ? h : -h;
        return false;
    }
    const double z = o.z + t * d.z;
    if (std::fabs(z) <= h) {
        missed = t < t_min;
        if (missed) return false;
        n = {(o.x + t * d.x) / r, (o.y + t * d.y) / r, 0};
        return true;
    }
    cap = z > 0 ? h : -h;
    return false;
}

bool hit_capsule(V3 o, V3 d, double r, double h, double t_min, double& t, V3& n) {
    double cap = 0;
    bool missed = false;
    if (hit_side_within(o, d, r, h, t_min, t, n, cap, missed)) return true;
    if (missed) return false;
    return hit_sphere({o.x, o.y, o.z - cap}, d, r, t_min, t, n);
}

bool hit_cylinder(V3 o, V3 d, double r, double h, double t_min, double& t, V3& n) {
    double cap = 0;
    bool missed = false;
    if (hit_side_within(o, d, r, h, t_min, t, n, cap, missed)) return true;
    if (missed || d.z == 0) return false;
    t = (cap - o.z) / d.z;
    const double x = o.x + t * d.x, y = o.y + t * d.y;
    if (t < t_min || x * x + y * y > r * r) return false;
    n = {0, 0, cap > 0 ? 1.0 : -1.0};
    return true;
}

bool hit_box(V3 o, V3 d, const double* half, double t_min, double& t, V3& n) {
    const double oo[3] = {o.x, o.y, o.z}, dd[3] = {d.x, d.y, d.z};
    double t0 = -std::numeric_limits<double>::infinity();
    double t1 = std::numeric_limits<double>::infinity();
    int axis = 0;
    double sign = 1;
    for (int k = 0; k < 3; ++k) {
        if (dd[k] == 0) {
            if (std::fabs(oo[k]) > half[k]) return false;
            continue;
        }
        const double inv = 1.0 / dd[k];
        double a = (-half[k] - oo[k]) * inv, b = (half[k] - oo[k]) * inv;
        if (a > b) std::swap(a, b);
        if (a > t0) t0 = a, axis = k, sign = dd[k] > 0 ? -1.0 : 1.0;
        t1 = std::min(t1, b);
    }
    if (t0 > t1 || t0 < t_min) return false;
    t = t0;
    n = {axis == 0 ? sign : 0, axis == 1 ? sign : 0, axis == 2 ? sign : 0};
    return true;
}

bool hit_shape(const SceneShape& s, V3 o, V3 d, double t_min, double& t, V3& n) {
    switch (s.kind) {
        case ShapeKind::kSphere:
            return hit_sphere(o, d, s.radius, t_min, t, n);
        case ShapeKind::kCapsule:
            return hit_capsule(o, d, s.radius, s.half_length, t_min, t, n);
        case ShapeKind::kCylinder:
            return hit_cylinder(o, d, s.radius, s.half_length, t_min, t, n);
        case ShapeKind::kBox:
            return hit_box(o, d, s.half_extents.data(), t_min, t, n);
    }
    return false;
}

V3 local_half_extents(const SceneShape& s) {
    switch (s.kind) {
        case ShapeKind::kSphere:
            return {s.radius, s.radius, s.radius};
        case ShapeKind::kCapsule:
            return {s.radius, s.radius, s.half_length + s.radius};
        case ShapeKind::kCylinder:
            return {s.radius, s.radius, s.half_length};
        case ShapeKind::kBox:
            return v3(s.half_extents);
    }
    return {0, 0, 0};
}

struct PixelRect {
    int x0 = 0, y0 = 0, x1 = -1, y1 = -1;  // inclusive; empty when x1 < x0
};

// Screen rectangle covering the given world points (the whole screen if one is behind the eye).
template <class Points>
PixelRect screen_rect(const Camera& cam, const Points& points, int n) {
    const V3 eye = v3(cam.eye), f = v3(cam.forward), r = v3(cam.right), u = v3(cam.up);
    const double aspect = static_cast<double>(cam.width) / cam.height;
    double lo_x = 1e300, hi_x = -1e300, lo_y = 1e300, hi_y = -1e300;
    for (int i = 0; i < n; ++i) {
        const V3 rel = points[i] - eye;
        double sx = dot(rel, r), sy = dot(rel, u);
        if (!cam.orthographic) {
            const double z = dot(rel, f);
            if (z < kNear) return {0, 0, cam.width - 1, cam.height - 1};
            sx /= z, sy /= z;
        }
        const double px = (sx / (cam.half_height * aspect) + 1.0) * 0.5 * cam.width;
        const double py = (1.0 - sy / cam.half_height) * 0.5 * cam.height;
        lo_x = std::min(lo_x, px), hi_x = std::max(hi_x, px);
        lo_y = std::min(lo_y, py), hi_y = std::max(hi_y, py);
    }
    PixelRect rect;
    if (!(hi_x >= 0 && hi_y >= 0 && lo_x < cam.width && lo_y < cam.height)) return rect;
    rect.x0 = std::max(0, static_cast<int>(std::floor(lo_x)));
    rect.y0 = std::max(0, static_cast<int>(std::floor(lo_y)));
    rect.x1 = std::min(cam.width - 1, static_cast<int>(std::floor(hi_x)));
    rect.y1 = std::min(cam.height - 1, static_cast<int>(std::floor(hi_y)));
    return rect;
}

// The 8 corners of the shape's local bounding box, in the world.
void bounding_corners(const SceneShape& s, V3 (&out)[8]) {
    const V3 h = local_half_extents(s), p = v3(s.position);
    const Rotation rot{s.rotation.data()};
    for (int i = 0; i < 8; ++i) {
        const V3 c{(i & 1) ? h.x : -h.x, (i & 2) ? h.y : -h.y, (i & 4) ? h.z : -h.z};
        out[i] = rot.apply(c) + p;
    }
}

inline long fast_floor(double a) {
    const long i = static_cast<long>(a);
    return i - (a < static_cast<double>(i));
}

inline uint8_t to_byte(double v) {
    return static_cast<uint8_t>(std::clamp(v, 0.0, 1.0) * 255.0 + 0.5);
}

Rgb8 to_rgb8(double r, double g, double b) { return {to_byte(r), to_byte(g), to_byte(b)}; }

}  // namespace

void SceneRenderer::render(const Scene& scene, const Camera& camera, const ImageView& target) {
    if (target.width != camera.width || target.height != camera.height) {
        throw std::invalid_argument("SceneRenderer: target and camera sizes differ");
    }
    const size_t n = static_cast<size_t>(camera.width) * camera.height;
    depth_.resize(n);  // every pixel is written by the background
    if (scene.view == Scene::View::kPlanar) std::fill(depth_.begin(), depth_.end(), kFar);
    shape_index_.assign(n, -1);
    // The light: mostly from above, a little from behind the camera and its left, so the faces
    // turned to the camera are lit and shadows fall just behind the bodies.
    const V3 f = v3(camera.forward), r = v3(camera.right);
    const V3 light = V3{0, 0, 1} + (-0.4) * V3{f.x, f.y, 0} + (-0.3) * V3{r.x, r.y, 0};
    const double len = std::sqrt(dot(light, light));
    light_ = {{light.x / len, light.y / len, light.z / len}};

    draw_background(scene, camera, target);
    if (scene.view == Scene::View::kTracking && options_.shadows) {
        draw_shadows(scene, camera, target);
    }
    for (size_t i = 0; i < scene.shapes.size(); ++i) {
        draw_shape(scene.shapes[i], static_cast<int>(i), camera, target);
    }
}

void SceneRenderer::draw_background(const Scene& scene, const Camera& cam,
                                    const ImageView& target) {
    if (scene.view == Scene::View::kPlanar) {
        target.fill({245, 245, 245});
        return;
    }
    const double lit = options_.ambient + (1.0 - options_.ambient) * light_[2];
    const double light_sq[3] = {0.80 * lit, 0.80 * lit, 0.78 * lit};
    const double dark_sq[3] = {0.52 * lit, 0.55 * lit, 0.60 * lit};
    const double haze[3] = {0.76, 0.81, 0.87}, zenith[3] = {0.42, 0.60, 0.84};
    const V3 eye = v3(cam.eye), f = v3(cam.forward), r = v3(cam.right), u = v3(cam.up);
    const double du = cam.u(1) - cam.u(0);
    const double inv_size = 1.0 / options_.checker_size;
    constexpr double kFogStart = 15.0, kFogEnd = 40.0;
    // The tracking camera does not roll, so a pixel row is one depth on the floor; a rolled
    // camera takes the per-pixel path.
    const bool level = std::fabs(r.z) < 1e-12;
    for (int y = 0; y < cam.height; ++y) {
        const V3 d0 = f + cam.v(y + 0.5) * u + cam.u(0.5) * r;
        const V3 step = du * r;
        float* depth = depth_.data() + static_cast<size_t>(y) * cam.width;
        // Sky: a vertical gradient by the elevation of the row's centre ray.
        const V3 mid = d0 + (0.5 * (cam.width - 1)) * step;
        const double k_sky = std::sqrt(std::clamp(mid.z / std::sqrt(dot(mid, mid)), 0.0, 1.0));
        Rgb8 sky = to_rgb8((1 - k_sky) * haze[0] + k_sky * zenith[0],
                           (1 - k_sky) * haze[1] + k_sky * zenith[1],
                           (1 - k_sky) * haze[2] + k_sky * zenith[2]);
        Rgb8 row_colour[2];
        auto floor_colours = [&](double t) {
            // Distant squares fade into the haze instead of aliasing.
            const double k = std::clamp((t - kFogStart) / (kFogEnd - kFogStart), 0.0, 1.0);
            for (int c = 0; c < 2; ++c) {
                const double* sq = c ? dark_sq : light_sq;
                row_colour[c] =
                    to_rgb8((1 - k) * sq[0] + k * haze[0], (1 - k) * sq[1] + k * haze[1],
                            (1 - k) * sq[2] + k * haze[2]);
            }
        };
        double t_row = d0.z < -1e-12 ? -eye.z / d0.z : -1.0;
        if (level && t_row <= 0) {
            for (int x = 0; x < cam.width; ++x) target.set(x, y, sky), depth[x] = kFar;
            continue;
        }
        if (level) floor_colours(t_row);
        V3 d = d0;
        for (int x = 0; x < cam.width; ++x, d = d + step) {
            const double t = level ? t_row : (d.z < -1e-12 ? -eye.z / d.z : -1.0);
            if (t <= 0) {
                target.set(x, y, sky);
                depth[x] = kFar;
                continue;
            }
            if (!level) floor_colours(t);
            const double fx = eye.x + t * d.x, fy = eye.y + t * d.y;
            const long cell = fast_floor(fx * inv_size) + fast_floor(fy * inv_size);
            target.set(x, y, row_colour[cell & 1]);
            depth[x] = static_cast<float>(t);
        }
    }
}

void SceneRenderer::draw_shadows(const Scene& scene, const Camera& cam, const ImageView& target) {
    const size_t n = static_cast<size_t>(cam.width) * cam.height;
    shadow_.assign(n, 0);
    const V3 eye = v3(cam.eye), f = v3(cam.forward), r = v3(cam.right), u = v3(cam.up);
    const V3 light = v3(light_);
    PixelRect all;  // union of the shadow footprints: the pixels to darken
    all.x0 = cam.width, all.y0 = cam.height;
    for (const SceneShape& s : scene.shapes) {
        // Footprint: the bounding box's corners projected along the light onto the floor.
        V3 corners[8];
        bounding_corners(s, corners);
        for (V3& c : corners) c = c - (c.z / light.z) * light;
        const PixelRect rect = screen_rect(cam, corners, 8);
        if (rect.x1 < rect.x0 || rect.y1 < rect.y0) continue;
        all.x0 = std::min(all.x0, rect.x0), all.y0 = std::min(all.y0, rect.y0);
        all.x1 = std::max(all.x1, rect.x1), all.y1 = std::max(all.y1, rect.y1);
        const Rotation rot{s.rotation.data()};
        const V3 p = v3(s.position), dl = rot.inverse(light);
        for (int y = rect.y0; y <= rect.y1; ++y) {
            const V3 row = f + cam.v(y + 0.5) * u;
            for (int x = rect.x0; x <= rect.x1; ++x) {
                const size_t i = static_cast<size_t>(y) * cam.width + x;
                if (shadow_[i] || !(depth_[i] < kFar)) continue;  // already dark, or sky
                const V3 floor_point =
                    eye + static_cast<double>(depth_[i]) * (row + cam.u(x + 0.5) * r);
                double t;
                V3 normal;
                if (hit_shape(s, rot.inverse(floor_point - p), dl, 1e-9, t, normal)) {
                    shadow_[i] = 1;
                }
            }
        }
    }
    // A shadowed floor pixel gets the ambient light only.
    const double lit = options_.ambient + (1.0 - options_.ambient) * light_[2];
    const int k = static_cast<int>(std::lround(256.0 * options_.ambient / lit));
    for (int y = all.y0; y <= all.y1; ++y) {
        for (int x = all.x0; x <= all.x1; ++x) {
            if (!shadow_[static_cast<size_t>(y) * cam.width + x]) continue;
            uint8_t* px = target.pixel(x, y);
            for (int c = 0; c < 3; ++c) px[c] = static_cast<uint8_t>((px[c] * k) >> 8);
        }
    }
}

void SceneRenderer::draw_shape(const SceneShape& s, int index, const Camera& cam,
                               const ImageView& target) {
    V3 corners[8];
    bounding_corners(s, corners);
    const PixelRect rect = screen_rect(cam, corners, 8);
    if (rect.x1 < rect.x0 || rect.y1 < rect.y0) return;

    // The pixel rays in the shape's frame are affine in the image-plane offsets (u, v):
    // origin o0 + u ou + v ov, direction d0 + u du + v dv.
    const Rotation rot{s.rotation.data()};
    const V3 rel_eye = rot.inverse(v3(cam.eye) - v3(s.position));
    const V3 f = rot.inverse(v3(cam.forward)), r = rot.inverse(v3(cam.right)),
             up = rot.inverse(v3(cam.up));
    const V3 zero{0, 0, 0};
    const V3 o0 = rel_eye, ou = cam.orthographic ? r : zero, ov = cam.orthographic ? up : zero;
    const V3 d0 = f, du = cam.orthographic ? zero : r, dv = cam.orthographic ? zero : up;
    const V3 light = rot.inverse(v3(light_));
    const double ambient = options_.ambient, diffuse = 1.0 - options_.ambient;
    const double colour[3] = {s.colour.r, s.colour.g, s.colour.b};
    const double t_min = cam.orthographic ? 0.0 : kNear;
    const double step = cam.u(1) - cam.u(0), u_start = cam.u(rect.x0 + 0.5);

    for (int y = rect.y0; y <= rect.y1; ++y) {
        const double v = cam.v(y + 0.5);
        V3 o = o0 + v * ov + u_start * ou, d = d0 + v * dv + u_start * du;
        const V3 o_step = step * ou, d_step = step * du;
        float* depth = depth_.data() + static_cast<size_t>(y) * cam.width;
        int* owner = shape_index_.data() + static_cast<size_t>(y) * cam.width;
        for (int x = rect.x0; x <= rect.x1; ++x, o = o + o_step, d = d + d_step) {
            double t;
            V3 n;
            if (!hit_shape(s, o, d, t_min, t, n) || !(t < depth[x])) continue;
            depth[x] = static_cast<float>(t);
            owner[x] = index;
            const double lum = ambient + diffuse * std::max(0.0, dot(n, light));
            target.set(x, y, to_rgb8(colour[0] * lum, colour[1] * lum, colour[2] * lum));
        }
    }
}

}  // namespace acerac::render

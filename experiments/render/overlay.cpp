#include "experiments/render/overlay.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include "experiments/render/font.h"

namespace acerac::render {
namespace {

constexpr Rgb8 kLaneColours[] = {{255, 170, 60}, {90, 170, 255},  {120, 220, 120}, {240, 110, 200},
                                 {255, 230, 90}, {110, 230, 230}, {200, 150, 255}, {255, 120, 110}};

// A 1-pixel line from (x0, y0) to (x1, y1), clipped to the view.
void draw_line(const ImageView& view, int x0, int y0, int x1, int y1, Rgb8 c) {
    const int n = std::max(std::abs(x1 - x0), std::abs(y1 - y0));
    for (int i = 0; i <= n; ++i) {
        const double s = n == 0 ? 0.0 : static_cast<double>(i) / n;
        const int x = static_cast<int>(std::lround(x0 + s * (x1 - x0)));
        const int y = static_cast<int>(std::lround(y0 + s * (y1 - y0)));
        if (x >= 0 && x < view.width && y >= 0 && y < view.height) view.set(x, y, c);
    }
}

std::string fixed(double v, int decimals) {
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, "%.*f", decimals, v);
    return buffer;
}

}  // namespace

ActionHistory::ActionHistory(int act_dim, int capacity) : act_dim_(act_dim), capacity_(capacity) {
    if (act_dim < 1 || capacity < 2) {
        throw std::invalid_argument("ActionHistory needs act_dim >= 1 and capacity >= 2");
    }
    values_.assign(static_cast<size_t>(act_dim) * capacity, 0.0);
}

template <class T>
void ActionHistory::push_values(const T* action) {
    double* slot = values_.data() + static_cast<size_t>(head_) * act_dim_;
    for (int j = 0; j < act_dim_; ++j)
        slot[j] = std::clamp(static_cast<double>(action[j]), -1.0, 1.0);
    head_ = (head_ + 1) % capacity_;
    size_ = std::min(size_ + 1, capacity_);
}

void ActionHistory::push(const double* action) { push_values(action); }
void ActionHistory::push(const float* action) { push_values(action); }

int text_scale(int width) { return width < 400 ? 1 : width / 240; }

std::string status_first_line(const StatusText& s) {
    std::string first = s.label;
    if (s.episode >= 0)
        first += (first.empty() ? "" : "  ") + std::string("EPISODE ") + std::to_string(s.episode);
    return first;
}

std::string status_second_line(const StatusText& s) {
    return "STEP " + std::to_string(s.step) + "  T " + fixed(s.time, 2) + " S  RETURN " +
           fixed(s.episode_return, 1);
}

void draw_status(const ImageView& view, const StatusText& s) {
    const int scale = text_scale(view.width);
    const int line = (kGlyphHeight + 3) * scale;
    const Rgb8 white{250, 250, 250};
    draw_text(view, 2 * scale, 2 * scale, status_first_line(s), scale, white);
    draw_text(view, 2 * scale, 2 * scale + line, status_second_line(s), scale, white);
}

void draw_action_strip(const ImageView& view, const ActionHistory& h, double seconds) {
    view.fill({28, 30, 36});
    const int title_h = kGlyphHeight + 4;
    draw_text(view, 3, 2, "ACTIONS, LAST " + fixed(seconds, 1) + " S", 1, {170, 170, 180}, false);
    const int d = h.act_dim();
    const double lane = static_cast<double>(view.height - title_h) / d;
    const int capacity = h.capacity();
    // Newest sample at the right edge; `capacity` samples span the width.
    auto x_of = [&](int age) {
        return static_cast<int>(std::lround((view.width - 1) * (1.0 - age / (capacity - 1.0))));
    };
    for (int j = 0; j < d; ++j) {
        const double top = title_h + j * lane;
        const double half = 0.5 * lane - 1.0;  // |a| = 1 reaches one pixel short of the lane edge
        const int zero = static_cast<int>(std::lround(top + 0.5 * lane));
        auto y_of = [&](double a) {
            return static_cast<int>(std::lround(top + 0.5 * lane - a * half));
        };
        draw_line(view, 0, zero, view.width - 1, zero, {60, 62, 72});
        const Rgb8 c = kLaneColours[j % 8];
        for (int age = 0; age + 1 < h.size(); ++age) {
            draw_line(view, x_of(age), y_of(h.at(age, j)), x_of(age + 1), y_of(h.at(age + 1, j)),
                      c);
        }
        if (h.size() == 1) view.set(x_of(0), y_of(h.at(0, j)), c);
    }
}

}  // namespace acerac::render

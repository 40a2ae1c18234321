// What is drawn over and under the scene: a status text (label, episode, step, simulated time,
// return so far) and a strip plotting every action dimension over the last seconds, one lane per
// dimension, so smooth (autocorrelated) and white exploration look different.
#pragma once

#include <string>
#include <vector>

#include "experiments/render/image.h"

namespace acerac::render {

// The last `capacity` actions (normalised units, clipped to [-1, 1]), newest last.
class ActionHistory {
  public:
    ActionHistory(int act_dim, int capacity);

    void clear() { size_ = 0; }
    void push(const double* action);
    void push(const float* action);

    int act_dim() const { return act_dim_; }
    int capacity() const { return capacity_; }
    int size() const { return size_; }
    // Dimension j of the action `age` steps ago (0: newest, < size()).
    double at(int age, int j) const {
        const int slot = (head_ - 1 - age + capacity_) % capacity_;
        return values_[static_cast<size_t>(slot) * act_dim_ + j];
    }

  private:
    template <class T>
    void push_values(const T* action);

    int act_dim_, capacity_;
    int head_ = 0, size_ = 0;  // next slot to write, number of valid slots
    std::vector<double> values_;
};

struct StatusText {
    std::string label;  // e.g. the env and policy
    int episode = -1;   // numbered from 0, as rollout's and evaluate's CSV rows; -1: none yet
    int step = 0;       // steps taken in the episode
    double time = 0.0;  // simulated seconds in the episode
    double episode_return = 0.0;
};

// Two lines in the top-left corner of `view`: these two texts.
void draw_status(const ImageView& view, const StatusText& status);
std::string status_first_line(const StatusText& status);   // label and episode
std::string status_second_line(const StatusText& status);  // step, time and return

// Fills `view` with the action strip; `seconds` is the time the full width spans.
void draw_action_strip(const ImageView& view, const ActionHistory& history, double seconds);

// Text scale for an image this wide (1 below 400 pixels).
int text_scale(int width);

}  // namespace acerac::render

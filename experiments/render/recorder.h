// Recording episodes as a video (MP4, GIF) or PNG frames: the one entry point for every command
// that records. Usage, with any acerac::Env whose describe_scene works:
//
//     render::Recorder rec(env.spec(), "out.mp4", render::record_format_of("out.mp4"));
//     env.reset(seed, obs);
//     rec.begin_episode(env);                    // a frame of the initial state
//     while (...) {
//         StepOutcome s = env.step(env_action, obs);
//         rec.after_step(env, action, s.reward); // normalised action; a frame every k steps
//     }
//     rec.finish();                              // the file appears (atomically) here
//
// Frames play at the env's real time (1 / (k * control_dt)) unless an fps is given.
#pragma once

#include <memory>
#include <string>

#include "acerac/core/env/env.h"
#include "acerac/core/env/scene.h"
#include "experiments/render/encoders.h"
#include "experiments/render/frame.h"
#include "experiments/render/overlay.h"

namespace acerac::render {

enum class RecordFormat { kMp4, kGif, kPngFrames };

// Format of a video path by its extension (.mp4 or .gif, any case); throws
// std::invalid_argument naming the path otherwise.
RecordFormat record_format_of(const std::string& path);

// GIF frame delays are whole hundredths of a second and browsers slow down delays under 2.
constexpr double kGifMaxFps = 50.0;

struct RecordOptions {
    FrameOptions frame;
    int frame_skip = 0;  // a frame every k steps; 0: every step (GIF: the smallest k <= 50 fps)
    double fps = 0.0;    // playback rate; 0: real time
    std::string label;   // first overlay line (default: the env's name)
    double strip_seconds = 2.0;  // time the action strip spans
};

class Recorder {
  public:
    // `target`: the video file, or the folder for kPngFrames (created if missing; frames are
    // frame_000000.png, ...). Throws std::invalid_argument naming the bad value (options,
    // unwritable target, missing ffmpeg, an fps GIF cannot play).
    Recorder(const EnvSpec& spec, const std::string& target, RecordFormat format,
             const RecordOptions& options = {});
    ~Recorder();
    Recorder(const Recorder&) = delete;
    Recorder& operator=(const Recorder&) = delete;

    // After env.reset(): starts the overlay's episode and records the initial state. Throws
    // std::invalid_argument if the env cannot describe its scene.
    void begin_episode(const Env& env);
    // What the overlay shows now (episode numbered from 0, as the CSVs number them).
    const StatusText& status() const { return status_; }
    // After each env.step(): the agent's action in normalised units [-1, 1] and the reward.
    void after_step(const Env& env, const double* action, double reward);
    void after_step(const Env& env, const float* action, double reward);
    // Completes the output; throws std::runtime_error if the encoder failed.
    void finish();

    long frames() const { return frames_; }
    int frame_skip() const { return frame_skip_; }
    Rational frame_rate() const { return rate_; }
    // The last frame recorded.
    const Image& last_frame() const { return image_; }

  private:
    template <class T>
    void step_impl(const Env& env, const T* action, double reward);
    void record_frame(const Env& env);

    EnvSpec spec_;
    std::string target_;
    RecordFormat format_;
    RecordOptions options_;
    int frame_skip_ = 1;
    Rational rate_;
    FrameRenderer renderer_;
    ActionHistory actions_;
    StatusText status_;
    Scene scene_;
    Image image_;
    std::unique_ptr<VideoEncoder> video_;
    long frames_ = 0;
};

}  // namespace acerac::render

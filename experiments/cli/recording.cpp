#include "experiments/cli/recording.h"

#include <torch/torch.h>

#include <stdexcept>

#include "acerac/core/env/env_registry.h"

namespace acerac::cli {

namespace {
const char* const kFrameFlags[] = {"--frame-skip",      "--fps",        "--width",       "--height",
                                   "--camera-distance", "--camera-yaw", "--camera-pitch"};
}  // namespace

void add_recording_flags(CLI::App* cmd, RecordingArgs& args, bool with_targets) {
    render::RecordOptions& r = args.options;
    if (with_targets) {
        auto* record = cmd->add_option(
            "--record", args.record,
            "film the episodes into this video: .mp4 (H.264) or .gif, by the extension");
        cmd->add_option("--frames", args.frames, "film the episodes as PNG frames into this folder")
            ->excludes(record);
    }
    cmd->add_option("--frame-skip", r.frame_skip,
                    "a frame every k steps (default 1; GIF: the fewest that stay <= 50 frames/s)");
    cmd->add_option("--fps", r.fps, "playback frames/s (default: real time, 1/(k*control_dt))");
    cmd->add_option("--width", r.frame.width, "frame width in pixels")->capture_default_str();
    cmd->add_option("--height", r.frame.height,
                    "frame height in pixels (the action strip is a quarter)")
        ->capture_default_str();
    cmd->add_option("--camera-distance", r.frame.camera.distance, "metres from the torso")
        ->capture_default_str();
    cmd->add_option("--camera-yaw", r.frame.camera.yaw, "degrees about z; 0 is the side view")
        ->capture_default_str();
    cmd->add_option("--camera-pitch", r.frame.camera.pitch, "degrees; negative looks down")
        ->capture_default_str();
}

void check_recording_flags(const CLI::App* cmd, const RecordingArgs& args, bool filming) {
    for (const char* flag : kFrameFlags) {
        if (cmd->count(flag) && !filming) {
            throw std::invalid_argument(
                std::string(flag) + " needs something to film (" +
                (cmd->get_option_no_throw("--record") ? "--record or --frames" : "--record-every") +
                ")");
        }
    }
    const render::RecordOptions& r = args.options;
    if (cmd->count("--frame-skip") && r.frame_skip < 1) {
        throw std::invalid_argument("--frame-skip must be >= 1 (got " +
                                    std::to_string(r.frame_skip) + ")");
    }
    if (cmd->count("--fps") && !(r.fps > 0)) {
        throw std::invalid_argument("--fps must be > 0 (got " + std::to_string(r.fps) + ")");
    }
}

std::unique_ptr<render::Recorder> make_recorder(const RecordingArgs& args, const EnvSpec& spec,
                                                const std::string& label) {
    render::RecordOptions options = args.options;
    options.label = label;
    if (!args.frames.empty()) {
        return std::make_unique<render::Recorder>(spec, args.frames,
                                                  render::RecordFormat::kPngFrames, options);
    }
    return std::make_unique<render::Recorder>(spec, args.record,
                                              render::record_format_of(args.record), options);
}

std::vector<FilmedEpisode> film_policy(Agent& agent, const std::string& env_name,
                                       const EnvOptions& env_options, int64_t episodes,
                                       uint64_t seed, render::Recorder& recorder) {
    torch::NoGradGuard no_grad;
    std::vector<FilmedEpisode> filmed;
    for (int64_t k = 0; k < episodes; ++k) {
        const std::unique_ptr<Env> env = env_registry().make(env_name, env_options);
        const EnvSpec& spec = env->spec();
        torch::Tensor obs = torch::zeros({1, spec.obs_dim}, torch::kFloat32);
        const torch::Tensor start = torch::ones({1}, torch::kBool);
        const torch::Tensor running = torch::zeros({1}, torch::kBool);
        std::vector<double> env_action(spec.act_dim);
        env->reset(seed + static_cast<uint64_t>(k), obs.data_ptr<float>());
        recorder.begin_episode(*env);
        FilmedEpisode episode;
        for (bool first = true;; first = false) {
            const torch::Tensor action =
                agent.act(obs, first ? start : running, ActMode::kDeterministic).contiguous();
            const float* a = action.data_ptr<float>();
            // The VecEnv's mapping of normalised actions to env units (the env clips).
            for (int j = 0; j < spec.act_dim; ++j) {
                const double lo = spec.action_low[j], hi = spec.action_high[j];
                env_action[j] = 0.5 * (hi + lo) + 0.5 * (hi - lo) * static_cast<double>(a[j]);
            }
            const StepOutcome out = env->step(env_action.data(), obs.data_ptr<float>());
            recorder.after_step(*env, a, out.reward);
            episode.episode_return += out.reward;
            ++episode.length;
            if (out.terminated || out.truncated) break;
        }
        filmed.push_back(episode);
    }
    return filmed;
}

}  // namespace acerac::cli

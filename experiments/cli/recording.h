// Filming from the command line: the recording flags every filming subcommand shares (rollout,
// evaluate, train) and filming an agent's deterministic policy (docs/rendering.md).
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "acerac/core/agent/agent.h"
#include "acerac/core/env/env.h"
#include "experiments/render/recorder.h"

namespace acerac::cli {

struct RecordingArgs {
    std::string record;  // video file (.mp4, .gif)
    std::string frames;  // folder for PNG frames
    render::RecordOptions options;
    bool wanted() const { return !record.empty() || !frames.empty(); }
};

// --record, --frames and the frame, camera and rate flags. with_targets = false leaves out
// --record/--frames (train names its own files: --record-every).
void add_recording_flags(CLI::App* cmd, RecordingArgs& args, bool with_targets = true);
// After parsing: a frame or camera flag without anything to film, or a bad value, throws
// std::invalid_argument naming the flag. filming: whether this command films at all.
void check_recording_flags(const CLI::App* cmd, const RecordingArgs& args, bool filming);

// The Recorder of a video (format by the extension) or of a PNG folder; label: the overlay's
// first line.
std::unique_ptr<render::Recorder> make_recorder(const RecordingArgs& args, const EnvSpec& spec,
                                                const std::string& label);

struct FilmedEpisode {
    double episode_return = 0;
    int64_t length = 0;
};

// Episode k on a fresh env seeded seed + k, acting with the policy's mean. A fresh env's first
// reset is what each slot of evaluate()'s fresh VecEnv does, so `acerac evaluate` films exactly
// the episodes it scores. The agent's exploration state is untouched.
std::vector<FilmedEpisode> film_policy(Agent& agent, const std::string& env_name,
                                       const EnvOptions& env_options, int64_t episodes,
                                       uint64_t seed, render::Recorder& recorder);

}  // namespace acerac::cli

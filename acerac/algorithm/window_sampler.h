// Episode-respecting windows for ACERAC's replay (docs/acerac.md#replay-windows).
//
// A window starts at a uniformly drawn stored transition i of one env column and holds up to τ
// consecutive transitions i, i+1, …, i+L-1 of that env. It never crosses an episode end: it stops
// after the first step that is terminated or truncated (the two stay apart in the storage, so the
// TD can bootstrap through a truncation), and at the newest stored row. The predecessor i-1 is
// attached when it belongs to the same episode, i.e. when s_i does not start an episode and row
// i-1 is still stored (not overwritten by the ring, not before the first row).
//
// The storage must have bool fields "terminated", "truncated" and "episode_start".
#pragma once

#include <torch/types.h>

#include <cstdint>
#include <string>

#include "acerac/core/agent/replay.h"

namespace acerac::algorithm {

struct Windows {
    torch::Tensor env;       // [B] int64, env column of each window
    torch::Tensor rows;      // [B, τ] int64 ring rows i+k (mod capacity); rows past L are unused
    torch::Tensor prev_row;  // [B] int64 ring row i-1 (mod capacity); meaningful where has_prev
    torch::Tensor length;    // [B] int64, L in 1..τ
    torch::Tensor has_prev;  // [B] bool, the predecessor is in the same episode
    torch::Tensor valid;     // [B, τ] bool, k < L
};

class WindowSampler {
  public:
    // B windows of at most τ steps with starts uniform over every stored (row, env) pair,
    // drawn from generator (the agent's sampling stream).
    static Windows sample(const ReplayStorage& storage, int64_t batch_size, int64_t window_length,
                          torch::Generator& generator);

    // The windows starting at the given rows/envs ([B] int64 each); what sample() uses after
    // drawing the starts. Throws std::invalid_argument for rows that are not stored.
    static Windows windows_at(const ReplayStorage& storage, const torch::Tensor& start_rows,
                              const torch::Tensor& envs, int64_t window_length);

    // field[rows, env] → [B, τ, ...shape] and field[prev_row, env] → [B, ...shape].
    static torch::Tensor gather(const ReplayStorage& storage, const std::string& name,
                                const Windows& windows);
    static torch::Tensor gather_prev(const ReplayStorage& storage, const std::string& name,
                                     const Windows& windows);
};

}  // namespace acerac::algorithm

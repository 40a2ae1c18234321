// Replay storage: a ring buffer of named tensors, kept apart from the samplers that read it.
//
// Layout: every field is stored as [capacity, num_envs, ...]: row t holds the t-th transition of
// each training env, so consecutive rows of one env column are consecutive time steps of that
// env (what window samplers need), whatever the number of envs.
#pragma once

#include <torch/types.h>

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "acerac/core/archive/tensor_archive.h"

namespace acerac {

struct ReplayField {
    std::string name;
    std::vector<int64_t> shape;  // per-transition shape, e.g. {obs_dim}; {} for scalars
    torch::ScalarType dtype = torch::kFloat32;
};

class ReplayStorage {
  public:
    // Refuses (std::invalid_argument) a size whose memory exceeds what is available, naming
    // `what` (e.g. "--buffer-size 1000000") in the message.
    ReplayStorage(int64_t capacity, int num_envs, std::vector<ReplayField> fields,
                  const std::string& what = "replay storage");

    // Bytes one transition takes (all fields), and the storage of capacity x num_envs of them.
    static double transition_bytes(const std::vector<ReplayField>& fields);
    static double bytes_needed(int64_t capacity, int num_envs,
                               const std::vector<ReplayField>& fields);

    // Appends one row: for every field, a tensor [num_envs, ...shape]. Fields must all be given.
    void add(const std::vector<std::pair<std::string, torch::Tensor>>& row);

    // [capacity, num_envs, ...shape]; rows >= size() are not valid yet. The stored values: what
    // a sampler reads goes through read().
    const torch::Tensor& field(const std::string& name) const;
    bool has_field(const std::string& name) const;

    // What a sampler reads: field[rows, env] (any two index shapes that broadcast), passed
    // through the field's view when it has one.
    torch::Tensor read(const std::string& name, const torch::Tensor& rows,
                       const torch::Tensor& env) const;
    // A view applied to every read of a field, e.g. the agent's current observation
    // normalisation over the raw stored observations (docs/normalization.md).
    using View = std::function<torch::Tensor(const torch::Tensor&)>;
    void set_view(const std::string& name, View view);

    int64_t capacity() const { return capacity_; }
    int num_envs() const { return num_envs_; }
    int64_t size() const { return size_; }          // filled rows, <= capacity
    int64_t cursor() const { return cursor_; }      // next row to be written
    int64_t total_added() const { return total_; }  // rows ever added
    int64_t transitions() const { return size_ * num_envs_; }

    void save(TensorArchive& archive, const std::string& prefix) const;
    void load(const TensorArchive& archive, const std::string& prefix);

  private:
    int field_index(const std::string& name) const;

    int64_t capacity_;
    int num_envs_;
    std::vector<ReplayField> specs_;
    std::vector<torch::Tensor> data_;
    std::vector<View> views_;  // per field; empty: read as stored
    int64_t size_ = 0, cursor_ = 0, total_ = 0;
};

// Row and env indices of sampled transitions.
// Replay positions: storage rows and env columns, [B] each, or any two shapes that broadcast
// (ACER's trajectories: rows [B, m] and env [B, 1] give fields [B, m, ...]).
struct ReplayIndex {
    torch::Tensor row;  // int64
    torch::Tensor env;  // int64
};

// Uniform transitions over everything stored (SAC, TD3, ACER starting points). The generator is
// the agent's sampling stream.
// The transition fields of B sampled rows (docs/glossary.md#episode-flags): what a one-step
// off-policy loss reads. `terminated` is float 0/1, ready for (1 - terminated) in a target.
struct TransitionBatch {
    torch::Tensor obs;         // [B, obs_dim]
    torch::Tensor action;      // [B, act_dim], as the agent returned it
    torch::Tensor reward;      // [B]
    torch::Tensor next_obs;    // [B, obs_dim], the true final observation at episode ends
    torch::Tensor terminated;  // [B] float32
};

class UniformSampler {
  public:
    static ReplayIndex sample(const ReplayStorage& storage, int64_t batch_size,
                              torch::Generator& generator);
    // field[row, env] for each sampled pair → [B, ...shape] (an extra field by its name).
    static torch::Tensor gather(const ReplayStorage& storage, const std::string& name,
                                const ReplayIndex& index);
    // The transition fields of the sampled pairs.
    static TransitionBatch transitions(const ReplayStorage& storage, const ReplayIndex& index);
};

}  // namespace acerac

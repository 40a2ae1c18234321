#include "acerac/algorithm/window_sampler.h"

#include <torch/torch.h>

#include <stdexcept>

namespace acerac::algorithm {

Windows WindowSampler::sample(const ReplayStorage& storage, int64_t batch_size,
                              int64_t window_length, torch::Generator& generator) {
    if (storage.size() == 0) throw std::logic_error("sampling windows from an empty replay");
    // i uniform over the stored instants of every env column (docs/acerac.md#replay-windows).
    auto flat = torch::randint(storage.transitions(), {batch_size}, generator,
                               torch::TensorOptions().dtype(torch::kInt64));
    return windows_at(storage, torch::div(flat, storage.num_envs(), "floor"),
                      torch::remainder(flat, storage.num_envs()), window_length);
}

Windows WindowSampler::windows_at(const ReplayStorage& storage, const torch::Tensor& start_rows,
                                  const torch::Tensor& envs, int64_t window_length) {
    if (window_length < 1)
        throw std::invalid_argument("window sampler: window_length must be >= 1");
    const int64_t batch = start_rows.numel();
    const int64_t capacity = storage.capacity(), size = storage.size();
    const int64_t num_envs = storage.num_envs();
    // Rows are stored oldest → newest from `oldest` on, wrapping at the capacity.
    const int64_t oldest = size < capacity ? 0 : storage.cursor();
    // Flags are read in place: a whole-buffer op here would touch all --memory rows per sample.
    const torch::Tensor& terminated = storage.field("terminated");
    const torch::Tensor& truncated = storage.field("truncated");
    const torch::Tensor& starts = storage.field("episode_start");
    if (terminated.scalar_type() != torch::kBool || truncated.scalar_type() != torch::kBool ||
        starts.scalar_type() != torch::kBool) {
        throw std::invalid_argument("window sampler: episode flags must be stored as bool");
    }
    const bool* term_p = terminated.data_ptr<bool>();
    const bool* trunc_p = truncated.data_ptr<bool>();
    auto end_at = [&](int64_t row, int64_t env) {
        const int64_t j = row * num_envs + env;
        return term_p[j] || trunc_p[j];
    };
    const bool* start_p = starts.data_ptr<bool>();

    auto i64 = torch::TensorOptions().dtype(torch::kInt64);
    Windows w;
    w.env = envs.to(torch::kInt64).contiguous().clone();
    w.rows = torch::empty({batch, window_length}, i64);
    w.prev_row = torch::empty({batch}, i64);
    w.length = torch::empty({batch}, i64);
    w.has_prev = torch::empty({batch}, torch::TensorOptions().dtype(torch::kBool));
    auto start_c = start_rows.to(torch::kInt64).contiguous();
    const int64_t* row0 = start_c.data_ptr<int64_t>();
    const int64_t* env_p = w.env.data_ptr<int64_t>();
    int64_t* rows_p = w.rows.data_ptr<int64_t>();
    int64_t* prev_p = w.prev_row.data_ptr<int64_t>();
    int64_t* len_p = w.length.data_ptr<int64_t>();
    bool* has_prev_p = w.has_prev.data_ptr<bool>();

    // Integer bookkeeping over B·τ flags: a plain loop is far cheaper than the ~30 tiny tensor
    // ops a vectorised version needs, and the update's tensors are built from its output at once.
    for (int64_t b = 0; b < batch; ++b) {
        const int64_t i = row0[b], e = env_p[b];
        if (i < 0 || i >= size || e < 0 || e >= num_envs) {
            throw std::invalid_argument("window start (row " + std::to_string(i) + ", env " +
                                        std::to_string(e) + ") is not stored (size " +
                                        std::to_string(size) + ", envs " +
                                        std::to_string(num_envs) + ")");
        }
        // Steps stored at or after i in this env column: i itself up to the newest row.
        const int64_t age = (i - oldest + capacity) % capacity;
        const int64_t available = size - age;
        int64_t length = 1;
        // Cut after the first terminated or truncated step: windows never cross an episode end.
        while (length < window_length && length < available &&
               !end_at((i + length - 1) % capacity, e)) {
            ++length;
        }
        for (int64_t k = 0; k < window_length; ++k)
            rows_p[b * window_length + k] = (i + k) % capacity;
        len_p[b] = length;
        prev_p[b] = (i - 1 + capacity) % capacity;
        // The predecessor belongs to the same episode iff s_i does not start one and row i-1 is
        // still stored (i is not the oldest row).
        // (The end flag of row i-1 says the same under SAME_STEP autoreset; checking both keeps a
        // hand-filled storage from gluing two episodes together.)
        has_prev_p[b] =
            age > 0 && !start_p[i * num_envs + e] && !end_at((i - 1 + capacity) % capacity, e);
    }
    w.valid = torch::arange(window_length, i64).unsqueeze(0) < w.length.unsqueeze(1);
    return w;
}

torch::Tensor WindowSampler::gather(const ReplayStorage& storage, const std::string& name,
                                    const Windows& windows) {
    return storage.read(name, windows.rows, windows.env.unsqueeze(1));
}

torch::Tensor WindowSampler::gather_prev(const ReplayStorage& storage, const std::string& name,
                                         const Windows& windows) {
    return storage.read(name, windows.prev_row, windows.env);
}

}  // namespace acerac::algorithm

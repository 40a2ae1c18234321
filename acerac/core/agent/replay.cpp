#include "acerac/core/agent/replay.h"

#include <torch/torch.h>

#include <stdexcept>

#include "acerac/core/base/memory_budget.h"
#include "acerac/core/base/strings.h"

namespace acerac {

double ReplayStorage::transition_bytes(const std::vector<ReplayField>& fields) {
    double bytes = 0;
    for (const auto& f : fields) {
        double n = static_cast<double>(c10::elementSize(f.dtype));
        for (int64_t d : f.shape) n *= static_cast<double>(d);
        bytes += n;
    }
    return bytes;
}

double ReplayStorage::bytes_needed(int64_t capacity, int num_envs,
                                   const std::vector<ReplayField>& fields) {
    return static_cast<double>(capacity) * num_envs * transition_bytes(fields);
}

ReplayStorage::ReplayStorage(int64_t capacity, int num_envs, std::vector<ReplayField> fields,
                             const std::string& what)
    : capacity_(capacity), num_envs_(num_envs), specs_(std::move(fields)) {
    if (capacity_ < 1) throw std::invalid_argument("replay capacity must be >= 1");
    if (num_envs_ < 1) throw std::invalid_argument("replay num_envs must be >= 1");
    require_memory(bytes_needed(capacity_, num_envs_, specs_), what,
                   format_double(static_cast<double>(capacity_) * num_envs_) + " transitions x " +
                       format_bytes(transition_bytes(specs_)));
    for (const auto& f : specs_) {
        std::vector<int64_t> shape = {capacity_, num_envs_};
        shape.insert(shape.end(), f.shape.begin(), f.shape.end());
        data_.push_back(torch::zeros(shape, torch::TensorOptions().dtype(f.dtype)));
    }
    views_.resize(specs_.size());
}

int ReplayStorage::field_index(const std::string& name) const {
    for (size_t i = 0; i < specs_.size(); ++i)
        if (specs_[i].name == name) return static_cast<int>(i);
    return -1;
}

bool ReplayStorage::has_field(const std::string& name) const { return field_index(name) >= 0; }

const torch::Tensor& ReplayStorage::field(const std::string& name) const {
    int i = field_index(name);
    if (i < 0) throw std::invalid_argument("replay has no field '" + name + "'");
    return data_[i];
}

torch::Tensor ReplayStorage::read(const std::string& name, const torch::Tensor& rows,
                                  const torch::Tensor& env) const {
    const int i = field_index(name);
    if (i < 0) throw std::invalid_argument("replay has no field '" + name + "'");
    torch::Tensor values = data_[i].index({rows, env});
    return views_[i] ? views_[i](values) : values;
}

void ReplayStorage::set_view(const std::string& name, View view) {
    const int i = field_index(name);
    if (i < 0) throw std::invalid_argument("replay has no field '" + name + "'");
    views_[i] = std::move(view);
}

void ReplayStorage::add(const std::vector<std::pair<std::string, torch::Tensor>>& row) {
    if (row.size() != specs_.size()) {
        throw std::invalid_argument("replay add: expected " + std::to_string(specs_.size()) +
                                    " fields, got " + std::to_string(row.size()));
    }
    for (const auto& [name, value] : row) {
        int i = field_index(name);
        if (i < 0) throw std::invalid_argument("replay has no field '" + name + "'");
        data_[i][cursor_].copy_(value);
    }
    cursor_ = (cursor_ + 1) % capacity_;
    size_ = std::min(size_ + 1, capacity_);
    ++total_;
}

void ReplayStorage::save(TensorArchive& archive, const std::string& prefix) const {
    for (size_t i = 0; i < specs_.size(); ++i) {
        // Only the filled rows: a young buffer checkpoints small. A copy, since torch saves a
        // view's whole storage (the narrowed rows alone were written as the full capacity).
        archive.write(prefix + specs_[i].name, data_[i].narrow(0, 0, size_).clone());
    }
    archive.write(prefix + "counters", torch::tensor({capacity_, static_cast<int64_t>(num_envs_),
                                                      size_, cursor_, total_}));
}

void ReplayStorage::load(const TensorArchive& archive, const std::string& prefix) {
    torch::Tensor counters;
    archive.read(prefix + "counters", counters);
    if (counters.numel() != 5) {
        throw std::runtime_error("replay checkpoint: " + prefix + "counters has " +
                                 std::to_string(counters.numel()) + " values, want 5");
    }
    auto c = counters.accessor<int64_t, 1>();
    if (c[2] < 0 || c[2] > c[0] || c[3] < 0 || c[3] >= std::max<int64_t>(c[0], 1) || c[4] < c[2]) {
        throw std::runtime_error("replay checkpoint: corrupt counters (size " +
                                 std::to_string(c[2]) + ", cursor " + std::to_string(c[3]) + ")");
    }
    if (c[0] != capacity_ || c[1] != num_envs_) {
        throw std::runtime_error("replay checkpoint has capacity " + std::to_string(c[0]) + " x " +
                                 std::to_string(c[1]) + " envs, this run " +
                                 std::to_string(capacity_) + " x " + std::to_string(num_envs_));
    }
    size_ = c[2];
    cursor_ = c[3];
    total_ = c[4];
    for (size_t i = 0; i < specs_.size(); ++i) {
        torch::Tensor t;
        archive.read(prefix + specs_[i].name, t);
        torch::Tensor rows = data_[i].narrow(0, 0, size_);
        if (t.sizes() != rows.sizes()) {  // copy_ would broadcast a wrong shape silently
            throw std::runtime_error("replay checkpoint: " + prefix + specs_[i].name +
                                     " has shape " + c10::str(t.sizes()) + ", want " +
                                     c10::str(rows.sizes()));
        }
        rows.copy_(t);
    }
}

ReplayIndex UniformSampler::sample(const ReplayStorage& storage, int64_t batch_size,
                                   torch::Generator& generator) {
    if (storage.size() == 0) throw std::logic_error("sampling from an empty replay");
    auto flat = torch::randint(storage.transitions(), {batch_size}, generator,
                               torch::TensorOptions().dtype(torch::kInt64));
    return {torch::div(flat, storage.num_envs(), "floor"),
            torch::remainder(flat, storage.num_envs())};
}

torch::Tensor UniformSampler::gather(const ReplayStorage& storage, const std::string& name,
                                     const ReplayIndex& index) {
    return storage.read(name, index.row, index.env);
}

TransitionBatch UniformSampler::transitions(const ReplayStorage& storage,
                                            const ReplayIndex& index) {
    TransitionBatch batch;
    batch.obs = gather(storage, "obs", index);
    batch.action = gather(storage, "action", index);
    batch.reward = gather(storage, "reward", index);
    batch.next_obs = gather(storage, "next_obs", index);
    batch.terminated = gather(storage, "terminated", index).to(torch::kFloat32);
    return batch;
}

}  // namespace acerac

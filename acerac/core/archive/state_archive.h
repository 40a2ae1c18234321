// StateArchive, one list of a state used both to save it to a TensorArchive and to load it back
// (so the two can never drift apart), with the checks a loaded value must pass (shape, dtype,
// finite numbers) before it replaces a live one.
#pragma once

#include <torch/nn/module.h>
#include <torch/optim/optimizer.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "acerac/core/archive/tensor_archive.h"

namespace acerac {

// A loaded value no healthy run writes (non-finite numbers where the state must be finite): the
// file is damaged, and the checkpoint's loader names the way back (docs/checkpoints.md#checks).
struct DamagedValue : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// Either writes or reads each named part it is given, in the order given. Keys follow
// docs/glossary.md#checkpoint-keys (lower_snake words joined by '/').
class StateArchive {
  public:
    // Saves into `out`, or loads from `in` (named, so a load can never be a save by overload).
    static StateArchive writer(TensorArchive& out) {
        StateArchive s;
        s.out_ = &out;
        return s;
    }
    static StateArchive reader(const TensorArchive& in) {
        StateArchive s;
        s.in_ = &in;
        return s;
    }
    // Collects the state's values instead (parameters, tensors, generator states, counters, Adam's
    // steps and moments, parts as serialised bytes): what two agents built alike must agree on.
    explicit StateArchive(std::vector<torch::Tensor>& collect) : collect_(&collect) {}
    bool saving() const { return out_ != nullptr; }
    bool collecting() const { return collect_ != nullptr; }

    // Parameters and buffers under key/<name>; loaded in place after a shape and finiteness check.
    // With a `moved_level` ("mlp."), a load takes a record absent under key/<name> from
    // key/<name without that level>: the network once had one module level less.
    void module(const std::string& key, torch::nn::Module& m, const std::string& moved_level = "");
    // An Adam optimiser's per-parameter state (step, moments) under key/group<g>/param<i>/.
    void optimizer(const std::string& key, torch::optim::Optimizer& o);
    // Loaded in place: optimisers hold parameter tensors such as a learned log-std.
    void tensor(const std::string& key, torch::Tensor& t);
    void generator(const std::string& key, torch::Generator& g);
    void counter(const std::string& key, int64_t& value);
    // A tensor that may be absent: written when defined; on load, read if present (else reset).
    void optional_tensor(const std::string& key, torch::Tensor& t);
    // An object with save(archive, prefix) const and load(archive, prefix): replay, noise.
    template <typename T>
    void part(const std::string& prefix, T& obj) {
        if (collecting()) {
            TensorArchive scratch;
            obj.save(scratch, prefix);
            collect_bytes(scratch);
            return;
        }
        saving() ? obj.save(*out_, prefix) : obj.load(*in_, prefix);
    }
    // A nested StateArchive under `key`.
    template <typename F>
    void nested(const std::string& key, F&& fill) {
        if (collecting()) {
            fill(*this);
        } else if (saving()) {
            TensorArchive sub;
            StateArchive state = writer(sub);
            fill(state);
            out_->write(key, sub);
        } else {
            TensorArchive sub;
            in_->read(key, sub);
            StateArchive state = reader(sub);
            try {
                fill(state);
            } catch (const DamagedValue& e) {  // named from the archive's root
                throw DamagedValue(key + "/" + e.what());
            }
        }
    }

  private:
    StateArchive() = default;
    void collect_bytes(const TensorArchive& archive);

    TensorArchive* out_ = nullptr;
    const TensorArchive* in_ = nullptr;
    std::vector<torch::Tensor>* collect_ = nullptr;
};

}  // namespace acerac

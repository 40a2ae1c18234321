#include "acerac/core/archive/state_archive.h"

#include <torch/optim/adam.h>
#include <torch/torch.h>

#include <memory>

#include "acerac/core/base/run_failure.h"

namespace acerac {

namespace {

// A loaded tensor must be what the live one is: same dtype and shape (copy_ would convert or
// broadcast silently), and finite when it holds real numbers (docs/checkpoints.md#checks).
void check_like(const std::string& key, const torch::Tensor& loaded, const torch::Tensor& live) {
    if (loaded.scalar_type() != live.scalar_type()) {
        throw std::runtime_error("checkpoint: " + key + " has dtype " +
                                 c10::toString(loaded.scalar_type()) + ", want " +
                                 c10::toString(live.scalar_type()));
    }
    if (loaded.sizes() != live.sizes()) {
        throw std::runtime_error("checkpoint: " + key + " has shape " + c10::str(loaded.sizes()) +
                                 ", want " + c10::str(live.sizes()));
    }
    if (loaded.is_floating_point() && !torch::isfinite(loaded).all().item<bool>()) {
        throw DamagedValue(key + " holds non-finite numbers");
    }
}

torch::Tensor read_like(const TensorArchive& in, const std::string& key,
                        const torch::Tensor& live) {
    torch::Tensor loaded;
    in.read(key, loaded);
    check_like(key, loaded, live);
    return loaded;
}

}  // namespace

void StateArchive::module(const std::string& key, torch::nn::Module& m,
                          const std::string& moved_level) {
    if (collecting()) {
        for (const auto& p : m.parameters()) collect_->push_back(p.detach().clone());
        for (const auto& b : m.buffers()) collect_->push_back(b.detach().clone());
        return;
    }
    const auto parameters = m.named_parameters(/*recurse=*/true);
    const auto buffers = m.named_buffers(/*recurse=*/true);
    if (saving()) {
        // A checkpoint never holds a network a non-finite gradient has broken: the run stops and
        // the previous checkpoint stays (docs/training.md#non-finite-numbers).
        for (const auto& p : parameters) {
            if (!torch::isfinite(p.value()).all().item<bool>()) {
                throw RunFailure("non-finite parameter " + key + "/" + p.key());
            }
            out_->write(key + "/" + p.key(), p.value());
        }
        for (const auto& b : buffers) out_->write(key + "/" + b.key(), b.value());
        return;
    }
    // Everything is checked before anything is changed: a bad record leaves the network as it was.
    std::vector<std::pair<torch::Tensor, torch::Tensor>> copies;
    for (const auto* list : {&parameters, &buffers}) {
        for (const auto& item : *list) {
            std::string name = key + "/" + item.key();
            torch::Tensor present;
            const bool moved = !moved_level.empty() && item.key().rfind(moved_level, 0) == 0;
            if (moved && !in_->try_read(name, present))
                name = key + "/" + item.key().substr(moved_level.size());
            copies.emplace_back(item.value(), read_like(*in_, name, item.value()));
        }
    }
    torch::NoGradGuard no_grad;
    for (auto& [live, loaded] : copies) live.copy_(loaded);
}

void StateArchive::optimizer(const std::string& key, torch::optim::Optimizer& o) {
    if (!dynamic_cast<torch::optim::Adam*>(&o)) {
        throw std::logic_error("checkpoint: " + key +
                               " is not an Adam optimiser (add its state "
                               "to StateArchive::optimizer)");
    }
    auto& groups = o.param_groups();
    std::vector<int64_t> sizes;
    for (const auto& group : groups) sizes.push_back(static_cast<int64_t>(group.params().size()));
    if (saving()) {
        out_->write(key + "/group_sizes", torch::tensor(sizes, torch::kInt64));
    } else if (!collecting()) {
        torch::Tensor stored;
        in_->read(key + "/group_sizes", stored);
        const torch::Tensor want = torch::tensor(sizes, torch::kInt64);
        if (stored.scalar_type() != torch::kInt64 || !stored.sizes().equals(want.sizes()) ||
            !stored.equal(want)) {
            throw std::runtime_error("checkpoint: " + key + " is for other parameters");
        }
    }
    // Adam's state is created at its first step; a parameter without one has none saved.
    using State = torch::optim::AdamParamState;
    std::vector<std::pair<std::string, std::unique_ptr<State>>> loaded;
    for (size_t g = 0; g < groups.size(); ++g) {
        const auto& params = groups[g].params();
        for (size_t i = 0; i < params.size(); ++i) {
            const std::string at =
                key + "/group" + std::to_string(g) + "/param" + std::to_string(i) + "/";
            const std::string id = c10::guts::to_string(params[i].unsafeGetTensorImpl());
            if (saving() || collecting()) {
                const auto it = o.state().find(id);
                if (it == o.state().end()) continue;
                const auto& s = static_cast<const State&>(*it->second);
                if (collecting()) {
                    collect_->push_back(torch::tensor(s.step(), torch::kInt64));
                    collect_->push_back(s.exp_avg().detach().clone());
                    collect_->push_back(s.exp_avg_sq().detach().clone());
                    continue;
                }
                out_->write(at + "step", torch::tensor(s.step(), torch::kInt64));
                out_->write(at + "exp_avg", s.exp_avg());
                out_->write(at + "exp_avg_sq", s.exp_avg_sq());
                if (s.max_exp_avg_sq().defined())
                    out_->write(at + "max_exp_avg_sq", s.max_exp_avg_sq());
                continue;
            }
            torch::Tensor step;
            if (!in_->try_read(at + "step", step)) {
                loaded.emplace_back(id, nullptr);
                continue;
            }
            if (step.scalar_type() != torch::kInt64 || step.numel() != 1 ||
                step.item<int64_t>() < 0) {
                throw std::runtime_error("checkpoint: " + at + "step is not a step count");
            }
            auto s = std::make_unique<State>();
            s->step(step.item<int64_t>());
            const torch::Tensor like = params[i].detach();
            s->exp_avg(read_like(*in_, at + "exp_avg", like));
            s->exp_avg_sq(read_like(*in_, at + "exp_avg_sq", like));
            torch::Tensor max_sq;
            if (in_->try_read(at + "max_exp_avg_sq", max_sq)) {
                check_like(at + "max_exp_avg_sq", max_sq, like);
                s->max_exp_avg_sq(max_sq);
            }
            loaded.emplace_back(id, std::move(s));
        }
    }
    for (auto& [id, s] : loaded) {  // all records were good
        if (s) {
            o.state()[id] = std::move(s);
        } else {
            o.state().erase(id);
        }
    }
}

void StateArchive::collect_bytes(const TensorArchive& archive) {
    const std::string s = archive.to_bytes();
    collect_->push_back(torch::from_blob(const_cast<char*>(s.data()),
                                         {static_cast<int64_t>(s.size())}, torch::kUInt8)
                            .clone());
}

void StateArchive::tensor(const std::string& key, torch::Tensor& t) {
    if (collecting()) {
        collect_->push_back(t.detach().clone());
        return;
    }
    if (saving()) {
        out_->write(key, t.detach());
        return;
    }
    torch::Tensor loaded;
    in_->read(key, loaded);
    if (!t.defined()) {
        if (loaded.is_floating_point() && !torch::isfinite(loaded).all().item<bool>()) {
            throw DamagedValue(key + " holds non-finite numbers");
        }
        t = loaded;
        return;
    }
    check_like(key, loaded, t);
    torch::NoGradGuard no_grad;
    t.copy_(loaded);
}

void StateArchive::generator(const std::string& key, torch::Generator& g) {
    if (collecting()) {
        collect_->push_back(g.get_state());
    } else if (saving()) {
        out_->write(key, g.get_state());
    } else {
        torch::Tensor state;
        in_->read(key, state);
        const torch::Tensor live = g.get_state();
        if (state.scalar_type() != torch::kUInt8 || state.sizes() != live.sizes()) {
            throw std::runtime_error("checkpoint: " + key + " is not a generator state");
        }
        g.set_state(state);
    }
}

void StateArchive::counter(const std::string& key, int64_t& value) {
    if (collecting()) {
        collect_->push_back(torch::tensor(value));
    } else if (saving()) {
        out_->write(key, torch::tensor(value, torch::kInt64));
    } else {
        torch::Tensor stored;
        in_->read(key, stored);
        if (stored.scalar_type() != torch::kInt64 || stored.numel() != 1) {
            throw std::runtime_error("checkpoint: " + key + " is not a counter");
        }
        value = stored.item<int64_t>();
    }
}

void StateArchive::optional_tensor(const std::string& key, torch::Tensor& t) {
    if (collecting()) {
        if (t.defined()) collect_->push_back(t.detach().clone());
        return;
    }
    if (saving()) {
        if (t.defined()) out_->write(key, t);
        return;
    }
    torch::Tensor loaded;
    t = in_->try_read(key, loaded) ? loaded : torch::Tensor();
}

}  // namespace acerac

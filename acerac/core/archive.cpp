#include "acerac/core/archive.h"

#include <torch/torch.h>

#include <sstream>

#include "acerac/core/run_failure.h"

namespace acerac {

void StateArchive::module(const std::string& key, torch::nn::Module& m) {
    if (collecting()) {
        for (const auto& p : m.parameters()) collect_->push_back(p.detach().clone());
        for (const auto& b : m.buffers()) collect_->push_back(b.detach().clone());
        return;
    }
    if (saving()) {
        // A checkpoint never holds a network a non-finite gradient has broken: the run stops and
        // the previous checkpoint stays (docs/training.md#non-finite-numbers).
        for (const auto& p : m.named_parameters()) {
            if (!torch::isfinite(p.value()).all().item<bool>()) {
                throw RunFailure("non-finite parameter " + key + "/" + p.key());
            }
        }
        write_sub(*out_, key, m);
        return;
    }
    // Torch re-points each parameter to the loaded tensor, whatever its shape: a checkpoint of
    // other sizes would only fail (or compute garbage) later.
    std::vector<std::vector<int64_t>> shapes;
    for (const auto& p : m.parameters()) shapes.push_back(p.sizes().vec());
    for (const auto& b : m.buffers()) shapes.push_back(b.sizes().vec());
    read_sub(*in_, key, m);
    size_t i = 0;
    auto check = [&](const torch::Tensor& t) {
        if (i >= shapes.size() || t.sizes().vec() != shapes[i]) {
            throw std::runtime_error("checkpoint: " + key + " has a tensor of shape " +
                                     c10::str(t.sizes()) + ", this run's network differs");
        }
        ++i;
    };
    for (const auto& p : m.parameters()) check(p);
    for (const auto& b : m.buffers()) check(b);
}

void StateArchive::collect_bytes(torch::serialize::OutputArchive& archive) {
    std::ostringstream bytes;
    archive.save_to(bytes);
    const std::string s = bytes.str();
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
    const torch::Tensor loaded = read_tensor(*in_, key);
    if (!t.defined()) {
        t = loaded;
        return;
    }
    if (loaded.sizes() != t.sizes()) {  // copy_ would broadcast a wrong shape silently
        throw std::runtime_error("checkpoint: " + key + " has shape " + c10::str(loaded.sizes()) +
                                 ", want " + c10::str(t.sizes()));
    }
    torch::NoGradGuard no_grad;
    t.copy_(loaded);
}

void StateArchive::generator(const std::string& key, torch::Generator& g) {
    if (collecting()) {
        collect_->push_back(g.get_state());
    } else if (saving()) {
        out_->write(key, g.get_state());
    } else {
        g.set_state(read_tensor(*in_, key));
    }
}

void StateArchive::counter(const std::string& key, int64_t& value) {
    if (collecting()) {
        collect_->push_back(torch::tensor(value));
    } else if (saving()) {
        out_->write(key, torch::tensor(value));
    } else {
        value = read_tensor(*in_, key).item<int64_t>();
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

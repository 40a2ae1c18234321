// Checkpoint helpers shared by the agents: a module or optimiser in a sub-archive under one key,
// and tensors read into fresh handles.
#pragma once

#include <torch/serialize/input-archive.h>
#include <torch/serialize/output-archive.h>

#include <string>

namespace acerac {

// obj.save(sub) into a sub-archive stored under `key` (modules and optimisers).
template <typename T>
void write_sub(torch::serialize::OutputArchive& archive, const std::string& key, const T& obj) {
    torch::serialize::OutputArchive sub;
    obj.save(sub);
    archive.write(key, sub);
}

// obj.load(sub) from the sub-archive under `key`.
template <typename T>
void read_sub(torch::serialize::InputArchive& archive, const std::string& key, T& obj) {
    torch::serialize::InputArchive sub;
    archive.read(key, sub);
    obj.load(sub);
}

// A fresh tensor per read: InputArchive::read re-points a defined tensor's storage, which would
// silently alias whatever the handle held before.
inline torch::Tensor read_tensor(torch::serialize::InputArchive& archive, const std::string& key) {
    torch::Tensor t;
    archive.read(key, t);
    return t;
}

}  // namespace acerac

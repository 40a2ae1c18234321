// Named training metrics: what Agent::update() returns and progress.csv records. Names carry a
// prefix (docs/glossary.md#metrics): `loss/` for objectives, `train/` for diagnostics, `grad/`
// for gradient norms.
#pragma once

#include <torch/types.h>

#include <string>
#include <utility>
#include <vector>

namespace acerac {

struct Metrics {
    std::vector<std::pair<std::string, double>> values;
    void add(const std::string& name, double value) { values.emplace_back(name, value); }
    bool empty() const { return values.empty(); }
    // The value named `name`; throws std::out_of_range when absent.
    double get(const std::string& name) const;
};

// Scalar tensors named where they are computed and read with one synchronisation (one stack and
// one copy), instead of an .item() per metric.
class TensorMetrics {
  public:
    void add(const std::string& name, const torch::Tensor& scalar);
    void add(const std::string& name, double value);
    Metrics read() const;

  private:
    std::vector<std::string> names_;
    std::vector<torch::Tensor> tensors_;
    std::vector<std::pair<size_t, double>> plain_;  // (position, value) of the doubles
};

// The global L2 norm of the parameters' gradients (a parameter without one counts as zero), as a
// 0-d float64 tensor for TensorMetrics. Every agent reports its networks' norms as
// `grad/<network>_norm`, so the trainer's finite check stops at a non-finite gradient by name.
torch::Tensor gradient_norm(const std::vector<torch::Tensor>& params);

// The mean of the metrics of several gradient steps; every step must report the same names.
class MetricsMean {
  public:
    void add(const Metrics& step);  // throws std::logic_error when the names differ
    Metrics mean() const;           // empty when nothing was added
    long count() const { return count_; }

  private:
    Metrics sum_;
    long count_ = 0;
};

}  // namespace acerac

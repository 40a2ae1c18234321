#include "acerac/core/agent/metrics.h"

#include <torch/torch.h>

#include <stdexcept>

namespace acerac {

double Metrics::get(const std::string& name) const {
    for (const auto& [k, v] : values)
        if (k == name) return v;
    throw std::out_of_range("no metric named '" + name + "'");
}

void TensorMetrics::add(const std::string& name, const torch::Tensor& scalar) {
    names_.push_back(name);
    tensors_.push_back(scalar.detach().reshape({}).to(torch::kFloat64));
}

void TensorMetrics::add(const std::string& name, double value) {
    plain_.emplace_back(names_.size(), value);
    names_.push_back(name);
}

Metrics TensorMetrics::read() const {
    std::vector<double> tensor_values;
    if (!tensors_.empty()) {
        const torch::Tensor all = torch::stack(tensors_).contiguous();
        tensor_values.assign(all.data_ptr<double>(), all.data_ptr<double>() + all.numel());
    }
    Metrics out;
    size_t next_tensor = 0, next_plain = 0;
    for (size_t i = 0; i < names_.size(); ++i) {
        if (next_plain < plain_.size() && plain_[next_plain].first == i) {
            out.add(names_[i], plain_[next_plain++].second);
        } else {
            out.add(names_[i], tensor_values[next_tensor++]);
        }
    }
    return out;
}

torch::Tensor gradient_norm(const std::vector<torch::Tensor>& params) {
    torch::NoGradGuard no_grad;
    torch::Tensor squares = torch::zeros({}, torch::kFloat64);
    for (const auto& p : params) {
        if (p.grad().defined()) squares += p.grad().pow(2).sum().to(torch::kFloat64);
    }
    return squares.sqrt();
}

void MetricsMean::add(const Metrics& step) {
    if (count_ == 0) {
        sum_ = step;
    } else {
        if (step.values.size() != sum_.values.size())
            throw std::logic_error("MetricsMean: gradient steps report different metrics");
        for (size_t i = 0; i < step.values.size(); ++i) {
            if (step.values[i].first != sum_.values[i].first) {
                throw std::logic_error("MetricsMean: metric '" + step.values[i].first +
                                       "' where '" + sum_.values[i].first + "' was expected");
            }
            sum_.values[i].second += step.values[i].second;
        }
    }
    ++count_;
}

Metrics MetricsMean::mean() const {
    Metrics out = sum_;
    for (auto& v : out.values) v.second /= static_cast<double>(count_);
    return out;
}

}  // namespace acerac

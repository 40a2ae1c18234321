#include "acerac/core/run/smoothness.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace acerac {

SmoothnessStats action_smoothness(const std::vector<float>& actions, int dims, double dt,
                                  double cutoff_hz) {
    SmoothnessStats out;
    const int steps = dims > 0 ? static_cast<int>(actions.size()) / dims : 0;
    if (steps < 2) return out;
    double sq = 0.0;
    for (int t = 1; t < steps; ++t)
        for (int j = 0; j < dims; ++j) {
            const double d = actions[t * dims + j] - actions[(t - 1) * dims + j];
            sq += d * d;
        }
    out.msd = sq / ((steps - 1) * static_cast<double>(dims));

    // Naive DFT over k = 1..steps/2: episodes are at most a few thousand steps, evaluated rarely.
    double high = 0.0, total = 0.0;                // power
    double freq_amplitude = 0.0, amplitude = 0.0;  // Σ f_k |X_k|, Σ |X_k|
    std::vector<double> x(steps);
    for (int j = 0; j < dims; ++j) {
        double mean = 0.0;
        for (int t = 0; t < steps; ++t) mean += actions[t * dims + j];
        mean /= steps;
        for (int t = 0; t < steps; ++t) x[t] = actions[t * dims + j] - mean;
        for (int k = 1; k <= steps / 2; ++k) {
            const double w = 2.0 * M_PI * k / steps;
            // e^{-i w t} by rotation instead of a cos/sin call per term.
            const double c = std::cos(w), s = std::sin(w);
            double pr = 1.0, pi = 0.0, re = 0.0, im = 0.0;
            for (int t = 0; t < steps; ++t) {
                re += x[t] * pr;
                im -= x[t] * pi;
                const double next_pr = pr * c - pi * s;
                pi = pr * s + pi * c;
                pr = next_pr;
            }
            const double power = re * re + im * im;
            const double freq_hz = k / (steps * dt);
            total += power;
            if (freq_hz > cutoff_hz) high += power;
            const double a = std::sqrt(power);
            amplitude += a;
            freq_amplitude += freq_hz * a;
        }
    }
    out.hf_power_share = total > 0.0 ? high / total : 0.0;
    out.mean_freq_hz = amplitude > 0.0 ? freq_amplitude / amplitude : 0.0;
    return out;
}

void SmoothnessAccumulator::add(const SmoothnessStats& s, double weight) {
    sum_msd_ += weight * s.msd;
    sum_hf_ += weight * s.hf_power_share;
    sum_freq_ += weight * s.mean_freq_hz;
    weight_ += weight;
}

SmoothnessStats SmoothnessAccumulator::mean() const {
    if (weight_ <= 0.0) return {std::nan(""), std::nan(""), std::nan("")};
    return {sum_msd_ / weight_, sum_hf_ / weight_, sum_freq_ / weight_};
}

void SmoothnessAccumulator::set_raw(const std::vector<double>& r) {
    if (r.size() != 3 && r.size() != 4) {
        throw std::invalid_argument("smoothness sums: expected 4 values, got " +
                                    std::to_string(r.size()));
    }
    sum_msd_ = r[0], sum_hf_ = r[1], weight_ = r[2];
    sum_freq_ = r.size() == 4 ? r[3] : std::nan("");
}

}  // namespace acerac

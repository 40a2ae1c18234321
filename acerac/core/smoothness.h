// How smooth an action signal is; the paper's claim is that autocorrelated exploration stops
// robots shaking. Both measures take one episode's actions, [T, d], in normalised units.
//
// - mean squared difference (msd): mean over t >= 1 and dimensions of (a_t - a_{t-1})^2.
//   0 for a constant signal; 2·var for white noise; 2·var·(1-α) for a stationary AR(1) with α.
// - high-frequency power share: per dimension, remove the mean, take the discrete Fourier
//   transform and sum |X(f)|^2 over the frequencies above cutoff_hz, divided by the sum over all
//   frequencies f > 0 (up to Nyquist 1/(2 dt)); averaged over dimensions weighted by power.
//   White noise gives ≈ (f_nyquist - cutoff) / f_nyquist; smoother signals give less.
#pragma once

#include <vector>

namespace acerac {

struct SmoothnessStats {
    double msd = 0.0;
    double hf_power_share = 0.0;
};

// actions: row-major [steps, dims]; dt: seconds per step. Episodes shorter than 2 steps give 0.
SmoothnessStats action_smoothness(const std::vector<float>& actions, int dims, double dt,
                                  double cutoff_hz);

// Means of SmoothnessStats over episodes, weighted by episode length.
class SmoothnessAccumulator {
  public:
    void add(const SmoothnessStats& s, double weight);
    SmoothnessStats mean() const;  // NaN fields when empty
    double weight() const { return weight_; }
    // Raw sums (msd, hf share, weight), for checkpoints.
    std::vector<double> raw() const { return {sum_msd_, sum_hf_, weight_}; }
    void set_raw(const std::vector<double>& r) { sum_msd_ = r[0], sum_hf_ = r[1], weight_ = r[2]; }
    void clear() { sum_msd_ = sum_hf_ = weight_ = 0.0; }

  private:
    double sum_msd_ = 0.0, sum_hf_ = 0.0, weight_ = 0.0;
};

}  // namespace acerac

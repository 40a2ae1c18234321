// How smooth an action signal is; the paper's claim is that autocorrelated exploration stops
// robots shaking. Every measure takes one episode's actions, [T, d], in normalised units
// (docs/training.md#smoothness).
//
// - mean squared difference (msd): mean over t >= 1 and dimensions of (a_t - a_{t-1})^2.
//   0 for a constant signal; 2·var for white noise; 2·var·(1-α) for a stationary AR(1) with α.
// - high-frequency power share: per dimension, remove the mean, take the discrete Fourier
//   transform X_k and sum |X_k|^2 over the frequencies f_k = k / (T dt) above cutoff_hz, divided
//   by the sum over all k = 1..floor(T/2) (up to Nyquist 1/(2 dt)); dimensions pooled, i.e.
//   weighted by their power. White noise gives ≈ (f_nyquist - cutoff) / f_nyquist.
// - mean frequency (after the smoothness measure of Mysore et al. 2021, "Regularizing action
//   policies for smooth control"): the amplitude-weighted mean frequency of the same spectrum,
//   Σ_k f_k |X_k| / Σ_k |X_k| in Hz, amplitudes (not powers) as weights. Dimensions are pooled
//   like the power share's, i.e. weighted by their summed amplitude Σ_k |X_k|: a dimension that
//   hardly moves counts little. Dividing by the summed amplitude makes it independent of the
//   actions' scale. A sine of frequency f on a DFT bin gives f; white noise gives the mean of
//   f_1..f_K, ≈ f_nyquist / 2; smoother signals give less. 0 for a constant signal.
#pragma once

#include <vector>

namespace acerac {

// --smoothness-cutoff-hz's default, also used by `acerac rollout`.
inline constexpr double kDefaultSmoothnessCutoffHz = 5.0;

struct SmoothnessStats {
    double msd = 0.0;
    double hf_power_share = 0.0;
    double mean_freq_hz = 0.0;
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
    // Raw sums (msd, hf share, weight, mean frequency), for checkpoints.
    std::vector<double> raw() const { return {sum_msd_, sum_hf_, weight_, sum_freq_}; }
    // Accepts raw() and the three sums of older checkpoints, whose mean frequency is then unknown
    // (NaN) until clear(). Throws std::invalid_argument for any other size.
    void set_raw(const std::vector<double>& r);
    void clear() { sum_msd_ = sum_hf_ = weight_ = sum_freq_ = 0.0; }

  private:
    double sum_msd_ = 0.0, sum_hf_ = 0.0, weight_ = 0.0, sum_freq_ = 0.0;
};

}  // namespace acerac

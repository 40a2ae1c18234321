// Exploration noise as a component every agent can use (docs/noise.md): a process kept per env,
// sampled once per acting step in normalised action units with stationary standard deviation σ,
// restarted at episode starts (or never), drawn from a generator the agent passes in and saved
// inside checkpoints. Each process also gives the Gaussian likelihood of a window of its samples
// (docs/noise.md#window-likelihoods).
//
// The processes: `white`, `ar1` (α), `ou` (θ in 1/s: α = exp(−θ·dt)) in acerac/core/noise/ar1.h;
// `pink` and `colored` (β) in acerac/core/noise/colored.h.
#pragma once

#include <torch/arg.h>
#include <torch/types.h>

#include <cstdint>
#include <memory>
#include <string>

#include "acerac/core/agent/agent.h"
#include "acerac/core/agent/options.h"
#include "acerac/core/archive/state_archive.h"
#include "acerac/core/archive/tensor_archive.h"
#include "acerac/core/noise/gsde.h"

namespace acerac {

// When a process restarts from its stationary distribution.
enum class NoiseReset {
    kAtEpisodeStart,  // an env whose observation begins an episode draws afresh
    kNever,           // the process runs on across episodes (only its first sample is fresh)
};

class Ar1Noise;

class NoiseProcess {
  public:
    virtual ~NoiseProcess() = default;

    const std::string& name() const { return name_; }
    int num_envs() const { return num_envs_; }
    int64_t dim() const { return dim_; }
    double sigma() const { return sigma_; }
    NoiseReset reset() const { return reset_; }

    // Advances every env by one step and returns its sample [num_envs, dim] (float32).
    // episode_start [num_envs] (bool): envs whose observation begins an episode; under
    // kAtEpisodeStart they restart. Before the first call every env counts as starting.
    torch::Tensor sample(const torch::Tensor& episode_start);
    const torch::Tensor& last() const { return last_; }  // the last sample (zeros before any)

    // The covariance of n consecutive samples of one env in one action dimension, [n, n]
    // float64 (σ² included). Dimensions are independent with C = σ² I, so the covariance of the
    // time-major window [n·d] is this ⊗ I_d. Colored noise: a window inside one FFT chunk.
    virtual torch::Tensor window_covariance(int64_t n) const = 0;

    // The Markov processes (white, ar1, ou) also give the window's conditional given the previous
    // sample (Ar1Noise); null for the others.
    virtual const Ar1Noise* markov() const { return nullptr; }

    // Checkpoints: everything later samples depend on (state, generator), under prefix + key.
    void save(TensorArchive& archive, const std::string& prefix) const;
    void load(const TensorArchive& archive, const std::string& prefix);

  protected:
    NoiseProcess(std::string name, int num_envs, int64_t dim, double sigma, NoiseReset reset,
                 torch::Generator generator);

    // One step: `fresh` [N] bool marks the envs that restart now. Returns [N, dim] float32.
    virtual torch::Tensor advance(const torch::Tensor& fresh) = 0;
    // The process's own state beyond the last sample (one list for save and load).
    virtual void extra_state(StateArchive& /*state*/, const std::string& /*prefix*/) {}
    // A state tensor under key; on load, the stored one must have t's shape (one clear error).
    static void checked_tensor(StateArchive& state, const std::string& key, torch::Tensor& t);
    torch::Generator& generator() { return generator_; }

  private:
    void state(StateArchive& state, const std::string& prefix);

    std::string name_;
    int num_envs_;
    int64_t dim_;
    double sigma_;
    NoiseReset reset_;
    torch::Generator generator_;
    torch::Tensor last_;  // [N, dim] float32
    int64_t started_ = 0;
};

// The noise options every algorithm composes (ACERAC_OPTION_GROUP(NoiseOptions, noise, ...), like
// OffPolicyOptions). The first three members are not options: each algorithm sets them in its
// defaults to say how it uses the process.
struct NoiseOptions {
    // σ is the policy's own (learned) std, which scales unit-variance ε: SAC, PPO. Then σ = 1
    // and --noise-std is not offered.
    TORCH_ARG(bool, unit_std) = false;
    // ACERAC's old option name `alpha` for noise_alpha (never SAC's temperature).
    TORCH_ARG(bool, old_name_alpha) = false;
    // The algorithm's help line for --noise (what it does with the process, what it refuses).
    // (A named pointer type: TORCH_ARG's `const T&` would not apply const to a raw `const char*`.)
    using Text = const char*;
    TORCH_ARG(Text, noise_help) =
        "exploration noise process: white, ar1, ou, pink or colored (docs/noise.md)";
    // The policy is a Gaussian on state features, so that --noise gsde applies (SAC, PPO): the
    // sde_* options are offered. Otherwise gsde is refused with `gsde_refusal`, the reason.
    TORCH_ARG(bool, allows_gsde) = false;
    TORCH_ARG(Text, gsde_refusal) =
        "cannot be gsde for this algorithm: gSDE needs a policy that is a Gaussian on state "
        "features (--algo sac or ppo)";

    ACERAC_OPTIONS_BEGIN;
    ACERAC_OPTION(std::string, noise, "white", noise_help_, kNone,
                  Rule::one_of({"white", "ar1", "ou", "pink", "colored", "gsde"}));
    ACERAC_OPTION_IF(!unit_std_, double, noise_std, 1.0,
                     "stationary standard deviation sigma of the exploration noise, normalised "
                     "units",
                     kNone, Rule::positive_finite(), "sigma", "action_std");
    ACERAC_OPTION(double, noise_alpha, 0.5, "--noise ar1: per-step autocorrelation alpha",
                  kNoiseCorrelation, Rule::below_one(), old_name_alpha_ ? "alpha" : nullptr);
    // 42/s gives α = exp(−42 · 0.0165) = 0.50 at the Bullet envs' 60.6 Hz, ACERAC's α, and keeps
    // that meaning at any --time-scale.
    ACERAC_OPTION(double, noise_theta, 42.0,
                  "--noise ou: mean-reversion rate theta in 1/s, alpha = exp(-theta * control dt)",
                  kNone, Rule::positive_finite());
    ACERAC_OPTION(double, noise_beta, 1.0,
                  "--noise colored: power spectrum ~ 1/f^beta (0 white, 1 pink, 2 red)", kNone,
                  Rule::non_negative_finite());
    ACERAC_OPTION(std::string, noise_reset, "at-episode-start",
                  "when the noise restarts from its stationary law", kNone,
                  Rule::one_of({"at-episode-start", "never"}));
    ACERAC_OPTION(int64_t, noise_chunk, 0,
                  "--noise pink/colored: FFT chunk length in steps (0 = the env's episode length)",
                  kStepCount, Rule::at_least(0));
    // gSDE (docs/noise.md#gsde), SB3's names and defaults.
    ACERAC_OPTION_IF(allows_gsde_, int64_t, sde_sample_freq, -1,
                     "--noise gsde: vector steps between redraws of the exploration matrices (<= "
                     "0: at each rollout start for PPO, every step for SAC)",
                     kStepCount, Rule::any());
    ACERAC_OPTION_IF(allows_gsde_, double, sde_log_std_init, -2.0,
                     "--noise gsde: initial log sigma of every feature x action entry", kNone,
                     Rule::finite());
    ACERAC_OPTION_IF(allows_gsde_, bool, sde_learn_features, false,
                     "--noise gsde: let the exploration's gradients train the policy's features "
                     "(else detached)",
                     kNone, Rule::any());
    ACERAC_OPTION_IF(allows_gsde_, bool, sde_expln, false,
                     "--noise gsde: sigma = expln(log sigma), which grows like a log above 1, "
                     "instead of exp",
                     kNone, Rule::any());
    ACERAC_OPTIONS_END;

    void check() const;  // pink has beta 1; gsde only where allowed

    bool gsde() const { return noise_ == "gsde"; }
    GsdeSettings gsde_settings() const;

    double sigma() const { return unit_std_ ? 1.0 : noise_std_; }
    NoiseReset reset_rule() const;  // after validate()
};

// True for the Markov processes (white, ar1, ou), whose windows have exact conditionals.
bool is_markov_noise(const std::string& name);

// The process the options name, for num_envs envs of dim action dimensions. control_dt: the env's
// seconds per step (ou); episode_length: its time limit in steps (the default colored chunk).
// generator: the agent's exploration stream (shared, not copied). Throws std::invalid_argument
// with one line for bad names or values.
std::unique_ptr<NoiseProcess> make_noise(const NoiseOptions& options, int num_envs, int64_t dim,
                                         double control_dt, int64_t episode_length,
                                         torch::Generator generator);
// An agent's exploration noise: one process per training env of `context`, over its action
// dimensions, with its control step and time limit; generator: the agent's exploration stream.
std::unique_ptr<NoiseProcess> make_noise(const NoiseOptions& options, const AgentContext& context,
                                         torch::Generator generator);

}  // namespace acerac

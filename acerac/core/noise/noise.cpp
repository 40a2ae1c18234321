#include "acerac/core/noise/noise.h"

#include <torch/torch.h>

#include <cmath>
#include <stdexcept>
#include <utility>

#include "acerac/core/agent/option_checks.h"
#include "acerac/core/base/strings.h"
#include "acerac/core/noise/ar1.h"
#include "acerac/core/noise/colored.h"

namespace acerac {

// =================================== the process ===================================

namespace {

std::string shape_string(torch::IntArrayRef sizes) {
    std::string s = "[";
    for (size_t i = 0; i < sizes.size(); ++i) s += (i ? ", " : "") + std::to_string(sizes[i]);
    return s + "]";
}

}  // namespace

NoiseProcess::NoiseProcess(std::string name, int num_envs, int64_t dim, double sigma,
                           NoiseReset reset, torch::Generator generator)
    : name_(std::move(name)),
      num_envs_(num_envs),
      dim_(dim),
      sigma_(sigma),
      reset_(reset),
      generator_(std::move(generator)) {
    if (num_envs < 1 || dim < 1) {
        throw std::invalid_argument(name_ + " noise needs envs, dim >= 1 (got " +
                                    std::to_string(num_envs) + ", " + std::to_string(dim) + ")");
    }
    if (!(sigma > 0 && std::isfinite(sigma))) {
        throw std::invalid_argument(name_ + " noise: sigma must be > 0 and finite (got " +
                                    format_double(sigma) + ")");
    }
    last_ = torch::zeros({num_envs, dim});
}

torch::Tensor NoiseProcess::sample(const torch::Tensor& episode_start) {
    if (episode_start.numel() != num_envs_) {
        throw std::invalid_argument(name_ + " noise: episode_start has " +
                                    std::to_string(episode_start.numel()) + " entries for " +
                                    std::to_string(num_envs_) + " envs");
    }
    torch::Tensor fresh;
    if (started_ == 0) {
        fresh = torch::ones({num_envs_}, torch::kBool);  // the first sample is always stationary
    } else if (reset_ == NoiseReset::kNever) {
        fresh = torch::zeros({num_envs_}, torch::kBool);
    } else {
        fresh = episode_start.to(torch::kBool).reshape({num_envs_});
    }
    last_ = advance(fresh);
    started_ = 1;
    return last_;
}

void NoiseProcess::checked_tensor(StateArchive& state, const std::string& key, torch::Tensor& t) {
    if (state.saving() || state.collecting()) {
        state.tensor(key, t);
        return;
    }
    torch::Tensor loaded;  // undefined: StateArchive::tensor hands over a fresh tensor
    state.tensor(key, loaded);
    if (!loaded.sizes().equals(t.sizes()) || loaded.scalar_type() != t.scalar_type()) {
        throw std::runtime_error("noise checkpoint: '" + key + "' has shape " +
                                 shape_string(loaded.sizes()) + ", this process " +
                                 shape_string(t.sizes()));
    }
    t = loaded;
}

void NoiseProcess::state(StateArchive& state, const std::string& prefix) {
    // Keys as ACERAC's AR(1) noise always wrote them: xi, started, rng.
    checked_tensor(state, prefix + "xi", last_);
    state.counter(prefix + "started", started_);
    state.generator(prefix + "rng", generator_);
    extra_state(state, prefix);
}

void NoiseProcess::save(TensorArchive& archive, const std::string& prefix) const {
    StateArchive saving = StateArchive::writer(archive);
    // One state list for both directions; saving only reads it.
    const_cast<NoiseProcess*>(this)->state(saving, prefix);
}

void NoiseProcess::load(const TensorArchive& archive, const std::string& prefix) {
    StateArchive loading = StateArchive::reader(archive);
    state(loading, prefix);
}

// =================================== options ===================================

bool is_markov_noise(const std::string& name) {
    return name == "white" || name == "ar1" || name == "ou";
}

void NoiseOptions::check() const {
    if (gsde() && !allows_gsde_) option_checks::bad_flag("noise", "'gsde'", gsde_refusal_);
    if (noise_ == "pink" && noise_beta_ != 1.0) {
        option_checks::bad_flag(
            "noise_beta", format_double(noise_beta_),
            "must be 1 with --noise pink (use --noise colored for other exponents)");
    }
}

GsdeSettings NoiseOptions::gsde_settings() const {
    GsdeSettings settings;
    settings.log_std_init = sde_log_std_init_;
    settings.expln = sde_expln_;
    settings.learn_features = sde_learn_features_;
    return settings;
}

NoiseReset NoiseOptions::reset_rule() const {
    return noise_reset_ == "never" ? NoiseReset::kNever : NoiseReset::kAtEpisodeStart;
}

// =================================== factory ===================================

std::unique_ptr<NoiseProcess> make_noise(const NoiseOptions& options, int num_envs, int64_t dim,
                                         double control_dt, int64_t episode_length,
                                         torch::Generator generator) {
    options.validate();
    const double sigma = options.sigma();
    const NoiseReset reset = options.reset_rule();
    const std::string& name = options.noise();
    if (name == "white") {
        return std::make_unique<Ar1Noise>(num_envs, dim, 0.0, sigma, std::move(generator), reset,
                                          "white");
    }
    if (name == "ar1") {
        return std::make_unique<Ar1Noise>(num_envs, dim, options.noise_alpha(), sigma,
                                          std::move(generator), reset, "ar1");
    }
    if (name == "ou") {
        if (!(control_dt > 0 && std::isfinite(control_dt))) {
            throw std::invalid_argument("--noise ou needs the env's control dt > 0 (got " +
                                        format_double(control_dt) + ")");
        }
        // The exact discretisation of dx = −θx dt + σ√(2θ) dW at the control step.
        return std::make_unique<Ar1Noise>(num_envs, dim,
                                          std::exp(-options.noise_theta() * control_dt), sigma,
                                          std::move(generator), reset, "ou");
    }
    if (name == "gsde") {  // allowed by the options, but not a process
        throw std::logic_error(
            "--noise gsde is drawn through the policy's features: the agent builds a "
            "StateDependentNoise (acerac/core/noise/gsde.h), not a noise process");
    }
    // pink, colored
    const int64_t chunk = options.noise_chunk() > 0 ? options.noise_chunk() : episode_length;
    if (chunk < 1) {
        throw std::invalid_argument("--noise " + name +
                                    ": the env has no episode length; set --noise-chunk >= 1");
    }
    const double beta = name == "pink" ? 1.0 : options.noise_beta();
    return std::make_unique<ColoredNoise>(num_envs, dim, beta, chunk, sigma, std::move(generator),
                                          reset, name);
}

std::unique_ptr<NoiseProcess> make_noise(const NoiseOptions& options, const AgentContext& context,
                                         torch::Generator generator) {
    return make_noise(options, context.num_envs, context.spec.act_dim, context.spec.control_dt,
                      context.spec.max_episode_steps, std::move(generator));
}

}  // namespace acerac

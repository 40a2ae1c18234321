#include "acerac/core/run/evaluation.h"

#include <torch/torch.h>

#include <cmath>
#include <stdexcept>

namespace acerac {

EvalResult evaluate(Agent& agent, VecEnv& env, int episodes, uint64_t seed,
                    double smoothness_cutoff_hz) {
    if (episodes < 1 || env.num_envs() < episodes) {
        throw std::logic_error("evaluate: " + std::to_string(episodes) + " episodes on " +
                               std::to_string(env.num_envs()) + " env slots");
    }
    torch::NoGradGuard no_grad;
    env.reset(seed);
    const int d = env.spec().act_dim;
    std::vector<bool> done(episodes, false);
    std::vector<double> returns(episodes, 0.0), lengths(episodes, 0.0);
    std::vector<std::vector<float>> actions(episodes);
    SmoothnessAccumulator smooth;
    int remaining = episodes;
    while (remaining > 0) {
        torch::Tensor a = agent.act(env.obs(), env.episode_start(), ActMode::kDeterministic);
        const StepBatch& b = env.step(a);
        auto act = b.action.accessor<float, 2>();
        auto term = b.terminated.accessor<bool, 1>();
        auto trunc = b.truncated.accessor<bool, 1>();
        auto ep_return = b.episode_return.accessor<double, 1>();
        auto ep_length = b.episode_length.accessor<int64_t, 1>();
        for (int i = 0; i < episodes; ++i) {
            if (done[i]) continue;
            for (int j = 0; j < d; ++j) actions[i].push_back(act[i][j]);
            if (term[i] || trunc[i]) {
                done[i] = true;
                returns[i] = ep_return[i];
                lengths[i] = static_cast<double>(ep_length[i]);
                smooth.add(
                    action_smoothness(actions[i], d, env.spec().control_dt, smoothness_cutoff_hz),
                    lengths[i]);
                --remaining;
            }
        }
    }
    EvalResult r;
    r.returns = returns;
    r.lengths = lengths;
    double s = 0, s2 = 0, l = 0;
    for (int i = 0; i < episodes; ++i) s += returns[i], l += lengths[i];
    r.return_mean = s / episodes;
    for (int i = 0; i < episodes; ++i)
        s2 += (returns[i] - r.return_mean) * (returns[i] - r.return_mean);
    r.return_std = std::sqrt(s2 / episodes);
    r.length_mean = l / episodes;
    r.smoothness = smooth.mean();
    return r;
}

}  // namespace acerac

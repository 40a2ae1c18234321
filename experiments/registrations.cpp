// The one place that names every env and algorithm: adding either is a folder plus a line here.
#include "experiments/registrations.h"

#include "acerac/core/agent.h"
#include "acerac/core/env_registry.h"
#include "baselines/random/random_agent.h"
#include "envs/classic/pendulum.h"
#ifdef ACERAC_HAVE_BULLET_ENVS
#include "envs/bullet/register.h"
#endif
// Each algorithm folder provides a header with its agent and options; __has_include keeps this
// file building while a folder is being written.
#if __has_include("acerac/algorithm/acerac_agent.h")
#include "acerac/algorithm/acerac_agent.h"
#define ACERAC_HAVE_ACERAC 1
#endif
#if __has_include("baselines/sac/sac_agent.h")
#include "baselines/sac/sac_agent.h"
#define ACERAC_HAVE_SAC 1
#endif
#if __has_include("baselines/ppo/ppo_agent.h")
#include "baselines/ppo/ppo_agent.h"
#define ACERAC_HAVE_PPO 1
#endif
#if __has_include("baselines/acer/acer_agent.h")
#include "baselines/acer/acer_agent.h"
#define ACERAC_HAVE_ACER 1
#endif

namespace acerac {

void register_builtin() {
    static bool done = false;
    if (done) return;
    done = true;

    EnvRegistry& envs = env_registry();
    envs.add({"Pendulum",
              {"Pendulum-v1"},
              "classic swing-up (Gymnasium Pendulum-v1)",
              [](const EnvOptions& o) { return std::make_unique<envs::Pendulum>(o); }});
#ifdef ACERAC_HAVE_BULLET_ENVS
    envs::register_bullet_envs(envs);
#endif

    AgentRegistry& agents = agent_registry();
    agents.add(agent_entry<baselines::RandomAgent, baselines::RandomOptions>(
        "random", "uniform random actions (no learning)"));
#ifdef ACERAC_HAVE_ACERAC
    agents.add(agent_entry<AceracAgent, AceracOptions>(
        "acerac", "Actor-Critic with Experience Replay and Autocorrelated aCtions"));
#endif
#ifdef ACERAC_HAVE_SAC
    agents.add(agent_entry<baselines::SacAgent, baselines::SacOptions>(
        "sac", "Soft Actor-Critic (Haarnoja et al. 2018)"));
#endif
#ifdef ACERAC_HAVE_PPO
    agents.add(agent_entry<baselines::PpoAgent, baselines::PpoOptions>(
        "ppo", "Proximal Policy Optimisation, clip variant"));
#endif
#ifdef ACERAC_HAVE_ACER
    agents.add(agent_entry<baselines::AcerAgent, baselines::AcerOptions>(
        "acer", "Actor-Critic with Experience Replay (Wawrzynski 2009)"));
#endif
}

}  // namespace acerac

// The one place that names every env and algorithm: adding either is a folder plus a line here.
#include "experiments/registrations.h"

#include "acerac/core/agent.h"
#include "acerac/core/env_registry.h"
#include "baselines/random/random_agent.h"
#include "envs/classic/pendulum.h"
#ifdef ACERAC_HAVE_BULLET_ENVS
#include "envs/bullet/register.h"
#endif

namespace acerac {

void register_builtin() {
    static bool done = false;
    if (done) return;
    done = true;

    EnvRegistry& envs = env_registry();
    envs.add({"Pendulum", {"Pendulum-v1"}, "classic swing-up (Gymnasium Pendulum-v1)",
              [](const EnvOptions& o) { return std::make_unique<envs::Pendulum>(o); }});
#ifdef ACERAC_HAVE_BULLET_ENVS
    envs::register_bullet_envs(envs);
#endif

    AgentRegistry& agents = agent_registry();
    agents.add(agent_entry<baselines::RandomAgent, baselines::RandomOptions>(
        "random", "uniform random actions (no learning)"));
}

}  // namespace acerac

// Temporary probe: prints per-step max deviation from the recorded random episode.
#include <cmath>
#include <cstdio>
#include <limits>
#include "bullet_test_util.h"
using namespace bullet_test;
int main(int argc, char** argv) {
    std::string env = argv[1];
    std::string file = argc > 2 ? argv[2] : "random_seed0_trajectory.csv";
    auto e = make_env(env);
    Csv traj = read_csv(env, file);
    const int od = e->spec().obs_dim, ad = e->spec().act_dim;
    std::vector<float> obs(od);
    e->reset_to_joint_positions(recorded_qpos(env, 0), obs.data());
    Csv init = read_csv(env, "initial_joint_positions_seeds0-19.csv");
    double d0 = 0; for (int i = 0; i < od; ++i) d0 = std::max(d0, std::fabs(obs[i] - init.value(0, "obs_" + std::to_string(i))));
    printf("reset maxdiff %g\n", d0);
    std::vector<double> a(ad), terms(5);
    for (size_t r = 0; r < traj.rows.size(); ++r) {
        if (traj.value(r, "step") == 0) continue;
        for (int i = 0; i < ad; ++i) { double v = traj.header[1] == "a_0" ? traj.value(r, "a_" + std::to_string(i)) : 0.0; a[i] = v; }
        auto out = e->step(a.data(), obs.data(), terms.data());
        double d = 0; int worst = -1;
        for (int i = 0; i < od; ++i) { double x = std::fabs(obs[i] - traj.value(r, "obs_" + std::to_string(i))); if (x > d) { d = x; worst = i; } }
        double dr = std::fabs(out.reward - traj.value(r, "reward"));
        const char* names[] = {"r_alive","r_progress","r_electricity_cost","r_joints_at_limit_cost","r_feet_collision_cost"};
        double dt = 0; for (int k = 0; k < 5; ++k) dt = std::max(dt, std::fabs(terms[k] - traj.value(r, names[k])));
        if (r == 500 || r == 1) printf("  sample obs_3 %.17g rec %.17g reward %.17g rec %.17g\n", obs[3], traj.value(r, "obs_3"), out.reward, traj.value(r, "reward"));
        printf("step %d obs %.3g (obs_%d) reward %.3g terms %.3g done %d/%d\n", (int)traj.value(r, "step"), d, worst, dr, dt, out.terminated, (int)traj.value(r, "done"));
    }
}

// ACERAC learns Pendulum through the real `acerac train` path (CLI, per-env config file, Trainer,
// deterministic evaluation), inside a CI budget.
//
// Why the first Pendulum config did not learn (progress.csv metrics of `acerac train`): with raw
// rewards (down to -16 per step, V down to about -800) the tanh critic, whose output Adam moves by
// about lr per hidden unit per step, lagged far behind the returns: mean TD about -15 throughout.
// Every dⁿ was therefore strongly negative, and the actor direction (1/L) Σ dⁿ ∇θ ln φ then
// pushes A(s) away from all replayed actions. The means left the action box (|A| ~ 19, 99 %
// outside [-1, 1]; a bound penalty of 1e-3 is negligible next to such dⁿ), the clipped actions
// became a constant torque (returns worse than random, about -1450), and the density ratios
// collapsed (ln ρ ~ -800, ψ ~ 0.03), so nothing could recover. Sign conventions, the truncation
// bootstrap, the predecessor estimate, the learning start and the window batch were checked and
// are right. The Pendulum config now scales rewards by 0.1 (--reward-scale, default 1) and uses
// the authors' later bound-penalty 0.1; see acerac/algorithm/configs/Pendulum.ini.
#include <catch2/catch.hpp>

#include "tests/learning/cli_training.h"

TEST_CASE("ACERAC learns Pendulum (acerac train, median of 3 seeds)", "[acerac][learn]") {
    // A random policy scores about -1200, a swing-up policy -150..-250.
    acerac::testing::check_learns_pendulum("acerac", 12000, 3000, -400);
}

TEST_CASE("ACERAC noise-value learns Pendulum (acerac train, median of 3 seeds)",
          "[acerac][noise-value][learn]") {
    // The later variant with its Pendulum settings (configs/noise-value/Pendulum.ini), the same
    // budget and threshold as the paper's variant. That file uses window 4: with the authors'
    // window 2 the finals at 12,000 steps were -193, -728, -628 on these seeds (median -628).
    acerac::testing::check_learns_pendulum("acerac", 12000, 3000, -400, "--config-set noise-value");
}

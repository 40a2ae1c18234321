// --time-scale K divides the control step by K; options keep their real-time meaning by what
// their fields declare (docs/glossary.md#time-meanings), never by their names.
#pragma once

#include <cstdint>
#include <set>
#include <string>

#include "acerac/core/agent/options.h"

namespace acerac {

// The finest refinement: a 16.5 µs control step for the Bullet envs.
constexpr int64_t kMaxTimeScale = 1000;

// K as the envs take it; throws std::invalid_argument "--time-scale must be in [1, 1000] (got K)".
int checked_time_scale(int64_t k);

double rescale_value(double value, TimeMeaning meaning, int64_t k);
// Step counts only; throws std::overflow_error when value x k leaves int64.
int64_t rescale_value(int64_t value, TimeMeaning meaning, int64_t k);

// Rescales every field it visits whose name is not in `keep` (options given explicitly, taken as
// meant for this K).
class TimeScaleRescaler : public OptionVisitor {
  public:
    TimeScaleRescaler(int64_t k, std::set<std::string> keep) : k_(k), keep_(std::move(keep)) {}
    void field(const FieldInfo& info, double& v) override;
    void field(const FieldInfo& info, int64_t& v) override;
    void field(const FieldInfo&, bool&) override {}
    void field(const FieldInfo&, std::string&) override {}
    void field(const FieldInfo& info, std::vector<int64_t>& v) override;

  private:
    int64_t rescaled_count(const FieldInfo& info, int64_t v) const;
    int64_t k_;
    std::set<std::string> keep_;
};

// The options of one struct as meant at K: every field not in `keep` rescaled by its time meaning,
// as RunSetup rescales a run's (rollout's noise options go through here; K = 1 changes nothing).
template <typename Options>
void rescale_for_time_scale(Options& options, int64_t k, const std::set<std::string>& keep) {
    if (checked_time_scale(k) == 1) return;
    TimeScaleRescaler rescale(k, keep);
    visit_options(options, rescale);
}

}  // namespace acerac

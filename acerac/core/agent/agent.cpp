#include "acerac/core/agent/agent.h"

#include <algorithm>
#include <stdexcept>

#include "acerac/core/base/strings.h"
#include "acerac/core/env/env_registry.h"

namespace acerac {

void AgentRegistry::add(AgentEntry entry) {
    if (contains(entry.name)) throw std::logic_error("agent registered twice: " + entry.name);
    entries_.push_back(std::move(entry));
}

const AgentEntry& AgentRegistry::get(const std::string& name) const {
    for (const auto& e : entries_)
        if (e.name == name) return e;
    // "SAC" is sac: letter case is ignored when that leaves one name.
    const std::string same = case_insensitive_match(name, names());
    if (!same.empty()) return get(same);
    throw UnknownName("unknown algorithm '" + name + "'" + did_you_mean(name, names()) +
                      " (choices: " + join(names(), ", ") +
                      "; an out-of-tree one loads with --plugin PATH)");
}

bool AgentRegistry::contains(const std::string& name) const {
    for (const auto& e : entries_)
        if (e.name == name) return true;
    return false;
}

std::vector<std::string> AgentRegistry::names() const {
    std::vector<std::string> out;
    for (const auto& e : entries_) out.push_back(e.name);
    std::sort(out.begin(), out.end());  // registration order is the link order: not meaningful
    return out;
}

AgentRegistry& agent_registry() {
    static AgentRegistry registry;
    return registry;
}

}  // namespace acerac

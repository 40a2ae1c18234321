#include "acerac/core/agent.h"

#include <stdexcept>

#include "acerac/core/env_registry.h"
#include "acerac/core/strings.h"

namespace acerac {

void AgentRegistry::add(AgentEntry entry) {
    if (contains(entry.name)) throw std::logic_error("agent registered twice: " + entry.name);
    entries_.push_back(std::move(entry));
}

const AgentEntry& AgentRegistry::get(const std::string& name) const {
    for (const auto& e : entries_)
        if (e.name == name) return e;
    throw UnknownName("unknown algorithm '" + name + "' (choices: " + join(names(), ", ") + ")");
}

bool AgentRegistry::contains(const std::string& name) const {
    for (const auto& e : entries_)
        if (e.name == name) return true;
    return false;
}

std::vector<std::string> AgentRegistry::names() const {
    std::vector<std::string> out;
    for (const auto& e : entries_) out.push_back(e.name);
    return out;
}

AgentRegistry& agent_registry() {
    static AgentRegistry registry;
    return registry;
}

}  // namespace acerac

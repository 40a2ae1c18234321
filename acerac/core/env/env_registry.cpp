#include "acerac/core/env/env_registry.h"

#include "acerac/core/base/strings.h"
#include "acerac/core/env/action_clip.h"
#include "acerac/core/env/time_feature.h"

namespace acerac {

void EnvRegistry::add(EnvEntry entry) {
    std::vector<std::string> keys = entry.aliases;
    keys.insert(keys.begin(), entry.name);
    for (const auto& key : keys) {
        if (index_.count(key)) throw std::logic_error("env name registered twice: " + key);
        index_[key] = entries_.size();
    }
    entries_.push_back(std::move(entry));
}

const EnvEntry& EnvRegistry::get(const std::string& name_or_alias) const {
    auto it = index_.find(name_or_alias);
    if (it != index_.end()) return entries_[it->second];
    std::vector<std::string> keys;
    for (const auto& [key, index] : index_) keys.push_back(key);
    // "hopper" is Hopper: letter case is ignored when that leaves one name.
    const std::string same = case_insensitive_match(name_or_alias, keys);
    if (!same.empty()) return entries_[index_.at(same)];
    throw UnknownName("unknown env '" + name_or_alias + "'" + did_you_mean(name_or_alias, keys) +
                      " (choices: " + join(names(), ", ") +
                      "; an out-of-tree one loads with --plugin PATH)");
}

bool EnvRegistry::contains(const std::string& name_or_alias) const {
    return index_.count(name_or_alias) > 0;
}

std::vector<std::string> EnvRegistry::names() const {
    std::vector<std::string> out;
    for (const auto& e : entries_) out.push_back(e.name);
    return out;
}

std::unique_ptr<Env> EnvRegistry::make(const std::string& name_or_alias,
                                       const EnvOptions& options) const {
    std::unique_ptr<Env> env = get(name_or_alias).make(options);
    if (options.clip_actions) env = std::make_unique<ClipActionEnv>(std::move(env));
    if (options.time_feature) env = std::make_unique<TimeFeatureEnv>(std::move(env));
    return env;
}

EnvRegistry& env_registry() {
    static EnvRegistry registry;
    return registry;
}

}  // namespace acerac

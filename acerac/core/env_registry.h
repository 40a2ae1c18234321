// Names → environment factories. Adding an env is one folder plus one registration line in
// experiments/registrations.cpp.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "acerac/core/env.h"

namespace acerac {

// Thrown for a name the registry does not know; the message names it and lists the valid choices.
class UnknownName : public std::invalid_argument {
  public:
    using std::invalid_argument::invalid_argument;
};

using EnvFactory = std::function<std::unique_ptr<Env>(const EnvOptions&)>;

struct EnvEntry {
    std::string name;                  // canonical name, e.g. "Hopper"
    std::vector<std::string> aliases;  // e.g. "HopperBulletEnv-v0"
    std::string description;
    EnvFactory make;
};

class EnvRegistry {
  public:
    void add(EnvEntry entry);
    // Canonical entry for a name or alias; throws UnknownName.
    const EnvEntry& get(const std::string& name_or_alias) const;
    bool contains(const std::string& name_or_alias) const;
    // Canonical names in registration order.
    std::vector<std::string> names() const;
    std::unique_ptr<Env> make(const std::string& name_or_alias,
                              const EnvOptions& options = {}) const;

  private:
    std::vector<EnvEntry> entries_;
    std::map<std::string, size_t> index_;  // name or alias → entry
};

// The process-wide registry that experiments/registrations.cpp fills.
EnvRegistry& env_registry();

}  // namespace acerac

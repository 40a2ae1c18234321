// Names → environment factories. An env registers itself from its own source file:
//   ACERAC_REGISTER_ENV(EnvEntry{"MyEnv", {"MyEnv-v0"}, "what it is", factory});
// (or ACERAC_REGISTER_ENVS(fill) for a function adding several), and its folder's CMakeLists.txt
// calls acerac_register_component(<library>) so it is linked into the program and the tests.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "acerac/core/env/env.h"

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
    // The env with its options, wrappers included (--time-feature): build envs here, not with
    // get(name).make, so every env of a run (training, evaluation, rollout, film) is the same.
    std::unique_ptr<Env> make(const std::string& name_or_alias,
                              const EnvOptions& options = {}) const;

  private:
    std::vector<EnvEntry> entries_;
    std::map<std::string, size_t> index_;  // name or alias → entry
};

// The process-wide registry the envs fill while the program loads.
EnvRegistry& env_registry();

struct EnvRegistrar {
    explicit EnvRegistrar(EnvEntry entry) { env_registry().add(std::move(entry)); }
    explicit EnvRegistrar(void (*fill)(EnvRegistry&)) { fill(env_registry()); }
};

}  // namespace acerac

#define ACERAC_ENV_REGISTRAR_NAME2(line) acerac_env_registrar_##line
#define ACERAC_ENV_REGISTRAR_NAME(line) ACERAC_ENV_REGISTRAR_NAME2(line)
#define ACERAC_REGISTER_ENV(entry) \
    static const ::acerac::EnvRegistrar ACERAC_ENV_REGISTRAR_NAME(__LINE__) { entry }
#define ACERAC_REGISTER_ENVS(fill) \
    static const ::acerac::EnvRegistrar ACERAC_ENV_REGISTRAR_NAME(__LINE__) { fill }

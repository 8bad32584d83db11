#include "cellbench/daemon/method_registry.hpp"

#include <nlohmann/json.hpp>
#include <stdexcept>

namespace cellbench::daemon {

void MethodRegistry::add(const std::string& name, RpcHandler handler, std::string summary,
                         bool requires_auth) {
  if (name.empty() || !handler)
    throw std::invalid_argument("MethodRegistry: empty name or handler");
  const bool inserted =
      entries_.emplace(name, Entry{std::move(handler), requires_auth, std::move(summary)}).second;
  if (!inserted)
    throw std::invalid_argument("MethodRegistry: method '" + name + "' already exists");
}

const MethodRegistry::Entry* MethodRegistry::find(const std::string& name) const {
  const auto it = entries_.find(name);
  return it == entries_.end() ? nullptr : &it->second;
}

std::vector<std::string> MethodRegistry::names() const {
  std::vector<std::string> out;
  out.reserve(entries_.size());
  for (const auto& [name, entry] : entries_) out.push_back(name);
  return out;
}

}  // namespace cellbench::daemon

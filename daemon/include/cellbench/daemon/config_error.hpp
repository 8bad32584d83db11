#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace cellbench::daemon {

/// One problem found in a configuration: the key path (`robot.rsi.port`, `tracker.tools[1].name`,
/// empty for the document itself) and what is wrong with it.
struct ConfigIssue {
  std::string path;
  std::string message;
};

/// A configuration that cannot be used; holds every issue found, not just the first.
/// what() is the full report, one issue a line, each prefixed with the source name.
class ConfigError : public std::runtime_error {
 public:
  ConfigError(const std::string& source, std::vector<ConfigIssue> issues);
  [[nodiscard]] const std::vector<ConfigIssue>& issues() const { return issues_; }

 private:
  std::vector<ConfigIssue> issues_;
};

}  // namespace cellbench::daemon

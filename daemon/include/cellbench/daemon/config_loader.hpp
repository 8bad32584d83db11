#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "cellbench/daemon/config.hpp"

namespace cellbench::daemon {

/// Exit status of cellbenchd for a configuration it cannot use (sysexits.h EX_CONFIG).
inline constexpr int kExitConfig = 78;

/// Command-line overrides applied after validation (relative paths: to the working directory).
struct ConfigOverrides {
  std::optional<std::string> state_dir;
  std::optional<std::string> socket_path;
  /// sim.time_scale (0, 100]; only valid when the config has a simulated KRC or tracker.
  std::optional<double> time_scale;
};

/// Parses and validates a configuration document. Every key is checked; unknown and duplicate keys
/// are rejected; relative paths are resolved against `base_dir` (state_dir) and the state directory
/// (socket). Throws ConfigError listing every issue.
Config parse_config(std::string_view json_text, const std::string& source_name,
                    const std::filesystem::path& base_dir);

/// Reads and validates a file (relative paths in it are relative to the file's folder).
Config load_config_file(const std::filesystem::path& path);

/// The embedded default configuration (config/sim.json), parsed with base_dir = working directory.
Config load_default_config();

/// The text of config/sim.json as compiled into the binary.
std::string_view embedded_default_config_text();

/// Applies --state-dir / --socket; a socket path given without --socket follows a new state dir
/// when it was relative in the file. Throws ConfigError (key daemon.socket) when the resulting
/// socket path is too long for a Unix socket.
void apply_overrides(Config& config, const ConfigOverrides& overrides);

}  // namespace cellbench::daemon

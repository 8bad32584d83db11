// parse_config (the daemon's configuration loader) on arbitrary text.
// Invariants: the only exception is ConfigError, and it lists at least one issue; a config that
// loads has an absolute state directory and a socket path that fits sockaddr_un; its effective
// JSON loads again to the same effective JSON and the same resolved paths.
#include <exception>
#include <string>
#include <typeinfo>

#include "cellbench/daemon/config_error.hpp"
#include "cellbench/daemon/config_loader.hpp"
#include "fuzz_support.hpp"

namespace {

using cellbench::daemon::Config;
using cellbench::daemon::ConfigError;

bool load(std::string_view text, Config& out) {
  try {
    out = cellbench::daemon::parse_config(text, "fuzz.json", "/etc/cellbench");
    return true;
  } catch (const ConfigError& e) {
    FUZZ_CHECK(!e.issues().empty());
    FUZZ_CHECK(e.what()[0] != '\0');
    return false;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "parse_config threw a %s, not a ConfigError: %s\n", typeid(e).name(),
                 e.what());
    cellbench::fuzz::fail(__FILE__, __LINE__,
                          "parse_config threw something other than ConfigError");
  }
  return false;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  Config c;
  if (!load(text, c)) return 0;
  FUZZ_CHECK(!c.daemon.state_dir.empty() && c.daemon.state_dir.front() == '/');
  FUZZ_CHECK(!c.daemon.socket_path.empty() && c.daemon.socket_path.size() <= 107);
  Config again;
  FUZZ_CHECK(load(c.effective_json, again));
  FUZZ_CHECK(again.effective_json == c.effective_json);
  FUZZ_CHECK(again.daemon.state_dir == c.daemon.state_dir);
  FUZZ_CHECK(again.daemon.socket_path == c.daemon.socket_path);
  return 0;
}

#include "cellbench/cli/daemon_connection.hpp"

#include <CLI/CLI.hpp>
#include <cstdlib>

#include "cellbench/daemon/config_loader.hpp"

namespace cellbench::cli {

using nlohmann::json;

void DaemonConnection::add_options(CLI::App& cmd) {
  cmd.add_option("--socket", socket_,
                 "control socket of cellbenchd (default: $CELLBENCH_SOCKET, "
                 "else daemon.socket of --config or of the built-in sim.json)");
  cmd.add_option("--config", config_, "daemon configuration to take the socket path from")
      ->check(CLI::ExistingFile);
}

std::string DaemonConnection::resolve() const {
  if (!socket_.empty()) return socket_;
  const char* env = std::getenv("CELLBENCH_SOCKET");  // NOLINT(concurrency-mt-unsafe)
  if (env != nullptr && *env != '\0') return env;
  const auto cfg =
      config_.empty() ? daemon::load_default_config() : daemon::load_config_file(config_);
  return cfg.daemon.socket_path;
}

daemon::ControlClient DaemonConnection::connect() const {
  return daemon::ControlClient::connect_unix(resolve());
}

json rpc_result(const std::string& response) {
  const json j = json::parse(response);
  if (j.contains("error")) {
    throw RpcFailure(j["error"].value("code", 0),
                     j["error"].value("message", std::string("error")));
  }
  return j.at("result");
}

json rpc_call(daemon::ControlClient& client, const std::string& method, const json& params) {
  return rpc_result(client.call(method, params.dump()));
}

}  // namespace cellbench::cli

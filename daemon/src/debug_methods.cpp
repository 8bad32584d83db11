#include "cellbench/daemon/debug_methods.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <thread>

#include "cellbench/daemon/daemon.hpp"
#include "cellbench/daemon/method_registry.hpp"
#include "rpc_params.hpp"

namespace cellbench::daemon {

void register_debug_methods(Daemon& daemon) {
  if (!daemon.config().daemon.debug.allow_stall) return;
  daemon.logger()->warn("daemon.debug.allow_stall is on: debug.stall can block the io thread");
  daemon.methods().add(
      "debug.stall",
      [&daemon](const nlohmann::json& params, RpcSession& session) {
        RpcParams p(params, {"seconds"});
        const auto it = params.find("seconds");
        const double seconds = it != params.end() && it->is_number() ? it->get<double>() : -1.0;
        if (!(seconds > 0.0 && seconds <= 60.0)) {
          throw RpcParams::invalid("'seconds' must be in (0, 60]");
        }
        daemon.logger()->warn("debug.stall: blocking the io thread for {} s ({})", seconds,
                              session.peer());
        // Deliberately blocks the io thread: this is what the method is for.
        std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
        return nlohmann::json{{"stalled_s", seconds}};
      },
      "test only (daemon.debug.allow_stall): block the io thread {seconds}");
}

}  // namespace cellbench::daemon

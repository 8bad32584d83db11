#include "cellbench/daemon/debug_methods.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <thread>

#include "cellbench/daemon/daemon.hpp"
#include "cellbench/daemon/method_registry.hpp"
#include "cellbench/daemon/rpc_error.hpp"
#include "rpc_params.hpp"

namespace cellbench::daemon {

void register_debug_methods(Daemon& daemon, std::function<bool(double seconds)> stall_rsi) {
  if (!daemon.config().daemon.debug.allow_stall) return;
  daemon.logger()->warn("daemon.debug.allow_stall is on: debug.stall can block the io thread");
  daemon.methods().add(
      "debug.stall",
      [&daemon, stall_rsi = std::move(stall_rsi)](const nlohmann::json& params,
                                                  RpcSession& session) {
        RpcParams p(params, {"seconds", "loop"});
        const auto it = params.find("seconds");
        const double seconds = it != params.end() && it->is_number() ? it->get<double>() : -1.0;
        if (!(seconds > 0.0 && seconds <= 60.0)) {
          throw RpcParams::invalid("'seconds' must be in (0, 60]");
        }
        const std::string loop = p.string("loop", false).value_or("io");
        if (loop == "rsi") {
          if (!stall_rsi || !stall_rsi(seconds)) {
            throw RpcError(rpc_code::kInvalidParams, "Invalid params: RSI is not running");
          }
          daemon.logger()->warn("debug.stall: stalling the RSI reply thread for {} s ({})", seconds,
                                session.peer());
          return nlohmann::json{{"stalled_s", seconds}, {"loop", loop}};
        }
        if (loop != "io") throw RpcParams::invalid("'loop' must be \"io\" or \"rsi\"");
        daemon.logger()->warn("debug.stall: blocking the io thread for {} s ({})", seconds,
                              session.peer());
        // Deliberately blocks the io thread: this is what the method is for.
        std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
        return nlohmann::json{{"stalled_s", seconds}, {"loop", loop}};
      },
      "test only (daemon.debug.allow_stall): block the io thread or the RSI reply thread "
      "{seconds, loop?: io|rsi}");
}

}  // namespace cellbench::daemon

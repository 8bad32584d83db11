#pragma once

#include <functional>

namespace cellbench::daemon {

class Daemon;

/// Registers the test-only control methods that `daemon.debug` enables (none by default):
/// with `allow_stall`, `debug.stall {seconds, loop?}` blocks the io thread (loop "io", the
/// default; it answers afterwards) or, through `stall_rsi`, the RSI reply thread (loop "rsi"; it
/// answers at once) for 0 < seconds <= 60, so tests see the systemd watchdog stop being fed.
/// Before Daemon::start().
void register_debug_methods(Daemon& daemon, std::function<bool(double seconds)> stall_rsi = {});

}  // namespace cellbench::daemon

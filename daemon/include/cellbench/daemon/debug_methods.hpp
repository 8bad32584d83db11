#pragma once

namespace cellbench::daemon {

class Daemon;

/// Registers the test-only control methods that `daemon.debug` enables (none by default):
/// with `allow_stall`, `debug.stall {seconds}` blocks the io thread for 0 < seconds <= 60 (it
/// answers afterwards), so tests see the systemd watchdog stop being fed. Before Daemon::start().
void register_debug_methods(Daemon& daemon);

}  // namespace cellbench::daemon

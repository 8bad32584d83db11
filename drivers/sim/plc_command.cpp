#include "plc_command.hpp"

#include <poll.h>
#include <signal.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "cellbench/sim_plc/sim_plc.hpp"

namespace cellbench::sim {
namespace {

struct PlcOptions {
  std::string bind = "127.0.0.1";
  int port = 1502;
  std::vector<int> closed{0, 1, 2};
  double duration_s = 0.0;
};

/// Runs one stdin command; false on `quit`. Answers on stdout, errors on stderr.
bool command(sim_plc::SimPlc& plc, const std::string& line) {
  std::istringstream in(line);
  std::string verb;
  if (!(in >> verb) || verb[0] == '#') return true;
  try {
    if (verb == "quit") return false;
    if (verb == "di" || verb == "coil") {
      int address = -1;
      if (!(in >> address)) throw std::invalid_argument("expected an address");
      int value = -1;
      if (in >> value) {
        if (value != 0 && value != 1) throw std::invalid_argument("value must be 0 or 1");
        if (verb == "di")
          plc.set_discrete_input(address, value == 1);
        else
          plc.set_coil(address, value == 1);
      }
      const bool v = verb == "di" ? plc.discrete_input(address) : plc.coil(address);
      std::cout << verb << " " << address << " " << (v ? 1 : 0) << std::endl;
    } else if (verb == "freeze") {
      std::string arg;
      in >> arg;
      if (arg != "on" && arg != "off") throw std::invalid_argument("freeze on|off");
      plc.set_frozen(arg == "on");
      std::cout << "frozen " << arg << std::endl;
    } else if (verb == "drop") {
      plc.drop_clients();
      std::cout << "dropped clients" << std::endl;
    } else {
      throw std::invalid_argument("unknown command '" + verb +
                                  "' (di ADDR [0|1], coil ADDR [0|1], freeze on|off, drop, quit)");
    }
  } catch (const std::exception& e) {
    std::cerr << "cellbench-sim plc: " << e.what() << std::endl;
  }
  return true;
}

int run(const PlcOptions& o) {
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  sim_plc::SimPlcConfig cfg;
  cfg.bind = o.bind;
  cfg.port = o.port;
  cfg.closed_inputs = o.closed;
  sim_plc::SimPlc plc(cfg);
  plc.start();
  std::cout << "plc sim listening on tcp " << o.bind << ":" << plc.port() << std::endl;
  const auto t0 = std::chrono::steady_clock::now();
  std::string pending;
  bool stdin_open = true;
  for (;;) {
    if (o.duration_s > 0.0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() >=
            o.duration_s) {
      break;
    }
    pollfd pfd{STDIN_FILENO, POLLIN, 0};
    if (stdin_open && ::poll(&pfd, 1, 20) > 0) {
      char buf[512];
      const auto n = ::read(STDIN_FILENO, buf, sizeof buf);
      if (n <= 0) {
        stdin_open = false;  // keep serving until a signal or --duration-s
      } else {
        pending.append(buf, static_cast<std::size_t>(n));
        bool quit = false;
        for (auto nl = pending.find('\n'); nl != std::string::npos; nl = pending.find('\n')) {
          quit = quit || !command(plc, pending.substr(0, nl));
          pending.erase(0, nl + 1);
        }
        if (quit) break;
      }
    }
    const timespec tick{0, stdin_open ? 0 : 20'000'000};
    const int sig = sigtimedwait(&stop_signals, nullptr, &tick);
    if (sig == SIGINT || sig == SIGTERM) break;
  }
  plc.stop();
  const auto c = plc.counters();
  std::cout << "plc sim: " << c.clients << " clients, " << c.requests << " requests, " << c.ignored
            << " ignored" << std::endl;
  return 0;
}

}  // namespace

void add_plc_command(CLI::App& app) {
  auto o = std::make_shared<PlcOptions>();
  CLI::App* cmd = app.add_subcommand(
      "plc", "simulated cell PLC: Modbus TCP server (inputs flipped with commands on stdin)");
  cmd->add_option("--bind", o->bind, "IPv4 address to listen on")->capture_default_str();
  cmd->add_option("--port", o->port, "TCP port (0: ephemeral)")
      ->capture_default_str()
      ->check(CLI::Range(0, 65535));
  cmd->add_option("--closed", o->closed, "Discrete inputs that start closed (1)")
      ->delimiter(',')
      ->capture_default_str()
      ->check(CLI::Range(0, 65535));
  cmd->add_option("--duration-s", o->duration_s,
                  "Exit after this many seconds (0: until quit, SIGINT or SIGTERM)");
  cmd->callback([o] {
    int code = 0;
    try {
      code = run(*o);
    } catch (const std::exception& e) {
      std::cerr << "cellbench-sim plc: " << e.what() << "\n";
      throw CLI::RuntimeError(65);
    }
    if (code != 0) throw CLI::RuntimeError(code);
  });
}

}  // namespace cellbench::sim

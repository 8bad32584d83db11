#include "cellbench/test/daemon_process.hpp"

#include <signal.h>

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "cellbench/test/wait_for_socket.hpp"

namespace cellbench::test {

using nlohmann::json;
using namespace std::chrono_literals;

DaemonProcess::DaemonProcess(std::string binary, std::filesystem::path dir, const json& config)
    : binary_(std::move(binary)), dir_(std::move(dir)) {
  std::filesystem::create_directories(dir_);
  // The file names the same paths as the command line, so it is valid as it stands (a long
  // temporary directory would otherwise make the default socket path too long to check).
  json doc = config;
  if (doc.is_object() && doc.contains("daemon") && doc["daemon"].is_object()) {
    doc["daemon"]["state_dir"] = state_dir();
    doc["daemon"]["socket"] = socket_path();
  }
  std::ofstream out(config_path());
  out << doc.dump(2) << "\n";
  if (!out) throw std::runtime_error("cannot write " + config_path());
}

json DaemonProcess::sim_config(const std::filesystem::path& sim_json_path, const json& patch) {
  std::ifstream in(sim_json_path);
  if (!in) throw std::runtime_error("cannot read " + sim_json_path.string());
  json doc = json::parse(in);
  doc.merge_patch(patch);
  return doc;
}

void DaemonProcess::start(const std::vector<std::string>& extra_args) {
  if (child_ && child_->exited() == std::nullopt) {
    throw std::logic_error("DaemonProcess::start: cellbenchd is still running");
  }
  std::vector<std::string> argv{binary_,     "--config", config_path(), "--state-dir",
                                state_dir(), "--socket", socket_path()};
  argv.insert(argv.end(), extra_args.begin(), extra_args.end());
  child_.reset();
  {
    std::ofstream log(log_path(), std::ios::app);
    log << "---- test harness: starting cellbenchd\n";
  }
  child_ = std::make_unique<ChildProcess>(std::move(argv), log_path());
}

std::unique_ptr<RpcConnection> DaemonProcess::connect(std::chrono::milliseconds timeout) {
  if (!child_) throw std::logic_error("DaemonProcess::connect before start");
  std::string why;
  if (!wait_for_socket(socket_path(), *child_, timeout, &why)) {
    throw std::runtime_error("cellbenchd is not accepting connections on " + socket_path() + ": " +
                             why + "; log:\n" + log());
  }
  return std::make_unique<RpcConnection>(socket_path());
}

std::unique_ptr<RpcConnection> DaemonProcess::start_and_connect() {
  start();
  return connect();
}

void DaemonProcess::signal(int sig) const {
  if (child_) child_->signal(sig);
}

void DaemonProcess::kill9() {
  if (!child_) return;
  child_->signal(SIGKILL);
  if (!child_->wait_exit(60s)) throw std::runtime_error("cellbenchd survived SIGKILL");
}

std::optional<int> DaemonProcess::terminate(std::chrono::milliseconds timeout) {
  if (!child_) return std::nullopt;
  child_->signal(SIGTERM);
  return child_->wait_exit(timeout);
}

std::optional<int> DaemonProcess::wait_exit(std::chrono::milliseconds timeout) {
  if (!child_) return std::nullopt;
  return child_->wait_exit(timeout);
}

bool DaemonProcess::running() { return child_ && !child_->exited(); }

std::string DaemonProcess::log(std::size_t max_chars) const {
  std::ifstream in(log_path());
  std::ostringstream s;
  s << in.rdbuf();
  std::string text = s.str();
  if (text.size() > max_chars) text = "..." + text.substr(text.size() - max_chars);
  return text;
}

}  // namespace cellbench::test

#include "cellbench/test/wait_for_socket.hpp"

#include <thread>

#include "cellbench/daemon/control_client.hpp"

namespace cellbench::test {

bool wait_for_socket(const std::string& path, ChildProcess& child,
                     std::chrono::milliseconds timeout, std::string* why) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  std::string last_error;
  for (;;) {
    if (const auto status = child.exited()) {
      if (why) *why = "the process exited with status " + std::to_string(*status);
      return false;
    }
    try {
      (void)daemon::ControlClient::connect_unix(path);
      return true;
    } catch (const daemon::ControlClientError& e) {
      last_error = e.what();
    }
    if (std::chrono::steady_clock::now() >= deadline) {
      if (why)
        *why = "no connection within " + std::to_string(timeout.count()) + " ms: " + last_error;
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));  // bounded by the deadline
  }
}

}  // namespace cellbench::test

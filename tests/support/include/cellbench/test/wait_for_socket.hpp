#pragma once

#include <chrono>
#include <string>

#include "cellbench/test/child_process.hpp"

namespace cellbench::test {

/// Waits until the Unix socket `path` accepts a connection (true), `child` exits, or `timeout`
/// passes (false; `why` says which).
bool wait_for_socket(const std::string& path, ChildProcess& child,
                     std::chrono::milliseconds timeout, std::string* why = nullptr);

}  // namespace cellbench::test

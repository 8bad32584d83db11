// Test helper for storage_test: writes robot samples through Storage as fast as it can, prints
// "run ID" and then "committed BATCH TOTAL" after every durable batch, until it is SIGKILLed.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <thread>

#include "cellbench/daemon/storage.hpp"

namespace {
void say(const std::string& line) {
  const std::string text = line + "\n";
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(1, text.data() + done, text.size() - done);
    if (n <= 0) return;
    done += static_cast<std::size_t>(n);
  }
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: storage_kill_helper DB\n");
    return 2;
  }
  cellbench::daemon::StorageOptions options;
  options.db_path = argv[1];
  options.batch_interval = std::chrono::milliseconds(20);
  options.on_commit = [](const cellbench::daemon::CommitInfo& info) {
    say("committed " + std::to_string(info.batch) + " " + std::to_string(info.committed_samples));
  };
  cellbench::daemon::Storage storage(options);
  const auto run = storage.create_run("test.pose", "{}", std::nullopt, "measuring");
  say("run " + std::to_string(run));
  for (std::uint32_t i = 0;; ++i) {
    cellbench::daemon::RobotSample s;
    s.run_id = run;
    s.ipoc = i;
    s.t_host_us = static_cast<std::int64_t>(i);
    s.pose_robot = {1.0 * i, 2.0, 3.0, 4.0, 5.0, 6.0};
    while (!storage.enqueue(s)) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    if (i % 50 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

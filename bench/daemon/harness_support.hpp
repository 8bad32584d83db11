#pragma once

// Shared by the daemon harness programs (bench_cell_load, bench_daemon_resources): a scratch
// directory, /proc readers, free loopback ports, SCHED_FIFO, and waiting for the end of a run.
// Header-only; these are benchmark programs, not library code.

#include <netinet/in.h>
#include <pthread.h>
#include <sched.h>
#include <stdlib.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cellbench/test/rpc_connection.hpp"
#include "cellbench/test/run_waits.hpp"

namespace cellbench::bench {

using nlohmann::json;

/// A fresh directory under $TMPDIR (or /tmp), removed on destruction unless kept.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& prefix, bool keep) : keep_(keep) {
    std::string tmpl =
        (std::filesystem::temp_directory_path() / ("cellbench_" + prefix + "_XXXXXX")).string();
    std::vector<char> buf(tmpl.begin(), tmpl.end());
    buf.push_back('\0');
    if (::mkdtemp(buf.data()) == nullptr) {
      throw std::runtime_error("mkdtemp " + tmpl + ": " + std::strerror(errno));
    }
    path_ = buf.data();
  }
  ~ScratchDir() {
    if (keep_) return;
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }
  void keep() { keep_ = true; }

 private:
  std::filesystem::path path_;
  bool keep_;
};

/// A loopback port that was free a moment ago (SOCK_DGRAM or SOCK_STREAM).
inline std::uint16_t free_loopback_port(int type) {
  const int fd = ::socket(AF_INET, type, 0);
  if (fd < 0) throw std::runtime_error(std::string("socket: ") + std::strerror(errno));
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof a;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
    ::close(fd);
    throw std::runtime_error(std::string("bind: ") + std::strerror(errno));
  }
  ::close(fd);
  return ntohs(a.sin_port);
}

/// Puts `thread` on SCHED_FIFO `priority` (0: leaves it as it is). Returns "" or the error.
inline std::string set_fifo(pthread_t thread, int priority) {
  if (priority <= 0) return "";
  sched_param sp{};
  sp.sched_priority = priority;
  const int rc = ::pthread_setschedparam(thread, SCHED_FIFO, &sp);
  return rc == 0 ? "" : std::strerror(rc);
}

/// One reading of a process's memory and CPU from /proc.
struct ProcSample {
  double t_s = 0.0;            ///< host seconds since the sampler started
  std::int64_t rss_kib = 0;    ///< VmRSS
  std::int64_t hwm_kib = 0;    ///< VmHWM (peak RSS)
  std::int64_t anon_kib = 0;   ///< RssAnon (heap, stacks)
  std::int64_t file_kib = 0;   ///< RssFile (binary, libraries, mapped files)
  std::int64_t shmem_kib = 0;  ///< RssShmem (e.g. SQLite's -shm wal-index)
  double cpu_s = 0.0;          ///< utime + stime
  int threads = 0;
};

/// Reads /proc/<pid>/status and /proc/<pid>/stat; nothing if the process is gone.
inline std::optional<ProcSample> read_proc(pid_t pid) {
  ProcSample s;
  {
    std::ifstream in("/proc/" + std::to_string(pid) + "/status");
    if (!in) return std::nullopt;
    std::string line;
    while (std::getline(in, line)) {
      auto value = [&line] { return std::stoll(line.substr(line.find(':') + 1)); };
      if (line.rfind("VmRSS:", 0) == 0) s.rss_kib = value();
      if (line.rfind("VmHWM:", 0) == 0) s.hwm_kib = value();
      if (line.rfind("RssAnon:", 0) == 0) s.anon_kib = value();
      if (line.rfind("RssFile:", 0) == 0) s.file_kib = value();
      if (line.rfind("RssShmem:", 0) == 0) s.shmem_kib = value();
      if (line.rfind("Threads:", 0) == 0) s.threads = static_cast<int>(value());
    }
  }
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string stat;
  if (!std::getline(in, stat)) return std::nullopt;
  // Fields after the command (which may hold spaces) start at the last ')'.
  std::istringstream rest(stat.substr(stat.rfind(')') + 2));
  std::vector<std::string> f;
  for (std::string w; rest >> w;) f.push_back(w);
  if (f.size() < 13) return std::nullopt;
  // f[0] is field 3 (state); utime and stime are fields 14 and 15.
  const double tick = static_cast<double>(::sysconf(_SC_CLK_TCK));
  s.cpu_s = (std::stod(f[11]) + std::stod(f[12])) / tick;
  return s;
}

inline bool is_terminal(const std::string& state) { return test::is_terminal_run_state(state); }

/// The run's end (tests/support run_waits.hpp): null on timeout; a run paused for longer than
/// `max_pause` ends the wait with the `paused` transition.
inline json wait_run_end(test::RpcConnection& rpc, std::int64_t run_id,
                         std::chrono::milliseconds timeout,
                         std::chrono::milliseconds max_pause = std::chrono::seconds(60)) {
  return test::wait_run_end_unpaused(rpc, run_id, timeout, max_pause);
}

/// The calibration of the simulated cell's truth (config sim.truth + tool), for calibration.set.
inline json true_calibration(const json& config) {
  const json& truth = config.at("sim").at("truth");
  json p = config.at("tool").at("p_flange_tool_mm");
  const json err = truth.value("marker_offset_error_mm", json::array({0.0, 0.0, 0.0}));
  for (std::size_t i = 0; i < 3; ++i) p[i] = p[i].get<double>() + err[i].get<double>();
  return json{{"q_tracker_robot", truth.at("T_tracker_robot").at("q")},
              {"t_tracker_robot_mm", truth.at("T_tracker_robot").at("t_mm")},
              {"p_flange_tool_mm", p}};
}

}  // namespace cellbench::bench

// Fault injection against the simulated cell (cellbenchd as a program, driven only through its
// socket): corrupted tracker replies, RSI replies stopped (the KRC's RSITimeout), the EKI
// connection dropped while a move runs, the database full (simulated, and the daemon.max_db_mb
// cap). Each test asserts what the daemon reports and that nothing it reported as stored is lost:
// the run's stored row counts (runs.get) and status.storage.committed_samples never decrease across
// the fault, every attained pose is there at the end, and after a restart at least what was
// committed. docs/testing.md, "Fault-injection suite", lists these with the other fault tests.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <cctype>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <thread>

#include "integration_env.hpp"

namespace cellbench::integration {
namespace {

bool contains(const std::string& text, const std::string& what) {
  return lower(text).find(lower(what)) != std::string::npos;
}

/// What the daemon reports as stored for run `id`: its rows (runs.get, counted in the database)
/// and the committed-samples counter of this daemon process (status.storage).
struct Stored {
  std::int64_t robot = 0;
  std::int64_t tracker = 0;
  std::int64_t poses = 0;
  std::int64_t committed_samples = 0;  ///< -1: from another daemon process (not comparable)

  static Stored read(test::RpcConnection& rpc, std::int64_t id) {
    const json run = rpc.result("runs.get", {{"id", id}});
    const json st = rpc.result("status")["storage"];
    return {run["samples"]["robot"].get<std::int64_t>(),
            run["samples"]["tracker"].get<std::int64_t>(),
            run["samples"]["attained_poses"].get<std::int64_t>(),
            st["committed_samples"].get<std::int64_t>()};
  }
  [[nodiscard]] std::int64_t rows() const { return robot + tracker + poses; }
  [[nodiscard]] std::string str() const {
    return "robot " + std::to_string(robot) + ", tracker " + std::to_string(tracker) +
           ", attained_poses " + std::to_string(poses) + ", committed_samples " +
           std::to_string(committed_samples);
  }
};

/// Nothing reported stored at `before` is missing at `after` (`when` names the moment).
void expect_kept(const Stored& before, const Stored& after, const std::string& when) {
  EXPECT_GE(after.robot, before.robot) << when << ": " << before.str() << " -> " << after.str();
  EXPECT_GE(after.tracker, before.tracker) << when << ": " << before.str() << " -> " << after.str();
  EXPECT_GE(after.poses, before.poses) << when << ": " << before.str() << " -> " << after.str();
  if (before.committed_samples >= 0 && after.committed_samples >= 0) {
    EXPECT_GE(after.committed_samples, before.committed_samples)
        << when << ": " << before.str() << " -> " << after.str();
  }
}

/// After a restart: every sample the previous process had committed is a row (only one run
/// records samples in these fresh state directories), and no row of `before` is gone.
void expect_kept_after_restart(const Stored& before, Stored after, const std::string& when) {
  EXPECT_GE(after.rows(), before.committed_samples)
      << when << ": samples reported committed are missing: " << before.str() << " -> "
      << after.str();
  after.committed_samples = -1;
  expect_kept(before, after, when);
}

int count_events(const json& run, const std::string& event) {
  int n = 0;
  for (const auto& t : run["transitions"]) n += t["event"] == event ? 1 : 0;
  return n;
}

auto to(const std::string& state) {
  return [state](const json& p) { return p.value("to", "") == state; };
}

/// The simulated cell at `time_scale`, imperfections off, with a storage queue deep enough that a
/// few seconds without commits refuse nothing (so "nothing lost" can be asserted exactly), and
/// without the PLC: a PLC poll timing out on a loaded machine opens the interlocks, a pause only
/// an operator resumes (the Interlocks test covers those).
json fault_config(double time_scale, const json& daemon = json::object()) {
  json patch = cell_patch(time_scale, false);
  patch["plc"] = nullptr;
  patch["sim"]["plc"] = json{{"enabled", false}};
  patch["daemon"] = json{{"sample_queue_capacity", 1000000}};
  patch["daemon"].merge_patch(daemon);
  return sim_config(patch);
}

class FaultInjection : public ::testing::Test {
 protected:
  void TearDown() override {
    if (h_) print_log_on_failure(h_->daemon);
  }

  /// Starts the daemon, loads the true calibration and starts a pose test of `cycles` cycles.
  std::unique_ptr<test::RpcConnection> start_pose_test(const json& config, int cycles,
                                                       std::int64_t& id,
                                                       const json& extra = json::object()) {
    h_ = std::make_unique<Harness>(config, "fault");
    auto rpc = h_->daemon.start_and_connect();
    rpc->subscribe({"state"});
    const json truth = rpc->result("sim.truth");
    const json set = set_true_calibration(*rpc, truth);
    EXPECT_TRUE(set.contains("result")) << set.dump();
    json params{{"test", "pose"}, {"cycles", cycles}};
    params.merge_patch(extra);
    const json started = rpc->call("test.start", params);
    EXPECT_TRUE(started.contains("result")) << started.dump();
    id = started.contains("result") ? started["result"]["run_id"].get<std::int64_t>() : -1;
    return rpc;
  }

  /// Waits until run `id` has stored its first attained pose (after the first `measured`).
  static void wait_first_pose_stored(test::RpcConnection& rpc, std::int64_t id) {
    ASSERT_TRUE(wait_state(
        rpc, id, [](const json& p) { return p.value("event", "") == "measured"; }, 120s))
        << "the run never measured a pose";
    ASSERT_TRUE(eventually(
        [&] {
          return rpc.result("runs.get", {{"id", id}})["samples"]["attained_poses"] >= 1;
        },
        30s))
        << "the first attained pose was not stored";
  }

  /// The run completes with every pose of every cycle stored and measured once; returns what is
  /// stored at the end.
  static Stored expect_complete(test::RpcConnection& rpc, std::int64_t id, int cycles) {
    const json end = wait_run_end_unpaused(rpc, id, 240s);
    EXPECT_FALSE(end.is_null()) << "the run did not end within 240 s after the fault";
    const json run = rpc.result("runs.get", {{"id", id}});
    EXPECT_EQ(end.value("to", ""), "done") << end.dump() << "\n" << run["transitions"].dump(2);
    EXPECT_EQ(run["samples"]["attained_poses"], 5 * cycles) << run["samples"].dump();
    const json& results = run["results"];
    const json poses = results.contains("characteristics") && results["characteristics"].is_object()
                           ? results["characteristics"].value("poses", json::array())
                           : json::array();
    EXPECT_EQ(poses.size(), 5U) << results.dump(2);
    for (const auto& p : poses) {
      EXPECT_TRUE(p.is_object() && p.value("n", -1) == cycles) << p.dump();
    }
    return Stored::read(rpc, id);
  }

  std::unique_ptr<Harness> h_;
};

// --- corrupted tracker replies --------------------------------------------------------------

TEST_F(FaultInjection, CorruptedTrackerRepliesAreCountedAndDroppedAndTheRunCompletes) {
  constexpr int kCycles = 2;
  constexpr int kCorrupt = 40;
  std::int64_t id = 0;
  auto rpc = start_pose_test(fault_config(10.0), kCycles, id);
  ASSERT_GT(id, 0);
  // While the run measures: corrupted replies land in settling and measurement windows.
  ASSERT_TRUE(wait_state(*rpc, id, to("measuring"), 120s)) << "the run never measured";
  const json before_status = rpc->result("status");
  const Stored before = Stored::read(*rpc, id);
  const auto counter = [](const json& status, const char* name) {
    return status["tracker"]["counters"][name].get<std::int64_t>();
  };
  const json fault =
      rpc->call("sim.fault", {{"device", "tracker"}, {"kind", "crc"}, {"count", kCorrupt}});
  ASSERT_TRUE(fault.contains("result")) << fault.dump();
  EXPECT_EQ(fault["result"]["count"], kCorrupt);

  // The simulated tracker sends them; the daemon counts each one as a CRC error (or, if it came
  // too late under load, as a timeout) and drops it.
  json status;
  ASSERT_TRUE(eventually(
      [&] {
        status = rpc->result("status");
        return status["sim"]["tracker"]["crc_flipped"].get<std::int64_t>() -
                       before_status["sim"]["tracker"]["crc_flipped"].get<std::int64_t>() >=
                   kCorrupt &&
               counter(status, "crc_errors") - counter(before_status, "crc_errors") +
                       counter(status, "timeouts") - counter(before_status, "timeouts") >=
                   kCorrupt;
      },
      60s))
      << "the corrupted replies were not all counted: " << status["tracker"].dump() << "\n"
      << status["sim"].dump();
  const std::int64_t crc = counter(status, "crc_errors") - counter(before_status, "crc_errors");
  EXPECT_GE(crc, 1) << status["tracker"].dump();
  EXPECT_LE(crc, kCorrupt) << "more CRC errors than corrupted replies: "
                           << status["tracker"].dump();
  EXPECT_EQ(status["sim"]["tracker"]["crc_flipped"].get<std::int64_t>() -
                before_status["sim"]["tracker"]["crc_flipped"].get<std::int64_t>(),
            kCorrupt);
  expect_kept(before, Stored::read(*rpc, id), "after the corrupted replies");

  const Stored end = expect_complete(*rpc, id, kCycles);
  expect_kept(before, end, "at the end");
  // 40 in a row are more than the driver's limit of failed polls: it backs off and reconnects, so
  // the run may pause naming the tracker (a loaded machine may add link hiccups); every pause was
  // resumed by itself.
  const json run = rpc->result("runs.get", {{"id", id}});
  EXPECT_EQ(count_events(run, "pause"), count_events(run, "resume")) << run["transitions"].dump(2);
  const json st = rpc->result("status")["storage"];
  EXPECT_EQ(st["write_errors"], 0) << st.dump();
  EXPECT_EQ(st["overflow"], 0) << st.dump();
}

// --- RSI replies stopped: the KRC's RSITimeout --------------------------------------------------

TEST_F(FaultInjection, RsiStoppedPausesNamingTheRobotLinkAndTheRunResumesAndCompletes) {
  constexpr int kCycles = 2;
  std::int64_t id = 0;
  auto rpc = start_pose_test(fault_config(10.0), kCycles, id);
  ASSERT_GT(id, 0);
  ASSERT_NO_FATAL_FAILURE(wait_first_pose_stored(*rpc, id));
  const Stored before = Stored::read(*rpc, id);
  const json before_status = rpc->result("status");
  // 3 s: far beyond the KRC's RSI timeout and the daemon's 0.3 s grace for a link that is down.
  const json fault =
      rpc->call("sim.fault", {{"device", "rsi"}, {"kind", "stop"}, {"duration_s", 3.0}});
  ASSERT_TRUE(fault.contains("result")) << fault.dump();

  const auto paused = wait_state(*rpc, id, to("paused"), 120s);
  ASSERT_TRUE(paused) << "stopping the RSI replies did not pause the run";
  const std::string reason = paused->message["params"].value("reason", "");
  EXPECT_TRUE(contains(reason, "robot") && contains(reason, "rsi")) << reason;
  expect_kept(before, Stored::read(*rpc, id), "while paused");

  const auto resumed = wait_state(
      *rpc, id, [](const json& p) { return p.value("from", "") == "paused"; }, 120s);
  ASSERT_TRUE(resumed) << "the run did not resume after RSI came back";
  EXPECT_EQ(resumed->message["params"].value("event", ""), "resume") << resumed->message.dump();
  // The KRC timed out and its watchdog restarted RSI; the daemon counts the restart too.
  const json status = rpc->result("status");
  EXPECT_GT(status["sim"]["krc"]["rsi_restarts"].get<std::int64_t>(),
            before_status["sim"]["krc"]["rsi_restarts"].get<std::int64_t>())
      << status["sim"]["krc"].dump();
  EXPECT_GT(status["robot"]["counters"]["link_losses"].get<std::int64_t>(),
            before_status["robot"]["counters"]["link_losses"].get<std::int64_t>())
      << status["robot"].dump();

  const Stored end = expect_complete(*rpc, id, kCycles);
  expect_kept(before, end, "at the end");
  const json run = rpc->result("runs.get", {{"id", id}});
  EXPECT_GE(count_events(run, "pause"), 1) << run["transitions"].dump(2);
  EXPECT_EQ(count_events(run, "pause"), count_events(run, "resume")) << run["transitions"].dump(2);
}

// --- EKI dropped while a move runs ----------------------------------------------------------

TEST_F(FaultInjection, EkiDroppedMidMovePausesTheRunWhichReapproachesAndCompletes) {
  constexpr int kCycles = 2;
  std::int64_t id = 0;
  // Slow moves (20 % velocity at time scale 5), so that the drop lands well inside one.
  auto rpc = start_pose_test(fault_config(5.0), kCycles, id, {{"velocity_percent", 20}});
  ASSERT_GT(id, 0);
  ASSERT_NO_FATAL_FAILURE(wait_first_pose_stored(*rpc, id));
  const Stored before = Stored::read(*rpc, id);
  ASSERT_TRUE(wait_state(*rpc, id, to("moving"), 120s));
  const json before_status = rpc->result("status");
  // The true flange moves: two instants 20 ms apart differ by more than 0.2 mm.
  ASSERT_TRUE(eventually(
      [&] {
        const std::int64_t t = now_us();
        const json at =
            rpc->result("sim.truth", {{"at_host_us", json::array({t - 20000, t})}})["at"];
        if (!at[0]["flange"].is_array() || !at[1]["flange"].is_array()) return false;
        double d2 = 0.0;
        for (std::size_t i = 0; i < 3; ++i) {
          const double d = at[1]["flange"][i].get<double>() - at[0]["flange"][i].get<double>();
          d2 += d * d;
        }
        return d2 > 0.2 * 0.2;
      },
      60s))
      << "the robot did not move after the moving transition";
  const json drop = rpc->call("sim.fault", {{"device", "eki"}, {"kind", "drop"}});
  ASSERT_TRUE(drop.contains("result")) << drop.dump();

  const auto paused = wait_state(*rpc, id, to("paused"), 120s);
  ASSERT_TRUE(paused) << "an EKI drop mid-move did not pause the run";
  // The move in progress ended with the link ("robot link lost"), not a link found down between
  // moves: the drop was mid-move.
  const std::string reason = paused->message["params"].value("reason", "");
  EXPECT_TRUE(contains(reason, "robot link lost")) << reason;
  EXPECT_EQ(paused->message["params"].value("from", ""), "moving") << paused->message.dump();
  const json status = rpc->result("status");
  EXPECT_EQ(status["robot"]["counters"]["moves_link_lost"].get<std::int64_t>(),
            before_status["robot"]["counters"]["moves_link_lost"].get<std::int64_t>() + 1)
      << status["robot"].dump();
  expect_kept(before, Stored::read(*rpc, id), "while paused");

  const auto resumed = wait_state(
      *rpc, id, [](const json& p) { return p.value("from", "") == "paused"; }, 120s);
  ASSERT_TRUE(resumed) << "the run did not resume after EKI reconnected";
  EXPECT_EQ(resumed->message["params"].value("event", ""), "resume") << resumed->message.dump();
  EXPECT_GT(rpc->result("status")["robot"]["eki"]["connects"].get<std::int64_t>(),
            before_status["robot"]["eki"]["connects"].get<std::int64_t>());

  const Stored end = expect_complete(*rpc, id, kCycles);
  expect_kept(before, end, "at the end");
}

// --- the database full ----------------------------------------------------------------------

TEST_F(FaultInjection, DiskFullMidRunPausesHoldsTheDataAndResumesWhenSpaceIsBack) {
  constexpr int kCycles = 2;
  std::int64_t id = 0;
  // Time scale 5: longer measurement windows, fewer link hiccups on a loaded machine (a run that
  // is already paused for one when the disk fills up stays paused with that reason).
  auto rpc = start_pose_test(fault_config(5.0), kCycles, id);
  ASSERT_GT(id, 0);
  ASSERT_NO_FATAL_FAILURE(wait_first_pose_stored(*rpc, id));
  const Stored before = Stored::read(*rpc, id);
  ASSERT_GT(before.committed_samples, 0);
  const json fault =
      rpc->call("sim.fault", {{"device", "storage"}, {"kind", "full"}, {"duration_s", 3.0}});
  CB_SKIP_IF_MISSING(fault, "sim.fault storage", "the fault-injection suite");
  ASSERT_TRUE(fault.contains("result")) << fault.dump();

  // Measured data that cannot be stored stops the run, with the reason.
  const auto paused = wait_state(
      *rpc, id,
      [](const json& p) {
        return p.value("to", "") == "paused" && contains(p.value("reason", ""), "storage");
      },
      60s);
  ASSERT_TRUE(paused) << "a full database did not pause the run";
  const std::string reason = paused->message["params"].value("reason", "");
  EXPECT_TRUE(contains(reason, "storage") && contains(reason, "full")) << reason;
  // The daemon keeps answering, says what is wrong, and holds the samples (nothing dropped).
  json storage = rpc->result("status")["storage"];
  if (storage["state"] == "full") {  // (unless the 3 s already passed on a very slow machine)
    EXPECT_TRUE(contains(storage["fault"].get<std::string>(), "full")) << storage.dump();
    EXPECT_GT(storage["held"].get<std::int64_t>(), 0) << storage.dump();
  }
  EXPECT_GE(storage["write_errors"].get<std::int64_t>(), 1) << storage.dump();
  expect_kept(before, Stored::read(*rpc, id), "while the database is full");
  EXPECT_EQ(rpc->result("runs.list")["runs"][0]["state"], "paused");

  // Space is back: the held samples are committed and the run resumes by itself.
  const auto resumed = wait_state(
      *rpc, id, [](const json& p) { return p.value("from", "") == "paused"; }, 120s);
  ASSERT_TRUE(resumed) << "the run did not resume when the database had space again";
  EXPECT_EQ(resumed->message["params"].value("event", ""), "resume") << resumed->message.dump();
  storage = rpc->result("status")["storage"];
  EXPECT_EQ(storage["state"], "ok") << storage.dump();
  EXPECT_EQ(storage["fault"], "") << storage.dump();

  const Stored end = expect_complete(*rpc, id, kCycles);
  expect_kept(before, end, "at the end");
  storage = rpc->result("status")["storage"];
  EXPECT_EQ(storage["overflow"], 0) << storage.dump();
  EXPECT_EQ(storage["lost"], 0) << storage.dump();
  EXPECT_EQ(storage["held"], 0) << storage.dump();

  // Everything stored survives a kill -9.
  h_->daemon.kill9();
  rpc.reset();
  auto again = h_->daemon.start_and_connect();
  const json run = again->result("runs.get", {{"id", id}});
  EXPECT_EQ(run["state"], "done");
  EXPECT_EQ(run["samples"]["attained_poses"], 5 * kCycles);
  expect_kept_after_restart(end, Stored::read(*again, id), "after kill -9 and restart");
}

/// The size of `p` (0 if it does not exist).
std::uint64_t file_size_or_0(const std::filesystem::path& p) {
  std::error_code ec;
  const auto n = std::filesystem::file_size(p, ec);
  return ec ? 0 : static_cast<std::uint64_t>(n);
}

TEST_F(FaultInjection, AFileSizeLimitIsADiskFullAndTheRunResumesWhenItIsLifted) {
  constexpr int kCycles = 2;
  std::int64_t id = 0;
  auto rpc = start_pose_test(fault_config(5.0), kCycles, id);
  ASSERT_GT(id, 0);
  ASSERT_NO_FATAL_FAILURE(wait_first_pose_stored(*rpc, id));
  const Stored before = Stored::read(*rpc, id);
  // The file system refuses to grow the daemon's files (RLIMIT_FSIZE set on the running daemon:
  // EFBIG, SIGXFSZ ignored): a little room beyond the largest of the database, its WAL and the log.
  const auto pid = static_cast<pid_t>(rpc->result("status")["pid"].get<std::int64_t>());
  const std::filesystem::path db = std::filesystem::path(h_->daemon.state_dir()) / "cellbench.db";
  const std::uint64_t largest = std::max({file_size_or_0(db), file_size_or_0(db.string() + "-wal"),
                                          file_size_or_0(h_->daemon.log_path())});
  rlimit old{};
  ASSERT_EQ(::prlimit(pid, RLIMIT_FSIZE, nullptr, &old), 0);
  const rlimit tight{static_cast<rlim_t>(largest + 64 * 1024), old.rlim_max};
  ASSERT_EQ(::prlimit(pid, RLIMIT_FSIZE, &tight, nullptr), 0);

  const auto paused = wait_state(
      *rpc, id,
      [](const json& p) {
        return p.value("to", "") == "paused" && contains(p.value("reason", ""), "storage");
      },
      60s);
  const json storage = rpc->result("status")["storage"];
  ASSERT_EQ(::prlimit(pid, RLIMIT_FSIZE, &old, nullptr), 0);  // space is back
  ASSERT_TRUE(paused) << "a file that cannot grow did not pause the run: " << storage.dump();
  EXPECT_TRUE(contains(paused->message["params"].value("reason", ""), "file size limit"))
      << paused->message.dump();
  EXPECT_EQ(storage["state"], "full") << storage.dump();
  EXPECT_GT(storage["held"].get<std::int64_t>(), 0) << storage.dump();
  expect_kept(before, Stored::read(*rpc, id), "while the files cannot grow");

  const auto resumed = wait_state(
      *rpc, id, [](const json& p) { return p.value("from", "") == "paused"; }, 120s);
  ASSERT_TRUE(resumed) << "the run did not resume when the limit was lifted: "
                       << rpc->result("status")["storage"].dump();
  const Stored end = expect_complete(*rpc, id, kCycles);
  expect_kept(before, end, "at the end");
  const json st = rpc->result("status")["storage"];
  EXPECT_EQ(st["state"], "ok") << st.dump();
  EXPECT_EQ(st["lost"], 0) << st.dump();
  EXPECT_EQ(st["overflow"], 0) << st.dump();

  h_->daemon.kill9();
  rpc.reset();
  auto again = h_->daemon.start_and_connect();
  EXPECT_EQ(again->result("runs.get", {{"id", id}})["state"], "done");
  expect_kept_after_restart(end, Stored::read(*again, id), "after kill -9 and restart");
}

TEST_F(FaultInjection, DatabaseCapStopsTheRunKeepsTheDaemonAnsweringAndLosesNothingCommitted) {
  std::int64_t id = 0;
  // 1 MB: the run's samples reach it within seconds, long before a run of 30 cycles ends.
  auto rpc = start_pose_test(fault_config(10.0, {{"max_db_mb", 1}}), 30, id);
  ASSERT_GT(id, 0);
  ASSERT_TRUE(eventually(
      [&] {
        const json st = rpc->result("status");
        return st["storage"]["state"] == "full" && st["run"].is_object() &&
               st["run"]["state"] == "paused";
      },
      120s))
      << "reaching daemon.max_db_mb did not pause the run: " << rpc->result("status").dump();
  // The pause names the cap, unless the run was already paused by a link hiccup of a loaded
  // machine when the database filled up (then that pause cannot resume).
  const json history = rpc->result("runs.get", {{"id", id}})["transitions"];
  const std::string reason = history.back().value("note", "");
  EXPECT_EQ(history.back()["to"], "paused");
  EXPECT_TRUE((contains(reason, "storage") && contains(reason, "max_db_mb")) ||
              contains(reason, "robot") || contains(reason, "tracker"))
      << reason;

  // While full: the daemon answers, the storage section says so, nothing stored goes away, and
  // the run stays paused across further failed attempts (nothing resumes it by itself).
  json status = rpc->result("status");
  EXPECT_EQ(status["storage"]["state"], "full") << status["storage"].dump();
  EXPECT_EQ(status["storage"]["max_db_mb"], 1) << status["storage"].dump();
  EXPECT_TRUE(contains(status["storage"]["fault"].get<std::string>(), "max_db_mb"))
      << status["storage"].dump();
  const Stored at_pause = Stored::read(*rpc, id);
  const std::int64_t errors = status["storage"]["write_errors"];
  ASSERT_TRUE(eventually(
      [&] {
        return rpc->result("status")["storage"]["write_errors"].get<std::int64_t>() >= errors + 2;
      },
      30s))
      << "the held batch is not tried again";
  status = rpc->result("status");
  EXPECT_EQ(status["run"]["state"], "paused") << status["run"].dump();
  EXPECT_GT(status["storage"]["held"].get<std::int64_t>(), 0) << status["storage"].dump();
  const Stored full = Stored::read(*rpc, id);
  expect_kept(at_pause, full, "while the database stays full");
  EXPECT_FALSE(rpc->result("runs.list")["runs"].empty());

  // The operator aborts: the run's records have a reserve beyond the cap, so that is stored.
  const json aborted = rpc->call("run.abort", {{"id", id}, {"reason", "database full"}});
  ASSERT_TRUE(aborted.contains("result")) << aborted.dump();
  const json end = wait_run_end(*rpc, id, 60s);
  EXPECT_EQ(end.value("to", ""), "aborted") << end.dump();
  // SIGTERM with samples still held: a clean exit (the held samples are counted as lost).
  const Stored last = Stored::read(*rpc, id);
  expect_kept(full, last, "after the abort");
  EXPECT_EQ(h_->daemon.terminate(), std::optional<int>(0)) << "no clean exit with a full database";
  rpc.reset();
  EXPECT_TRUE(contains(h_->daemon.log(200000), "could not be stored")) << "the loss is not logged";

  // Restart with the cap lifted (space is back): the aborted run and its data are there, and a
  // new run stores samples again.
  json config = json::parse(std::ifstream(h_->daemon.config_path()));
  config["daemon"]["max_db_mb"] = 0;
  std::ofstream(h_->daemon.config_path()) << config.dump(2);
  auto again = h_->daemon.start_and_connect();
  const json run = again->result("runs.get", {{"id", id}});
  EXPECT_EQ(run["state"], "aborted") << run.dump();
  EXPECT_GE(count_events(run, "pause"), 1) << run["transitions"].dump(2);
  EXPECT_EQ(run["transitions"].back()["event"], "abort") << run["transitions"].dump(2);
  expect_kept_after_restart(last, Stored::read(*again, id), "after the restart");
  EXPECT_EQ(again->result("status")["storage"]["state"], "ok");
  again->subscribe({"state"});
  const json next = again->call("test.start", {{"test", "pose"}, {"cycles", 1}});
  ASSERT_TRUE(next.contains("result")) << next.dump();
  const std::int64_t id2 = next["result"]["run_id"];
  EXPECT_TRUE(eventually(
      [&] {
        return again->result("runs.get", {{"id", id2}})["samples"]["robot"] > 0;
      },
      60s))
      << "no samples stored after the space came back";
  EXPECT_TRUE(again->call("run.abort", {{"id", id2}}).contains("result"));
  EXPECT_EQ(wait_run_end(*again, id2, 60s).value("to", ""), "aborted");
}

}  // namespace
}  // namespace cellbench::integration

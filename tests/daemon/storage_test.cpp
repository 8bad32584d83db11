#include "cellbench/daemon/storage.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <functional>
#include <future>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

extern char** environ;  // NOLINT: POSIX

namespace {

namespace fs = std::filesystem;
using cellbench::daemon::CommitInfo;
using cellbench::daemon::RobotSample;
using cellbench::daemon::Storage;
using cellbench::daemon::StorageError;
using cellbench::daemon::StorageOptions;
using cellbench::daemon::TrackerSample;
using namespace std::chrono_literals;

class StorageTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("cellbench_storage_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  StorageOptions options() {
    StorageOptions o;
    o.db_path = dir_ / "cellbench.db";
    return o;
  }
  fs::path dir_;
};

/// Collects commit notifications; wait() blocks until a predicate holds (5 s deadline).
struct CommitLog {
  std::mutex m;
  std::condition_variable cv;
  std::vector<CommitInfo> commits;
  void add(const CommitInfo& c) {
    {
      std::lock_guard lock(m);
      commits.push_back(c);
    }
    cv.notify_all();
  }
  bool wait_for_samples(std::uint64_t n) {
    std::unique_lock lock(m);
    return cv.wait_for(lock, 5s,
                       [&] { return !commits.empty() && commits.back().committed_samples >= n; });
  }
};

RobotSample robot(std::int64_t run, std::uint32_t i) {
  RobotSample s;
  s.run_id = run;
  s.ipoc = i;
  s.t_host_us = 1000 * static_cast<std::int64_t>(i);
  s.pose_robot = {540.0 + i, 0.5, 895.0, -180.0, 0.0, -180.0};
  s.joints_deg = {0.0, -90.0, 90.0, 0.0, 0.0, static_cast<double>(i)};
  return s;
}

std::string sql_text(const fs::path& db, const std::string& query) {
  sqlite3* h = nullptr;
  EXPECT_EQ(sqlite3_open_v2(db.c_str(), &h, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(h, query.c_str(), -1, &st, nullptr), SQLITE_OK) << sqlite3_errmsg(h);
  std::string out;
  if (sqlite3_step(st) == SQLITE_ROW) {
    const auto* t = sqlite3_column_text(st, 0);
    if (t != nullptr) out = reinterpret_cast<const char*>(t);
  }
  sqlite3_finalize(st);
  sqlite3_close(h);
  return out;
}

TEST_F(StorageTest, TimerCommitsWithoutFlush) {
  CommitLog log;
  auto o = options();
  o.batch_interval = 50ms;
  o.on_commit = [&](const CommitInfo& c) { log.add(c); };
  Storage s(o);
  const auto run = s.create_run("test.pose", "{\"cycles\":3}", std::nullopt, "moving");
  for (std::uint32_t i = 0; i < 10; ++i) ASSERT_TRUE(s.enqueue(robot(run, i)));
  ASSERT_TRUE(log.wait_for_samples(10));
  EXPECT_EQ(s.count_robot_samples(run), 10);
  const auto back = s.robot_samples(run);
  ASSERT_EQ(back.size(), 10U);
  EXPECT_EQ(back[3].ipoc, 3U);
  EXPECT_DOUBLE_EQ(back[3].pose_robot[0], 543.0);
  EXPECT_DOUBLE_EQ(back[7].joints_deg[5], 7.0);
  EXPECT_EQ(s.stats().committed_samples, 10U);
}

TEST_F(StorageTest, FullBatchCommitsBeforeTheTimer) {
  CommitLog log;
  auto o = options();
  o.batch_interval = 60s;  // only the size trigger can commit within the 5 s wait
  o.max_batch = 100;
  o.on_commit = [&](const CommitInfo& c) { log.add(c); };
  Storage s(o);
  for (std::uint32_t i = 0; i < 250; ++i) ASSERT_TRUE(s.enqueue(robot(1, i)));
  ASSERT_TRUE(log.wait_for_samples(200));
  s.flush();
  EXPECT_EQ(s.count_robot_samples(1), 250);
  EXPECT_GE(s.stats().committed_batches, 2U);
}

TEST_F(StorageTest, OverflowIsRefusedAndCounted) {
  auto o = options();
  o.batch_interval = 60s;
  o.queue_capacity = 10;
  Storage s(o);
  int refused = 0;
  for (std::uint32_t i = 0; i < 15; ++i) {
    TrackerSample t;
    t.run_id = 1;
    t.frame = i;
    if (!s.enqueue(t)) ++refused;
  }
  EXPECT_EQ(refused, 5);
  EXPECT_EQ(s.stats().overflow, 5U);
  EXPECT_EQ(s.stats().queued, 10U);
  s.flush();
  EXPECT_EQ(s.count_tracker_samples(1), 10);
  EXPECT_EQ(s.stats().queued, 0U);
}

TEST_F(StorageTest, SynchronousWritesAreNotStarvedByAContinuousProducer) {
  auto o = options();
  // Small batches behind a deep, always refilled queue: the queue never drains while the producer
  // runs, so a write that waited for an empty queue would never happen.
  o.max_batch = 20;
  o.queue_capacity = 2000;
  Storage s(o);
  std::atomic<bool> stop{false};
  std::thread producer([&] {
    for (std::uint32_t i = 0; !stop; ++i) s.enqueue(robot(7, i));  // keeps the queue full
  });
  auto writes = std::async(std::launch::async, [&] {
    for (int i = 0; i < 3; ++i) {
      const auto run = s.create_run("test.pose", "{}", std::nullopt, "moving");
      s.record_transition(run, "moving", "aborted", "abort", "", true);
    }
    return true;
  });
  const bool finished = writes.wait_for(30s) == std::future_status::ready;
  stop = true;
  producer.join();
  ASSERT_TRUE(finished) << "run writes starved behind the sample queue";
  EXPECT_TRUE(writes.get());
  EXPECT_EQ(s.list_runs(100, 0).size(), 3U);
  s.flush();
  EXPECT_GT(s.count_robot_samples(7), 0);
}

/// Polls `f` (10 ms) until true or `timeout`.
bool eventually(const std::function<bool()>& f, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (f()) return true;
    std::this_thread::sleep_for(10ms);
  }
  return f();
}

TEST_F(StorageTest, ABatchThatCannotBeStoredIsHeldAndStoredWhenSpaceIsBack) {
  auto o = options();
  o.batch_interval = 20ms;
  o.retry_interval = 50ms;
  Storage s(o);
  const auto run = s.create_run("test.pose", "{}", std::nullopt, "moving");
  for (std::uint32_t i = 0; i < 100; ++i) ASSERT_TRUE(s.enqueue(robot(run, i)));
  s.flush();
  ASSERT_EQ(s.count_robot_samples(run), 100);
  EXPECT_FALSE(s.fault());

  s.simulate_full(60s);
  for (std::uint32_t i = 100; i < 5100; ++i) ASSERT_TRUE(s.enqueue(robot(run, i)));
  ASSERT_TRUE(eventually([&] { return s.fault().has_value(); }, 10s)) << "no fault reported";
  EXPECT_NE(s.fault()->find("full"), std::string::npos) << *s.fault();
  ASSERT_TRUE(eventually([&] { return s.stats().write_errors >= 2; }, 10s)) << "not retried";
  auto st = s.stats();
  EXPECT_EQ(st.state, "full");
  EXPECT_GT(st.held, 0U);
  EXPECT_EQ(st.queued, 5000U) << "nothing of the failed batches is dropped";
  EXPECT_EQ(st.committed_samples, 100U);
  EXPECT_EQ(s.count_robot_samples(run), 100) << "a failed batch leaves nothing behind";
  // Run records are written meanwhile (a reserve beyond the limit), without waiting for space.
  s.record_transition(run, "moving", "paused", "pause", "storage full", false);
  EXPECT_EQ(s.get_run(run)->state, "paused");
  s.flush();  // returns although the held samples are not stored

  s.simulate_full(0ms);  // space is back
  ASSERT_TRUE(eventually([&] { return !s.fault().has_value(); }, 10s)) << "no recovery";
  s.flush();
  st = s.stats();
  EXPECT_EQ(st.state, "ok");
  EXPECT_EQ(st.held, 0U);
  EXPECT_EQ(st.lost, 0U);
  EXPECT_EQ(st.committed_samples, 5100U);
  const auto rows = s.robot_samples(run);
  ASSERT_EQ(rows.size(), 5100U);
  for (std::size_t i = 0; i < rows.size(); ++i) ASSERT_EQ(rows[i].ipoc, i) << "order at " << i;
}

TEST_F(StorageTest, TheDatabaseCapStopsSampleBatchesNotRunRecordsAndClosingCountsTheLoss) {
  const auto cap = 512U * 1024U;
  std::int64_t run = 0;
  std::uint64_t committed = 0;
  {
    auto o = options();
    o.batch_interval = 20ms;
    o.retry_interval = 50ms;
    o.max_batch = 500;
    o.max_db_bytes = cap;
    Storage s(o);
    EXPECT_EQ(s.stats().max_db_bytes, cap);
    run = s.create_run("test.pose", "{}", std::nullopt, "moving");
    // ~150 bytes a row: 20 000 rows are several times the cap.
    for (std::uint32_t i = 0; i < 20000; ++i) ASSERT_TRUE(s.enqueue(robot(run, i)));
    ASSERT_TRUE(eventually([&] { return s.fault().has_value(); }, 20s)) << "the cap is not felt";
    EXPECT_NE(s.fault()->find("max_db_mb"), std::string::npos) << *s.fault();
    const auto st = s.stats();
    EXPECT_EQ(st.state, "full");
    committed = st.committed_samples;
    EXPECT_GT(committed, 0U);
    EXPECT_LT(committed, 20000U);
    EXPECT_EQ(static_cast<std::uint64_t>(s.count_robot_samples(run)), committed);
    s.record_transition(run, "moving", "aborted", "abort", "database full", true);
    s.save_result(run, "summary", "{\"ended\":\"abort\"}");
    EXPECT_LE(fs::file_size(dir_ / "cellbench.db"), cap + Storage::kControlReserveBytes);
  }  // closes with samples held: counted as lost, and it does not hang
  Storage reopened(options());
  EXPECT_EQ(reopened.get_run(run)->state, "aborted");
  EXPECT_EQ(reopened.results(run).size(), 1U);
  const auto rows = reopened.robot_samples(run);
  ASSERT_EQ(rows.size(), committed);
  for (std::size_t i = 0; i < rows.size(); ++i) ASSERT_EQ(rows[i].ipoc, i) << "gap at " << i;
}

TEST_F(StorageTest, WalModeAndSchemaVersion) {
  { Storage s(options()); }
  EXPECT_EQ(sql_text(dir_ / "cellbench.db", "PRAGMA journal_mode"), "wal");
  EXPECT_EQ(sql_text(dir_ / "cellbench.db", "PRAGMA user_version"),
            std::to_string(Storage::schema_version()));
}

TEST_F(StorageTest, MigratesAVersion1Database) {
  const fs::path db = dir_ / "cellbench.db";
  {
    sqlite3* h = nullptr;
    ASSERT_EQ(sqlite3_open(db.c_str(), &h), SQLITE_OK);
    const std::string v1 = std::string(Storage::migration_sql(1)) +
                           "INSERT INTO runs(kind, state, created_at_us, updated_at_us) "
                           "VALUES('test.pose', 'done', 1, 2);"
                           "INSERT INTO robot_samples(run_id, t_host_us, ipoc) VALUES(1, 5, 7);"
                           "PRAGMA user_version = 1;";
    ASSERT_EQ(sqlite3_exec(h, v1.c_str(), nullptr, nullptr, nullptr), SQLITE_OK)
        << sqlite3_errmsg(h);
    sqlite3_close(h);
  }
  Storage s(options());
  EXPECT_EQ(sql_text(db, "PRAGMA user_version"), std::to_string(Storage::schema_version()));
  const auto run = s.get_run(1);
  ASSERT_TRUE(run);
  EXPECT_EQ(run->state, "done");
  EXPECT_EQ(s.count_robot_samples(1), 1);
  EXPECT_TRUE(s.run_transitions(1).empty());  // the v2 table exists and is empty
  EXPECT_TRUE(s.interrupted_runs().empty());
}

TEST_F(StorageTest, MigratesAVersion2DatabaseKeepingItsAttainedPoses) {
  const fs::path db = dir_ / "cellbench.db";
  {
    sqlite3* h = nullptr;
    ASSERT_EQ(sqlite3_open(db.c_str(), &h), SQLITE_OK);
    const std::string v2 = std::string(Storage::migration_sql(1)) +
                           std::string(Storage::migration_sql(2)) +
                           "INSERT INTO runs(kind, state, created_at_us, updated_at_us) "
                           "VALUES('test.pose', 'done', 1, 2);"
                           "INSERT INTO attained_poses VALUES(1, 'pose', 3, 2, 77, 1, 2, 3, 0, 90, "
                           "0, 1.5, 2.5, 3.5, 0, 90, 0);"
                           "PRAGMA user_version = 2;";
    ASSERT_EQ(sqlite3_exec(h, v2.c_str(), nullptr, nullptr, nullptr), SQLITE_OK)
        << sqlite3_errmsg(h);
    sqlite3_close(h);
  }
  Storage s(options());
  const auto poses = s.attained_poses(1);
  ASSERT_EQ(poses.size(), 1U);
  EXPECT_EQ(poses[0].pose_index, 3);
  EXPECT_EQ(poses[0].cycle, 2);
  EXPECT_EQ(poses[0].attained[2], 3.5);
  EXPECT_EQ(poses[0].label, "");
  EXPECT_EQ(poses[0].direction, "");
}

TEST_F(StorageTest, ReadsBackTrackerSamplesAndAttainedPosesOfOneRun) {
  Storage s(options());
  std::vector<TrackerSample> frames;
  for (int i = 0; i < 5; ++i) {
    TrackerSample t;
    t.run_id = i % 2 == 0 ? 1 : 2;
    t.t_host_us = 100 - i;  // read back in time order
    t.t_device_us = 1000 + i;
    t.frame = static_cast<std::uint32_t>(i);
    t.port_handle = 10 + i;
    t.visible = i != 2;
    t.p_tracker_mm = {1.0 * i, 2.0 * i, 3.0 * i};
    t.q_tracker_tool = {0.5, -0.5, 0.5, -0.5};
    t.rms_error_mm = 0.125 * i;
    t.status = static_cast<std::uint32_t>(7 * i);
    frames.push_back(t);
    ASSERT_TRUE(s.enqueue(t));
  }
  cellbench::daemon::AttainedPose p;
  p.run_id = 1;
  p.test = "multidirectional";
  p.pose_index = 2;
  p.cycle = 4;
  p.t_host_us = 55;
  p.commanded = {1, 2, 3, 4, 5, 6};
  p.attained = {1.25, 2.25, 3.25, 4, 5, 6};
  p.label = "P2";
  p.direction = "-Y";
  ASSERT_TRUE(s.enqueue(p));
  s.flush();
  const auto t1 = s.tracker_samples(1);
  ASSERT_EQ(t1.size(), 3U);
  EXPECT_EQ(t1[0].frame, 4U);
  EXPECT_EQ(t1[2].frame, 0U);
  EXPECT_FALSE(t1[1].visible);
  EXPECT_EQ(t1[0].port_handle, 14);
  EXPECT_EQ(t1[0].p_tracker_mm[2], 12.0);
  EXPECT_EQ(t1[0].q_tracker_tool[3], -0.5);
  EXPECT_EQ(t1[0].rms_error_mm, 0.5);
  EXPECT_EQ(t1[0].status, 28U);
  EXPECT_EQ(t1[0].t_device_us, 1004);
  EXPECT_EQ(s.tracker_samples(2).size(), 2U);
  const auto poses = s.attained_poses(1);
  ASSERT_EQ(poses.size(), 1U);
  EXPECT_EQ(poses[0].test, "multidirectional");
  EXPECT_EQ(poses[0].label, "P2");
  EXPECT_EQ(poses[0].direction, "-Y");
  EXPECT_EQ(poses[0].commanded, p.commanded);
  EXPECT_EQ(poses[0].attained, p.attained);
  EXPECT_TRUE(s.attained_poses(2).empty());
}

TEST_F(StorageTest, RefusesANewerSchema) {
  const fs::path db = dir_ / "cellbench.db";
  sqlite3* h = nullptr;
  ASSERT_EQ(sqlite3_open(db.c_str(), &h), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(h, "PRAGMA user_version = 99", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(h);
  try {
    Storage s(options());
    FAIL();
  } catch (const StorageError& e) {
    EXPECT_NE(std::string(e.what()).find("schema version 99 is newer"), std::string::npos)
        << e.what();
  }
}

TEST_F(StorageTest, RunsCalibrationsResultsRoundTrip) {
  Storage s(options());
  const auto cfg = s.save_config_snapshot("sim.json", "{\"a\":1}");
  const auto run = s.create_run("calibrate.base", "{\"kind\":\"base\"}", cfg, "connecting");
  s.record_transition(run, "connecting", "calibrating", "begin_calibration", "", false);
  const auto cal = s.save_calibration(run, "base", "{\"rms_mm\":0.01}");
  s.set_run_calibration(run, cal);
  s.save_result(run, "rms_mm", "0.01");
  s.save_result(run, "rms_mm", "0.02");  // replaced, not duplicated
  s.record_transition(run, "calibrating", "done", "program_complete", "ok", true);
  cellbench::daemon::AttainedPose p;
  p.run_id = run;
  p.test = "pose";
  p.pose_index = 1;
  ASSERT_TRUE(s.enqueue(p));
  s.flush();

  const auto r = s.get_run(run);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->state, "done");
  EXPECT_EQ(r->kind, "calibrate.base");
  EXPECT_EQ(r->config_id, cfg);
  EXPECT_EQ(r->calibration_id, cal);
  EXPECT_TRUE(r->ended_at_us);
  EXPECT_EQ(r->note, "ok");
  const auto tr = s.run_transitions(run);
  ASSERT_EQ(tr.size(), 3U);
  EXPECT_EQ(tr[0].event, "create");
  EXPECT_EQ(tr[2].to, "done");
  EXPECT_EQ(s.get_calibration(cal)->result_json, "{\"rms_mm\":0.01}");
  EXPECT_EQ(s.get_config_snapshot(cfg)->source, "sim.json");
  const auto res = s.results(run);
  ASSERT_EQ(res.size(), 1U);
  EXPECT_EQ(res[0].value_json, "0.02");
  EXPECT_EQ(s.count_attained_poses(run), 1);
  EXPECT_FALSE(s.get_run(run + 100));
  EXPECT_THROW(s.record_transition(run + 100, "a", "b", "c", "", false), StorageError);

  const auto second = s.create_run("test.pose", "{}", cfg, "connecting");
  const auto list = s.list_runs(10, 0);
  ASSERT_EQ(list.size(), 2U);
  EXPECT_EQ(list[0].id, second);  // newest first
  EXPECT_EQ(s.list_runs(1, 1).at(0).id, run);
}

TEST_F(StorageTest, ActiveRunsAreMarkedInterruptedOnOpen) {
  std::int64_t active = 0;
  std::int64_t finished = 0;
  {
    Storage s(options());
    active = s.create_run("test.pose", "{}", std::nullopt, "measuring");
    finished = s.create_run("test.pose", "{}", std::nullopt, "connecting");
    s.record_transition(finished, "connecting", "aborted", "abort", "", true);
  }
  Storage s(options());
  EXPECT_EQ(s.interrupted_runs(), std::vector<std::int64_t>{active});
  EXPECT_EQ(s.get_run(active)->state, "interrupted");
  EXPECT_EQ(s.get_run(finished)->state, "aborted");
  EXPECT_EQ(s.run_transitions(active).back().from, "measuring");
  EXPECT_EQ(s.run_transitions(active).back().to, "interrupted");
}

/// Spawns the helper with its stdout on a pipe, reads lines until `batches` commits were reported,
/// then SIGKILLs it. Returns the committed total it last reported and the run id.
struct KillResult {
  std::int64_t run = 0;
  std::uint64_t committed = 0;
  int status = 0;
};

KillResult run_and_kill(const fs::path& db, std::uint64_t batches) {
  int fds[2];
  EXPECT_EQ(pipe2(fds, O_CLOEXEC), 0);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[1], 1);
  std::string helper = STORAGE_KILL_HELPER;
  std::string path = db.string();
  char* argv[] = {helper.data(), path.data(), nullptr};
  pid_t pid = 0;
  EXPECT_EQ(posix_spawn(&pid, argv[0], &actions, nullptr, argv, environ), 0);
  posix_spawn_file_actions_destroy(&actions);
  close(fds[1]);

  KillResult r;
  std::string buf;
  const auto deadline = std::chrono::steady_clock::now() + 30s;
  bool done = false;
  while (!done && std::chrono::steady_clock::now() < deadline) {
    pollfd p{fds[0], POLLIN, 0};
    if (poll(&p, 1, 1000) <= 0) continue;
    char chunk[4096];
    const ssize_t n = read(fds[0], chunk, sizeof chunk);
    if (n <= 0) break;
    buf.append(chunk, static_cast<std::size_t>(n));
    std::size_t nl = 0;
    while ((nl = buf.find('\n')) != std::string::npos) {
      std::istringstream line(buf.substr(0, nl));
      buf.erase(0, nl + 1);
      std::string word;
      line >> word;
      if (word == "run") {
        line >> r.run;
      } else if (word == "committed") {
        std::uint64_t batch = 0;
        line >> batch >> r.committed;
        if (batch >= batches) {
          kill(pid, SIGKILL);
          done = true;
          break;
        }
      }
    }
  }
  if (!done) kill(pid, SIGKILL);
  waitpid(pid, &r.status, 0);
  close(fds[0]);
  EXPECT_TRUE(done) << "the helper did not report " << batches << " batches in time";
  return r;
}

TEST_F(StorageTest, KillNineLosesNoCommittedSample) {
  const fs::path db = dir_ / "cellbench.db";
  const KillResult k = run_and_kill(db, 8);
  ASSERT_TRUE(WIFSIGNALED(k.status));
  EXPECT_EQ(WTERMSIG(k.status), SIGKILL);
  ASSERT_GT(k.run, 0);
  ASSERT_GT(k.committed, 0U);

  Storage s(options());
  EXPECT_EQ(s.interrupted_runs(), std::vector<std::int64_t>{k.run});
  EXPECT_EQ(s.get_run(k.run)->state, "interrupted");
  const auto samples = s.robot_samples(k.run);
  // Every sample reported committed is there; later batches may have landed before the kill.
  ASSERT_GE(samples.size(), k.committed);
  // Batches commit in order, so what is stored is exactly the prefix 0..n-1.
  for (std::size_t i = 0; i < samples.size(); ++i) {
    ASSERT_EQ(samples[i].ipoc, i) << "gap at sample " << i;
    ASSERT_DOUBLE_EQ(samples[i].pose_robot[0], static_cast<double>(i));
  }
}

}  // namespace

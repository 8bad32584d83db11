#include "cellbench/daemon/run_manager.hpp"

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <filesystem>
#include <vector>

#include "cellbench/daemon/storage.hpp"

namespace {

namespace fs = std::filesystem;
using cellbench::daemon::RunDriver;
using cellbench::daemon::RunError;
using cellbench::daemon::RunEvent;
using cellbench::daemon::RunManager;
using cellbench::daemon::RunState;
using cellbench::daemon::RunTransition;
using cellbench::daemon::Storage;
using cellbench::daemon::StorageError;

/// Records what the orchestrator seam is told.
struct RecordingDriver final : RunDriver {
  std::vector<std::pair<std::int64_t, RunTransition>> seen;
  void on_transition(std::int64_t run_id, const RunTransition& t) override {
    seen.emplace_back(run_id, t);
  }
};

class RunManagerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("cellbench_runmgr_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    cellbench::daemon::StorageOptions o;
    o.db_path = dir_ / "db";
    storage_ = std::make_unique<Storage>(o);
  }
  void TearDown() override {
    storage_.reset();
    fs::remove_all(dir_);
  }
  fs::path dir_;
  std::unique_ptr<Storage> storage_;
};

TEST_F(RunManagerTest, PersistsNotifiesAndDrivesAcceptedTransitionsOnly) {
  int notified = 0;
  RunManager runs(*storage_, [&](std::int64_t, const RunTransition&) { ++notified; });
  RecordingDriver driver;
  runs.set_driver(&driver);
  EXPECT_FALSE(runs.current());
  EXPECT_THROW(runs.apply(RunEvent::kPause), RunError);

  const auto id = runs.begin_run("test.pose", R"({"cycles":2})", std::nullopt);
  EXPECT_TRUE(runs.active());
  EXPECT_THROW(runs.begin_run("test.pose", "{}", std::nullopt), RunError);
  EXPECT_EQ(runs.current()->state, RunState::kConnecting);

  const auto rejected = runs.apply(RunEvent::kMeasured);
  EXPECT_FALSE(rejected.accepted);
  EXPECT_EQ(notified, 0);
  EXPECT_TRUE(driver.seen.empty());
  EXPECT_EQ(storage_->run_transitions(id).size(), 1U);  // only "create"

  EXPECT_TRUE(runs.apply(RunEvent::kConnected).accepted);
  EXPECT_TRUE(runs.apply(RunEvent::kPause, "tracker link lost").accepted);
  EXPECT_EQ(runs.current()->paused_from, RunState::kMoving);
  EXPECT_EQ(storage_->get_run(id)->state, "paused");
  EXPECT_EQ(storage_->get_run(id)->note, "tracker link lost");
  EXPECT_TRUE(runs.apply(RunEvent::kAbort, "operator").accepted);
  EXPECT_FALSE(runs.active());
  EXPECT_EQ(runs.current()->state, RunState::kAborted);  // kept until the next run
  EXPECT_EQ(notified, 3);
  ASSERT_EQ(driver.seen.size(), 3U);
  EXPECT_EQ(driver.seen[1].first, id);
  EXPECT_EQ(driver.seen[1].second.to, RunState::kPaused);
  EXPECT_EQ(storage_->get_run(id)->state, "aborted");
  EXPECT_TRUE(storage_->get_run(id)->ended_at_us);

  // A new run may begin once the last one has ended.
  const auto next = runs.begin_run("calibrate.base", "{}", std::nullopt);
  EXPECT_NE(next, id);
  runs.interrupt("shutdown");
  EXPECT_FALSE(runs.current());
  EXPECT_EQ(storage_->get_run(next)->state, "interrupted");
}

TEST_F(RunManagerTest, APauseThatCannotBeStoredIsStillTakenAProgramEventIsNot) {
  RunManager runs(*storage_, {});
  RecordingDriver driver;
  runs.set_driver(&driver);
  const auto id = runs.begin_run("test.pose", "{}", std::nullopt);
  ASSERT_TRUE(runs.apply(RunEvent::kConnected).accepted);
  // Another connection holds the write lock: every write fails (after the 5 s busy timeout), as
  // on a disk without any space left.
  sqlite3* other = nullptr;
  ASSERT_EQ(sqlite3_open((dir_ / "db").c_str(), &other), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(other, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr), SQLITE_OK);
  EXPECT_THROW(runs.apply(RunEvent::kArrived), StorageError);
  EXPECT_EQ(runs.current()->state, RunState::kMoving) << "a program event that is not stored";
  const std::size_t driven = driver.seen.size();
  const RunTransition t = runs.apply(RunEvent::kPause, "storage full");
  EXPECT_TRUE(t.accepted);
  EXPECT_EQ(runs.current()->state, RunState::kPaused) << "the pause must stop the run anyway";
  EXPECT_NE(t.reason.find("storage full (not stored: "), std::string::npos) << t.reason;
  ASSERT_EQ(driver.seen.size(), driven + 1);
  EXPECT_EQ(driver.seen.back().second.to, RunState::kPaused);
  ASSERT_EQ(sqlite3_exec(other, "ROLLBACK", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(other);
  // Stored again from here on; the pause is missing from the stored history.
  ASSERT_TRUE(runs.apply(RunEvent::kAbort, "over").accepted);
  const auto history = storage_->run_transitions(id);
  ASSERT_FALSE(history.empty());
  EXPECT_EQ(history.back().event, "abort");
  EXPECT_EQ(history.back().from, "paused");
  for (const auto& h : history) EXPECT_NE(h.event, "pause");
  EXPECT_EQ(storage_->get_run(id)->state, "aborted");
}

}  // namespace

#include "cellbench/daemon/run_manager.hpp"

#include <gtest/gtest.h>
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

}  // namespace

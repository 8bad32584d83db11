#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "cellbench/daemon/storage_error.hpp"
#include "cellbench/daemon/storage_types.hpp"

namespace spdlog {
class logger;
}

namespace cellbench::daemon {

struct StorageOptions {
  std::filesystem::path db_path;
  std::chrono::milliseconds batch_interval{200};  ///< samples wait at most this long
  std::size_t queue_capacity = 65536;             ///< samples; beyond it they are refused
  std::size_t max_batch = 10000;                  ///< a full batch is committed at once
  /// Cap on the database file (0: none; `daemon.max_db_mb`): sample batches that would grow it
  /// beyond fail like on a full disk. Run and calibration records may use a reserve beyond it
  /// (kControlReserveBytes), so that a run stopped by the cap is recorded as stopped.
  std::uint64_t max_db_bytes = 0;
  /// A batch that cannot be committed is held and tried again this often.
  std::chrono::milliseconds retry_interval{1000};
  std::shared_ptr<spdlog::logger> logger;  ///< optional
  /// Called on the writer thread after each sample batch commit (tests, progress reporting).
  std::function<void(const CommitInfo&)> on_commit;
};

/// The daemon's SQLite database (WAL, synchronous=FULL) with its own writer thread.
///
/// Samples (robot, tracker, attained poses) go through a bounded queue and are committed in one
/// transaction per batch at least every batch_interval; a full queue refuses samples and counts
/// them (never blocks the caller). Run and calibration records are written synchronously through
/// the same thread, after every sample queued before them. Reads use a second connection.
/// Opening migrates the schema (PRAGMA user_version) and marks runs left active as `interrupted`.
///
/// A batch whose commit fails (disk full, the max_db_bytes cap, an I/O error) is not dropped: it
/// stays at the head of the queue and is tried again every retry_interval; meanwhile fault()
/// says why, stats() counts it (`write_errors`, `held`, state "full" or "error"), and new samples
/// queue behind it up to queue_capacity (beyond: refused and counted as overflow). Synchronous
/// writes are not held back by it (they run, and may throw StorageError themselves). What is still
/// held when the storage closes is counted as `lost` and logged.
class Storage {
 public:
  /// Room the run and calibration records may take beyond max_db_bytes.
  static constexpr std::uint64_t kControlReserveBytes = 1U << 20U;

  /// Opens (creating) the database; throws StorageError.
  explicit Storage(StorageOptions options);
  /// Commits what is queued, then joins the writer thread.
  ~Storage();
  Storage(const Storage&) = delete;
  Storage& operator=(const Storage&) = delete;

  /// The schema version this build writes.
  static int schema_version();
  /// The SQL of migration `version` (1-based), for tests that build old databases.
  static std::string_view migration_sql(int version);

  /// Runs found active at open and marked `interrupted`.
  [[nodiscard]] const std::vector<std::int64_t>& interrupted_runs() const;

  // --- queued, never blocking; false (and counted) when the queue is full
  bool enqueue(const RobotSample& sample);
  bool enqueue(const TrackerSample& sample);
  bool enqueue(const AttainedPose& pose);
  /// Blocks until everything queued before the call is committed.
  void flush();

  // --- synchronous writes (through the writer thread); throw StorageError
  std::int64_t save_config_snapshot(const std::string& source, const std::string& config_json);
  std::int64_t create_run(const std::string& kind, const std::string& params_json,
                          std::optional<std::int64_t> config_id, const std::string& state);
  void record_transition(std::int64_t run_id, const std::string& from, const std::string& to,
                         const std::string& event, const std::string& note, bool ended);
  std::int64_t save_calibration(std::optional<std::int64_t> run_id, const std::string& kind,
                                const std::string& result_json);
  void set_run_calibration(std::int64_t run_id, std::int64_t calibration_id);
  void save_result(std::int64_t run_id, const std::string& name, const std::string& value_json);

  // --- reads (any thread)
  std::vector<RunRecord> list_runs(std::size_t limit, std::size_t offset) const;
  std::optional<RunRecord> get_run(std::int64_t id) const;
  std::vector<RunTransitionRecord> run_transitions(std::int64_t run_id) const;
  std::optional<CalibrationRecord> get_calibration(std::int64_t id) const;
  /// The newest stored calibration (highest id), of any kind.
  std::optional<CalibrationRecord> latest_calibration() const;
  std::optional<ConfigSnapshotRecord> get_config_snapshot(std::int64_t id) const;
  std::vector<ResultRecord> results(std::int64_t run_id) const;
  std::int64_t count_robot_samples(std::int64_t run_id) const;
  std::int64_t count_tracker_samples(std::int64_t run_id) const;
  std::int64_t count_attained_poses(std::int64_t run_id) const;
  /// Samples and attained poses of a run in time order (t_host_us, then insertion order).
  std::vector<RobotSample> robot_samples(std::int64_t run_id) const;
  std::vector<TrackerSample> tracker_samples(std::int64_t run_id) const;
  std::vector<AttainedPose> attained_poses(std::int64_t run_id) const;
  /// The same, one row at a time without holding them all (exports of long runs). Other reads
  /// wait while a visit runs.
  void visit_robot_samples(std::int64_t run_id,
                           const std::function<void(const RobotSample&)>& visit) const;
  void visit_tracker_samples(std::int64_t run_id,
                             const std::function<void(const TrackerSample&)>& visit) const;

  [[nodiscard]] StorageStats stats() const;
  /// Why sample batches cannot be committed at the moment (nullopt: they can). Cheap; any thread.
  [[nodiscard]] std::optional<std::string> fault() const;
  /// Fault injection (`sim.fault storage full`): for `duration` the database may not grow for
  /// sample batches (as if the disk were full at its current size); then the limit is lifted and
  /// the held batches are committed. Blocks until the writer thread has taken it.
  void simulate_full(std::chrono::milliseconds duration);

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cellbench::daemon

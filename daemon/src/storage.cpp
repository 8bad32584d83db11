#include "cellbench/daemon/storage.hpp"

#include <spdlog/spdlog.h>
#include <sqlite3.h>
#include <sys/resource.h>
#include <sys/statvfs.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <condition_variable>
#include <deque>
#include <future>
#include <mutex>
#include <thread>
#include <utility>
#include <variant>

namespace cellbench::daemon {
namespace {

// Migrations are applied in order, each in its own transaction, and never edited once released:
// a new schema change is a new entry.
constexpr std::array<std::string_view, 3> kMigrations{
    // 1: the core tables.
    R"sql(
CREATE TABLE config_snapshots(
  id INTEGER PRIMARY KEY, created_at_us INTEGER NOT NULL, source TEXT NOT NULL,
  config_json TEXT NOT NULL);
CREATE TABLE calibrations(
  id INTEGER PRIMARY KEY, run_id INTEGER, kind TEXT NOT NULL, created_at_us INTEGER NOT NULL,
  result_json TEXT NOT NULL);
CREATE TABLE runs(
  id INTEGER PRIMARY KEY, kind TEXT NOT NULL, params_json TEXT NOT NULL DEFAULT '{}',
  state TEXT NOT NULL, created_at_us INTEGER NOT NULL, updated_at_us INTEGER NOT NULL,
  ended_at_us INTEGER, config_id INTEGER REFERENCES config_snapshots(id),
  calibration_id INTEGER REFERENCES calibrations(id), note TEXT NOT NULL DEFAULT '');
CREATE TABLE robot_samples(
  run_id INTEGER NOT NULL, t_host_us INTEGER NOT NULL, ipoc INTEGER NOT NULL,
  x_mm REAL, y_mm REAL, z_mm REAL, a_deg REAL, b_deg REAL, c_deg REAL,
  a1_deg REAL, a2_deg REAL, a3_deg REAL, a4_deg REAL, a5_deg REAL, a6_deg REAL);
CREATE TABLE tracker_samples(
  run_id INTEGER NOT NULL, t_host_us INTEGER NOT NULL, t_device_us INTEGER NOT NULL,
  frame INTEGER NOT NULL, port_handle INTEGER NOT NULL, visible INTEGER NOT NULL,
  x_mm REAL, y_mm REAL, z_mm REAL, qw REAL, qx REAL, qy REAL, qz REAL, rms_mm REAL,
  status INTEGER NOT NULL);
CREATE TABLE attained_poses(
  run_id INTEGER NOT NULL, test TEXT NOT NULL, pose_index INTEGER NOT NULL,
  cycle INTEGER NOT NULL, t_host_us INTEGER NOT NULL,
  cmd_x_mm REAL, cmd_y_mm REAL, cmd_z_mm REAL, cmd_a_deg REAL, cmd_b_deg REAL, cmd_c_deg REAL,
  att_x_mm REAL, att_y_mm REAL, att_z_mm REAL, att_a_deg REAL, att_b_deg REAL, att_c_deg REAL);
CREATE TABLE results(
  run_id INTEGER NOT NULL REFERENCES runs(id), name TEXT NOT NULL, value_json TEXT NOT NULL,
  created_at_us INTEGER NOT NULL, PRIMARY KEY(run_id, name));
)sql",
    // 2: the state history of runs, and indexes for per-run reads.
    R"sql(
CREATE TABLE run_transitions(
  id INTEGER PRIMARY KEY, run_id INTEGER NOT NULL REFERENCES runs(id), t_us INTEGER NOT NULL,
  from_state TEXT NOT NULL, to_state TEXT NOT NULL, event TEXT NOT NULL,
  note TEXT NOT NULL DEFAULT '');
CREATE INDEX robot_samples_run ON robot_samples(run_id, t_host_us);
CREATE INDEX tracker_samples_run ON tracker_samples(run_id, t_host_us);
CREATE INDEX attained_poses_run ON attained_poses(run_id, pose_index, cycle);
CREATE INDEX run_transitions_run ON run_transitions(run_id, id);
)sql",
    // 3: the pose name and approach direction of an attained pose (for the exported pose data).
    R"sql(
ALTER TABLE attained_poses ADD COLUMN label TEXT NOT NULL DEFAULT '';
ALTER TABLE attained_poses ADD COLUMN direction TEXT NOT NULL DEFAULT '';
)sql",
};

std::int64_t wall_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

/// Free space above which a full database is blamed on daemon.max_db_mb, not on the disk.
constexpr std::uint64_t kDiskRoomBytes = 64ULL << 20U;
/// A database file this close to RLIMIT_FSIZE is taken to have hit it.
constexpr std::uint64_t kFileLimitMarginBytes = 4ULL << 20U;

std::uint64_t size_or_0(const std::filesystem::path& p) {
  std::error_code ec;
  const auto n = std::filesystem::file_size(p, ec);
  return ec ? 0 : static_cast<std::uint64_t>(n);
}

/// The file size limit (RLIMIT_FSIZE) when the database or its WAL is at it, else 0.
std::uint64_t file_limit_reached(const std::filesystem::path& db_path) {
  rlimit lim{};
  if (::getrlimit(RLIMIT_FSIZE, &lim) != 0 || lim.rlim_cur == RLIM_INFINITY) return 0;
  const auto limit = static_cast<std::uint64_t>(lim.rlim_cur);
  const std::uint64_t largest =
      std::max(size_or_0(db_path), size_or_0(std::filesystem::path(db_path.string() + "-wal")));
  return largest + kFileLimitMarginBytes >= limit ? limit : 0;
}

/// Little free space on the file system of `db_path`.
bool disk_nearly_full(const std::filesystem::path& db_path) {
  struct statvfs fs {};
  const auto dir = db_path.has_parent_path() ? db_path.parent_path() : std::filesystem::path(".");
  return ::statvfs(dir.c_str(), &fs) == 0 &&
         static_cast<std::uint64_t>(fs.f_bavail) * fs.f_frsize <= kDiskRoomBytes;
}

/// A StorageError for result code `rc` of `db`; full() for lack of space: SQLITE_FULL, or an I/O
/// error with the errno of a full disk, a quota or RLIMIT_FSIZE, or (SQLite does not always keep
/// the errno) with the file system nearly full or a database file at RLIMIT_FSIZE.
StorageError sqlite_error(sqlite3* db, int rc, const std::string& what) {
  const int primary = rc & 0xff;
  const int err = db != nullptr ? sqlite3_system_errno(db) : 0;
  bool full = primary == SQLITE_FULL ||
              (primary == SQLITE_IOERR && (err == ENOSPC || err == EDQUOT || err == EFBIG));
  if (!full && primary == SQLITE_IOERR && db != nullptr) {
    const char* file = sqlite3_db_filename(db, "main");
    if (file != nullptr && file[0] != 0) {
      full = disk_nearly_full(file) || file_limit_reached(file) > 0;
    }
  }
  return StorageError("storage: " + what, full);
}

/// RAII sqlite3 connection.
class Db {
 public:
  Db(const std::filesystem::path& path, int flags) {
    if (sqlite3_open_v2(path.c_str(), &db_, flags | SQLITE_OPEN_NOMUTEX, nullptr) != SQLITE_OK) {
      std::string msg = db_ != nullptr ? sqlite3_errmsg(db_) : "out of memory";
      sqlite3_close(db_);
      db_ = nullptr;
      throw StorageError("storage: cannot open " + path.string() + ": " + msg);
    }
    sqlite3_busy_timeout(db_, 5000);
  }
  Db(const Db&) = delete;
  Db& operator=(const Db&) = delete;
  ~Db() { sqlite3_close(db_); }
  [[nodiscard]] sqlite3* get() const { return db_; }

  void exec(std::string_view sql) const {
    char* err = nullptr;
    const std::string text(sql);
    const int rc = sqlite3_exec(db_, text.c_str(), nullptr, nullptr, &err);
    if (rc != SQLITE_OK) {
      std::string msg = err != nullptr ? err : sqlite3_errmsg(db_);
      sqlite3_free(err);
      throw sqlite_error(db_, rc, msg);
    }
  }

 private:
  sqlite3* db_ = nullptr;
};

/// RAII prepared statement with 1-based binds and 0-based columns.
class Stmt {
 public:
  Stmt(const Db& db, std::string_view sql) : db_(db.get()) {
    if (sqlite3_prepare_v3(db_, sql.data(), static_cast<int>(sql.size()), SQLITE_PREPARE_PERSISTENT,
                           &stmt_, nullptr) != SQLITE_OK) {
      throw StorageError(std::string("storage: prepare: ") + sqlite3_errmsg(db_));
    }
  }
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;
  ~Stmt() { sqlite3_finalize(stmt_); }

  Stmt& bind(int i, std::int64_t v) {
    sqlite3_bind_int64(stmt_, i, v);
    return *this;
  }
  Stmt& bind(int i, double v) {
    sqlite3_bind_double(stmt_, i, v);
    return *this;
  }
  Stmt& bind(int i, const std::string& v) {
    sqlite3_bind_text(stmt_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
    return *this;
  }
  Stmt& bind(int i, std::optional<std::int64_t> v) {
    if (v) return bind(i, *v);
    sqlite3_bind_null(stmt_, i);
    return *this;
  }
  /// Steps once; true if a row is available.
  bool step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw sqlite_error(db_, rc, sqlite3_errmsg(db_));
  }
  void run() {
    step();
    reset();
  }
  void reset() {
    sqlite3_reset(stmt_);
    sqlite3_clear_bindings(stmt_);
  }
  std::int64_t i64(int col) { return sqlite3_column_int64(stmt_, col); }
  double f64(int col) { return sqlite3_column_double(stmt_, col); }
  std::optional<std::int64_t> opt_i64(int col) {
    if (sqlite3_column_type(stmt_, col) == SQLITE_NULL) return std::nullopt;
    return i64(col);
  }
  std::string text(int col) {
    const auto* p = sqlite3_column_text(stmt_, col);
    return p != nullptr ? std::string(reinterpret_cast<const char*>(p)) : std::string();
  }

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
};

int user_version(const Db& db) {
  Stmt s(db, "PRAGMA user_version");
  return s.step() ? static_cast<int>(s.i64(0)) : 0;
}

void migrate(const Db& db) {
  const int current = user_version(db);
  const int latest = static_cast<int>(kMigrations.size());
  if (current > latest) {
    throw StorageError("storage: database schema version " + std::to_string(current) +
                       " is newer than this cellbenchd supports (" + std::to_string(latest) + ")");
  }
  for (int v = current + 1; v <= latest; ++v) {
    db.exec("BEGIN IMMEDIATE");
    try {
      db.exec(kMigrations[static_cast<std::size_t>(v - 1)]);
      db.exec("PRAGMA user_version = " + std::to_string(v));
      db.exec("COMMIT");
    } catch (const StorageError& e) {
      db.exec("ROLLBACK");
      throw StorageError("storage: migration to schema version " + std::to_string(v) +
                         " failed: " + e.what());
    }
  }
}

constexpr const char* kRunColumns =
    "id, kind, state, params_json, created_at_us, updated_at_us, ended_at_us, config_id, "
    "calibration_id, note";

RunRecord read_run(Stmt& s) {
  RunRecord r;
  r.id = s.i64(0);
  r.kind = s.text(1);
  r.state = s.text(2);
  r.params_json = s.text(3);
  r.created_at_us = s.i64(4);
  r.updated_at_us = s.i64(5);
  r.ended_at_us = s.opt_i64(6);
  r.config_id = s.opt_i64(7);
  r.calibration_id = s.opt_i64(8);
  r.note = s.text(9);
  return r;
}

using Sample = std::variant<RobotSample, TrackerSample, AttainedPose>;

}  // namespace

class Storage::Impl {
 public:
  explicit Impl(StorageOptions options) : options_(std::move(options)) {
    if (options_.db_path.has_parent_path()) {
      std::error_code ec;
      std::filesystem::create_directories(options_.db_path.parent_path(), ec);
      if (ec) {
        throw StorageError("storage: cannot create " + options_.db_path.parent_path().string() +
                           ": " + ec.message());
      }
    }
    writer_db_ = std::make_unique<Db>(options_.db_path, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
    {
      Stmt wal(*writer_db_, "PRAGMA journal_mode=WAL");
      if (!wal.step() || wal.text(0) != "wal") {
        throw StorageError("storage: cannot switch " + options_.db_path.string() + " to WAL mode");
      }
    }
    // FULL: a committed batch survives power loss, not just a killed process (one fsync per
    // batch, i.e. about 5 a second).
    writer_db_->exec("PRAGMA synchronous=FULL");
    writer_db_->exec("PRAGMA foreign_keys=ON");
    migrate(*writer_db_);
    mark_interrupted();
    init_limits();
    reader_db_ = std::make_unique<Db>(options_.db_path, SQLITE_OPEN_READONLY);
    prepare_inserts();
    stats_.max_db_bytes = options_.max_db_bytes;
    thread_ = std::thread([this] { writer_loop(); });
  }

  ~Impl() {
    {
      std::lock_guard lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }

  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  bool enqueue(Sample s) {
    {
      std::lock_guard lock(mutex_);
      if (samples_.size() >= options_.queue_capacity) {
        ++stats_.overflow;
        return false;
      }
      samples_.push_back(std::move(s));
      ++enqueued_total_;
      if (samples_.size() < options_.max_batch) return true;
    }
    cv_.notify_one();
    return true;
  }

  /// Runs `f` on the writer thread in a transaction, after the samples queued before it.
  template <typename T>
  T call(std::function<T(const Db&)> f) {
    // A write that fails for lack of space says which limit it hit (file size limit, cap, disk),
    // as the sample batches do: callers (the run's transitions) report it.
    std::packaged_task<T(const Db&)> task([this, f = std::move(f)](const Db& db) -> T {
      try {
        return f(db);
      } catch (const StorageError& e) {
        if (!e.full()) throw;
        throw StorageError(describe_failure(e), true);
      }
    });
    auto future = task.get_future();
    {
      std::lock_guard lock(mutex_);
      if (stop_) throw StorageError("storage: closed");
      tasks_.push_back({[&task](const Db& db) { task(db); }, enqueued_total_});
    }
    cv_.notify_one();
    return future.get();
  }

  template <typename F>
  auto read(F&& f) const {
    std::lock_guard lock(reader_mutex_);
    return f(*reader_db_);
  }

  StorageStats stats() const {
    std::lock_guard lock(mutex_);
    StorageStats s = stats_;
    s.queued = samples_.size() + in_flight_;
    return s;
  }

  std::optional<std::string> fault() const {
    if (!failing_.load(std::memory_order_acquire)) return std::nullopt;
    std::lock_guard lock(mutex_);
    return fault_;
  }

  void simulate_full(std::chrono::milliseconds duration) {
    call<int>([this, duration](const Db& db) {
      sim_full_pages_ = page_count(db);
      sim_full_until_ = std::chrono::steady_clock::now() + duration;
      if (options_.logger) {
        options_.logger->warn("storage: simulating a full disk at {} pages for {} ms",
                              sim_full_pages_, duration.count());
      }
      return 0;
    });
  }

  std::vector<std::int64_t> interrupted;

 private:
  void mark_interrupted() {
    const Db& db = *writer_db_;
    std::vector<std::pair<std::int64_t, std::string>> active;
    {
      Stmt s(db,
             "SELECT id, state FROM runs WHERE state NOT IN "
             "('done', 'aborted', 'failed', 'interrupted') ORDER BY id");
      while (s.step()) active.emplace_back(s.i64(0), s.text(1));
    }
    if (active.empty()) return;
    const std::int64_t now = wall_us();
    db.exec("BEGIN IMMEDIATE");
    {
      Stmt upd(db,
               "UPDATE runs SET state='interrupted', updated_at_us=?1, ended_at_us=?1, "
               "note='the daemon stopped while the run was active' WHERE id=?2");
      Stmt hist(db,
                "INSERT INTO run_transitions(run_id, t_us, from_state, to_state, event, note) "
                "VALUES(?1, ?2, ?3, 'interrupted', 'restart', 'found active at start')");
      for (const auto& [id, state] : active) {
        upd.bind(1, now).bind(2, id).run();
        hist.bind(1, id).bind(2, now).bind(3, state).run();
        interrupted.push_back(id);
      }
    }
    db.exec("COMMIT");
  }

  void prepare_inserts() {
    insert_robot_ = std::make_unique<Stmt>(
        *writer_db_,
        "INSERT INTO robot_samples VALUES(?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, "
        "?14, ?15)");
    insert_tracker_ = std::make_unique<Stmt>(*writer_db_,
                                             "INSERT INTO tracker_samples VALUES(?1, ?2, ?3, ?4, "
                                             "?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, "
                                             "?14, ?15)");
    insert_pose_ = std::make_unique<Stmt>(
        *writer_db_,
        "INSERT INTO attained_poses(run_id, test, pose_index, cycle, t_host_us, cmd_x_mm, "
        "cmd_y_mm, "
        "cmd_z_mm, cmd_a_deg, cmd_b_deg, cmd_c_deg, att_x_mm, att_y_mm, att_z_mm, att_a_deg, "
        "att_b_deg, att_c_deg, label, direction) VALUES(?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, "
        "?11, ?12, ?13, ?14, ?15, ?16, ?17, ?18, ?19)");
  }

  void insert(const RobotSample& s) {
    Stmt& st = *insert_robot_;
    st.bind(1, s.run_id).bind(2, s.t_host_us).bind(3, static_cast<std::int64_t>(s.ipoc));
    for (int i = 0; i < 6; ++i) st.bind(4 + i, s.pose_robot[static_cast<std::size_t>(i)]);
    for (int i = 0; i < 6; ++i) st.bind(10 + i, s.joints_deg[static_cast<std::size_t>(i)]);
    st.run();
  }
  void insert(const TrackerSample& s) {
    Stmt& st = *insert_tracker_;
    st.bind(1, s.run_id).bind(2, s.t_host_us).bind(3, s.t_device_us);
    st.bind(4, static_cast<std::int64_t>(s.frame))
        .bind(5, static_cast<std::int64_t>(s.port_handle));
    st.bind(6, static_cast<std::int64_t>(s.visible ? 1 : 0));
    for (int i = 0; i < 3; ++i) st.bind(7 + i, s.p_tracker_mm[static_cast<std::size_t>(i)]);
    for (int i = 0; i < 4; ++i) st.bind(10 + i, s.q_tracker_tool[static_cast<std::size_t>(i)]);
    st.bind(14, s.rms_error_mm).bind(15, static_cast<std::int64_t>(s.status));
    st.run();
  }
  void insert(const AttainedPose& p) {
    Stmt& st = *insert_pose_;
    st.bind(1, p.run_id).bind(2, p.test).bind(3, static_cast<std::int64_t>(p.pose_index));
    st.bind(4, static_cast<std::int64_t>(p.cycle)).bind(5, p.t_host_us);
    for (int i = 0; i < 6; ++i) st.bind(6 + i, p.commanded[static_cast<std::size_t>(i)]);
    for (int i = 0; i < 6; ++i) st.bind(12 + i, p.attained[static_cast<std::size_t>(i)]);
    st.bind(18, p.label).bind(19, p.direction);
    st.run();
  }

  static std::uint64_t pragma_u64(const Db& db, const std::string& sql) {
    Stmt s(db, sql);
    return s.step() ? static_cast<std::uint64_t>(s.i64(0)) : 0;
  }
  static std::uint64_t page_count(const Db& db) { return pragma_u64(db, "PRAGMA page_count"); }

  void init_limits() {
    const Db& db = *writer_db_;
    default_max_pages_ = pragma_u64(db, "PRAGMA max_page_count");
    current_max_pages_ = default_max_pages_;
    const std::uint64_t page = std::max<std::uint64_t>(1, pragma_u64(db, "PRAGMA page_size"));
    reserve_pages_ = (Storage::kControlReserveBytes + page - 1) / page;
    if (options_.max_db_bytes > 0) {
      cap_pages_ = std::max<std::uint64_t>(1, options_.max_db_bytes / page);
      const std::uint64_t now_pages = page_count(db);
      if (now_pages >= cap_pages_ && options_.logger) {
        options_.logger->warn(
            "storage: {} is already {} bytes, at or beyond its cap of {} bytes: no samples can be "
            "stored until the cap is raised",
            options_.db_path.string(), now_pages * page, options_.max_db_bytes);
      }
    }
  }

  [[nodiscard]] bool sim_full_active() const {
    return sim_full_pages_ > 0 && std::chrono::steady_clock::now() < sim_full_until_;
  }

  /// PRAGMA max_page_count for a sample batch (`samples`) or a synchronous record (the cap plus
  /// the reserve). Per connection; only the writer connection writes.
  void apply_limit(bool samples) {
    std::uint64_t limit = cap_pages_;
    if (sim_full_active()) limit = limit > 0 ? std::min(limit, sim_full_pages_) : sim_full_pages_;
    if (limit > 0 && !samples) limit += reserve_pages_;
    const std::uint64_t want = limit > 0 ? limit : default_max_pages_;
    if (want == current_max_pages_) return;
    (void)pragma_u64(*writer_db_, "PRAGMA max_page_count=" + std::to_string(want));
    current_max_pages_ = want;
  }

  /// Why the batch could not be stored, for fault() and the logs.
  std::string describe_failure(const StorageError& e) const {
    if (!e.full()) return std::string("cannot write the database: ") + e.what();
    if (sim_full_active()) return "the disk is full (simulated: sim.fault storage full)";
    if (const std::uint64_t limit = file_limit_reached(options_.db_path); limit > 0) {
      return "a database file reached the file size limit (RLIMIT_FSIZE " + std::to_string(limit) +
             " bytes): " + e.what();
    }
    // SQLITE_FULL does not say whether the cap or the disk was hit: the cap, unless the file
    // system is nearly full too.
    if (cap_pages_ > 0 && !disk_nearly_full(options_.db_path)) {
      return "the database is full: it reached its cap daemon.max_db_mb = " +
             std::to_string(options_.max_db_bytes >> 20U);
    }
    return std::string("the disk is full (") + e.what() + ")";
  }

  /// Commits `batch` in one transaction; false (nothing of it stored, the error counted) if not.
  bool commit_batch(const std::deque<Sample>& batch) {
    const Db& db = *writer_db_;
    try {
      apply_limit(true);
      db.exec("BEGIN IMMEDIATE");
      for (const auto& s : batch) std::visit([this](const auto& v) { insert(v); }, s);
      db.exec("COMMIT");
    } catch (const StorageError& e) {
      try {
        db.exec("ROLLBACK");
      } catch (const StorageError&) {
        // SQLite may already have rolled back (SQLITE_FULL does)
      }
      insert_robot_->reset();
      insert_tracker_->reset();
      insert_pose_->reset();
      const std::string why = describe_failure(e);
      std::uint64_t attempt = 0;
      {
        std::lock_guard lock(mutex_);
        ++stats_.write_errors;
        stats_.last_error = e.what();
        stats_.state = e.full() ? "full" : "error";
        fault_ = why;
        attempt = ++failed_attempts_;
      }
      failing_.store(true, std::memory_order_release);
      if (options_.logger && (attempt == 1 || attempt % 60 == 0)) {
        options_.logger->error(
            "storage: a batch of {} samples cannot be committed: {}; it is held and tried again "
            "every {} ms (attempt {})",
            batch.size(), why, options_.retry_interval.count(), attempt);
      }
      return false;
    }
    CommitInfo info;
    std::uint64_t recovered_after = 0;
    {
      std::lock_guard lock(mutex_);
      ++stats_.committed_batches;
      stats_.committed_samples += batch.size();
      in_flight_ = 0;
      stats_.held = 0;
      stats_.state = "ok";
      info = {stats_.committed_batches, batch.size(), stats_.committed_samples};
      recovered_after = failed_attempts_;
      failed_attempts_ = 0;
      fault_.clear();
    }
    if (recovered_after > 0) {
      failing_.store(false, std::memory_order_release);
      if (options_.logger) {
        options_.logger->warn(
            "storage: writes succeed again after {} failed attempts; the held samples are stored",
            recovered_after);
      }
    }
    if (options_.on_commit) options_.on_commit(info);
    return true;
  }

  void writer_loop() {
    for (;;) {
      std::deque<Sample> batch;
      std::deque<Task> tasks;
      bool stopping = false;
      {
        std::unique_lock lock(mutex_);
        // While batches fail, retry at the retry interval (a full queue does not make it sooner);
        // a synchronous record is taken at once either way.
        const bool failing = failing_.load(std::memory_order_relaxed);
        cv_.wait_for(lock, failing ? options_.retry_interval : options_.batch_interval, [&] {
          return stop_ || !tasks_.empty() || (!failing && samples_.size() >= options_.max_batch);
        });
        stopping = stop_;
        if (samples_.size() <= options_.max_batch) {
          batch.swap(samples_);
        } else {
          const auto end = samples_.begin() + static_cast<std::ptrdiff_t>(options_.max_batch);
          batch.assign(std::make_move_iterator(samples_.begin()), std::make_move_iterator(end));
          samples_.erase(samples_.begin(), end);
        }
        taken_total_ += batch.size();
        in_flight_ = batch.size();
        // A task runs after the samples queued before it (and only those: a busy producer cannot
        // starve it). While batches fail it runs at once: it must not wait for space.
        const bool failing_now = failing_.load(std::memory_order_relaxed);
        while (!tasks_.empty() && (failing_now || tasks_.front().samples_before <= taken_total_)) {
          tasks.push_back(std::move(tasks_.front()));
          tasks_.pop_front();
        }
      }
      if (!batch.empty() && !commit_batch(batch)) hold_or_drop(std::move(batch), stopping);
      for (auto& t : tasks) {
        try {
          apply_limit(false);
        } catch (const StorageError&) {
          // the task itself reports the state of the database
        }
        t.run(*writer_db_);
      }
      if (stopping) {
        std::lock_guard lock(mutex_);
        if (samples_.empty() && tasks_.empty()) break;
      }
    }
  }

  /// A batch that could not be committed goes back to the head of the queue; when the storage is
  /// closing there is no later attempt: everything still queued is dropped and counted as lost.
  void hold_or_drop(std::deque<Sample> batch, bool stopping) {
    std::lock_guard lock(mutex_);
    in_flight_ = 0;
    if (stopping) {
      const std::size_t n = batch.size() + samples_.size();
      stats_.lost += n;
      stats_.held = 0;
      samples_.clear();
      if (options_.logger) {
        options_.logger->error("storage: closing with {} samples that could not be stored: {}", n,
                               fault_);
      }
      return;
    }
    taken_total_ -= batch.size();
    stats_.held = batch.size();
    samples_.insert(samples_.begin(), std::make_move_iterator(batch.begin()),
                    std::make_move_iterator(batch.end()));
  }

  StorageOptions options_;
  std::unique_ptr<Db> writer_db_;
  std::unique_ptr<Db> reader_db_;
  std::unique_ptr<Stmt> insert_robot_;
  std::unique_ptr<Stmt> insert_tracker_;
  std::unique_ptr<Stmt> insert_pose_;

  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Sample> samples_;
  struct Task {
    std::function<void(const Db&)> run;
    std::uint64_t samples_before = 0;  ///< enqueued_total_ when the task was queued
  };
  std::deque<Task> tasks_;
  std::uint64_t enqueued_total_ = 0;
  std::uint64_t taken_total_ = 0;
  std::size_t in_flight_ = 0;  ///< samples the writer has taken and not yet committed or held
  StorageStats stats_;
  bool stop_ = false;
  std::string fault_;                  ///< guarded by mutex_
  std::uint64_t failed_attempts_ = 0;  ///< in a row; guarded by mutex_
  std::atomic<bool> failing_{false};

  // Writer thread only.
  std::uint64_t default_max_pages_ = 0;
  std::uint64_t current_max_pages_ = 0;
  std::uint64_t cap_pages_ = 0;  ///< 0: no cap
  std::uint64_t reserve_pages_ = 0;
  std::uint64_t sim_full_pages_ = 0;
  std::chrono::steady_clock::time_point sim_full_until_{};

  mutable std::mutex reader_mutex_;
  std::thread thread_;
};

namespace {

/// Runs `body` in a transaction on `db`, rolling back on error.
template <typename F>
auto in_transaction(const Db& db, F&& body) {
  db.exec("BEGIN IMMEDIATE");
  try {
    if constexpr (std::is_void_v<decltype(body())>) {
      body();
      db.exec("COMMIT");
    } else {
      auto r = body();
      db.exec("COMMIT");
      return r;
    }
  } catch (...) {
    // SQLite rolls back by itself on some errors (SQLITE_FULL, SQLITE_IOERR); a ROLLBACK then
    // fails with "no transaction is active" and would hide the error that matters.
    if (sqlite3_get_autocommit(db.get()) == 0) {
      try {
        db.exec("ROLLBACK");
      } catch (const StorageError&) {
      }
    }
    throw;
  }
}

}  // namespace

Storage::Storage(StorageOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {}
Storage::~Storage() = default;

int Storage::schema_version() { return static_cast<int>(kMigrations.size()); }

std::string_view Storage::migration_sql(int version) {
  if (version < 1 || version > schema_version()) throw StorageError("storage: no such migration");
  return kMigrations[static_cast<std::size_t>(version - 1)];
}

const std::vector<std::int64_t>& Storage::interrupted_runs() const { return impl_->interrupted; }

bool Storage::enqueue(const RobotSample& sample) { return impl_->enqueue(sample); }
bool Storage::enqueue(const TrackerSample& sample) { return impl_->enqueue(sample); }
bool Storage::enqueue(const AttainedPose& pose) { return impl_->enqueue(pose); }

void Storage::flush() {
  impl_->call<int>([](const Db&) { return 0; });
}

std::int64_t Storage::save_config_snapshot(const std::string& source,
                                           const std::string& config_json) {
  return impl_->call<std::int64_t>([&](const Db& db) {
    Stmt s(db,
           "INSERT INTO config_snapshots(created_at_us, source, config_json) VALUES(?1, ?2, ?3)");
    s.bind(1, wall_us()).bind(2, source).bind(3, config_json).run();
    return sqlite3_last_insert_rowid(db.get());
  });
}

std::int64_t Storage::create_run(const std::string& kind, const std::string& params_json,
                                 std::optional<std::int64_t> config_id, const std::string& state) {
  return impl_->call<std::int64_t>([&](const Db& db) {
    return in_transaction(db, [&] {
      const std::int64_t now = wall_us();
      Stmt s(db,
             "INSERT INTO runs(kind, params_json, state, created_at_us, updated_at_us, config_id) "
             "VALUES(?1, ?2, ?3, ?4, ?4, ?5)");
      s.bind(1, kind).bind(2, params_json).bind(3, state).bind(4, now).bind(5, config_id).run();
      const std::int64_t id = sqlite3_last_insert_rowid(db.get());
      Stmt h(db,
             "INSERT INTO run_transitions(run_id, t_us, from_state, to_state, event, note) "
             "VALUES(?1, ?2, '', ?3, 'create', '')");
      h.bind(1, id).bind(2, now).bind(3, state).run();
      return id;
    });
  });
}

void Storage::record_transition(std::int64_t run_id, const std::string& from, const std::string& to,
                                const std::string& event, const std::string& note, bool ended) {
  impl_->call<int>([&](const Db& db) {
    in_transaction(db, [&] {
      const std::int64_t now = wall_us();
      Stmt u(db,
             ended
                 ? "UPDATE runs SET state=?1, updated_at_us=?2, ended_at_us=?2, note=?3 WHERE id=?4"
                 : "UPDATE runs SET state=?1, updated_at_us=?2, note=?3 WHERE id=?4");
      u.bind(1, to).bind(2, now).bind(3, note).bind(4, run_id).run();
      if (sqlite3_changes(db.get()) != 1) {
        throw StorageError("storage: no run " + std::to_string(run_id));
      }
      Stmt h(db,
             "INSERT INTO run_transitions(run_id, t_us, from_state, to_state, event, note) "
             "VALUES(?1, ?2, ?3, ?4, ?5, ?6)");
      h.bind(1, run_id).bind(2, now).bind(3, from).bind(4, to).bind(5, event).bind(6, note).run();
    });
    return 0;
  });
}

std::int64_t Storage::save_calibration(std::optional<std::int64_t> run_id, const std::string& kind,
                                       const std::string& result_json) {
  return impl_->call<std::int64_t>([&](const Db& db) {
    Stmt s(db,
           "INSERT INTO calibrations(run_id, kind, created_at_us, result_json) "
           "VALUES(?1, ?2, ?3, ?4)");
    s.bind(1, run_id).bind(2, kind).bind(3, wall_us()).bind(4, result_json).run();
    return sqlite3_last_insert_rowid(db.get());
  });
}

void Storage::set_run_calibration(std::int64_t run_id, std::int64_t calibration_id) {
  impl_->call<int>([&](const Db& db) {
    Stmt s(db, "UPDATE runs SET calibration_id=?1, updated_at_us=?2 WHERE id=?3");
    s.bind(1, calibration_id).bind(2, wall_us()).bind(3, run_id).run();
    return 0;
  });
}

void Storage::save_result(std::int64_t run_id, const std::string& name,
                          const std::string& value_json) {
  impl_->call<int>([&](const Db& db) {
    Stmt s(db,
           "INSERT INTO results(run_id, name, value_json, created_at_us) VALUES(?1, ?2, ?3, ?4) "
           "ON CONFLICT(run_id, name) DO UPDATE SET value_json=excluded.value_json, "
           "created_at_us=excluded.created_at_us");
    s.bind(1, run_id).bind(2, name).bind(3, value_json).bind(4, wall_us()).run();
    return 0;
  });
}

std::vector<RunRecord> Storage::list_runs(std::size_t limit, std::size_t offset) const {
  return impl_->read([&](const Db& db) {
    Stmt s(db,
           std::string("SELECT ") + kRunColumns + " FROM runs ORDER BY id DESC LIMIT ?1 OFFSET ?2");
    s.bind(1, static_cast<std::int64_t>(limit)).bind(2, static_cast<std::int64_t>(offset));
    std::vector<RunRecord> out;
    while (s.step()) out.push_back(read_run(s));
    return out;
  });
}

std::optional<RunRecord> Storage::get_run(std::int64_t id) const {
  return impl_->read([&](const Db& db) -> std::optional<RunRecord> {
    Stmt s(db, std::string("SELECT ") + kRunColumns + " FROM runs WHERE id=?1");
    s.bind(1, id);
    if (!s.step()) return std::nullopt;
    return read_run(s);
  });
}

std::vector<RunTransitionRecord> Storage::run_transitions(std::int64_t run_id) const {
  return impl_->read([&](const Db& db) {
    Stmt s(db,
           "SELECT t_us, from_state, to_state, event, note FROM run_transitions WHERE run_id=?1 "
           "ORDER BY id");
    s.bind(1, run_id);
    std::vector<RunTransitionRecord> out;
    while (s.step()) out.push_back({s.i64(0), s.text(1), s.text(2), s.text(3), s.text(4)});
    return out;
  });
}

std::optional<CalibrationRecord> Storage::get_calibration(std::int64_t id) const {
  return impl_->read([&](const Db& db) -> std::optional<CalibrationRecord> {
    Stmt s(db, "SELECT id, run_id, kind, created_at_us, result_json FROM calibrations WHERE id=?1");
    s.bind(1, id);
    if (!s.step()) return std::nullopt;
    return CalibrationRecord{s.i64(0), s.opt_i64(1), s.text(2), s.i64(3), s.text(4)};
  });
}

std::optional<CalibrationRecord> Storage::latest_calibration() const {
  return impl_->read([&](const Db& db) -> std::optional<CalibrationRecord> {
    Stmt s(db,
           "SELECT id, run_id, kind, created_at_us, result_json FROM calibrations ORDER BY id DESC "
           "LIMIT 1");
    if (!s.step()) return std::nullopt;
    return CalibrationRecord{s.i64(0), s.opt_i64(1), s.text(2), s.i64(3), s.text(4)};
  });
}

std::optional<ConfigSnapshotRecord> Storage::get_config_snapshot(std::int64_t id) const {
  return impl_->read([&](const Db& db) -> std::optional<ConfigSnapshotRecord> {
    Stmt s(db, "SELECT id, created_at_us, source, config_json FROM config_snapshots WHERE id=?1");
    s.bind(1, id);
    if (!s.step()) return std::nullopt;
    return ConfigSnapshotRecord{s.i64(0), s.i64(1), s.text(2), s.text(3)};
  });
}

std::vector<ResultRecord> Storage::results(std::int64_t run_id) const {
  return impl_->read([&](const Db& db) {
    Stmt s(db, "SELECT name, value_json FROM results WHERE run_id=?1 ORDER BY name");
    s.bind(1, run_id);
    std::vector<ResultRecord> out;
    while (s.step()) out.push_back({s.text(0), s.text(1)});
    return out;
  });
}

namespace {
std::int64_t count_where_run(const Db& db, const char* table, std::int64_t run_id) {
  Stmt s(db, std::string("SELECT count(*) FROM ") + table + " WHERE run_id=?1");
  s.bind(1, run_id);
  return s.step() ? s.i64(0) : 0;
}
}  // namespace

std::int64_t Storage::count_robot_samples(std::int64_t run_id) const {
  return impl_->read([&](const Db& db) { return count_where_run(db, "robot_samples", run_id); });
}
std::int64_t Storage::count_tracker_samples(std::int64_t run_id) const {
  return impl_->read([&](const Db& db) { return count_where_run(db, "tracker_samples", run_id); });
}
std::int64_t Storage::count_attained_poses(std::int64_t run_id) const {
  return impl_->read([&](const Db& db) { return count_where_run(db, "attained_poses", run_id); });
}

void Storage::visit_robot_samples(std::int64_t run_id,
                                  const std::function<void(const RobotSample&)>& visit) const {
  impl_->read([&](const Db& db) {
    Stmt s(db,
           "SELECT run_id, t_host_us, ipoc, x_mm, y_mm, z_mm, a_deg, b_deg, c_deg, a1_deg, a2_deg, "
           "a3_deg, a4_deg, a5_deg, a6_deg FROM robot_samples WHERE run_id=?1 "
           "ORDER BY t_host_us, rowid");
    s.bind(1, run_id);
    RobotSample r;
    while (s.step()) {
      r.run_id = s.i64(0);
      r.t_host_us = s.i64(1);
      r.ipoc = static_cast<std::uint32_t>(s.i64(2));
      for (int i = 0; i < 6; ++i) r.pose_robot[static_cast<std::size_t>(i)] = s.f64(3 + i);
      for (int i = 0; i < 6; ++i) r.joints_deg[static_cast<std::size_t>(i)] = s.f64(9 + i);
      visit(r);
    }
  });
}

void Storage::visit_tracker_samples(std::int64_t run_id,
                                    const std::function<void(const TrackerSample&)>& visit) const {
  impl_->read([&](const Db& db) {
    Stmt s(db,
           "SELECT run_id, t_host_us, t_device_us, frame, port_handle, visible, x_mm, y_mm, z_mm, "
           "qw, qx, qy, qz, rms_mm, status FROM tracker_samples WHERE run_id=?1 "
           "ORDER BY t_host_us, rowid");
    s.bind(1, run_id);
    TrackerSample t;
    while (s.step()) {
      t.run_id = s.i64(0);
      t.t_host_us = s.i64(1);
      t.t_device_us = s.i64(2);
      t.frame = static_cast<std::uint32_t>(s.i64(3));
      t.port_handle = static_cast<int>(s.i64(4));
      t.visible = s.i64(5) != 0;
      for (int i = 0; i < 3; ++i) t.p_tracker_mm[static_cast<std::size_t>(i)] = s.f64(6 + i);
      for (int i = 0; i < 4; ++i) t.q_tracker_tool[static_cast<std::size_t>(i)] = s.f64(9 + i);
      t.rms_error_mm = s.f64(13);
      t.status = static_cast<std::uint32_t>(s.i64(14));
      visit(t);
    }
  });
}

std::vector<RobotSample> Storage::robot_samples(std::int64_t run_id) const {
  std::vector<RobotSample> out;
  visit_robot_samples(run_id, [&](const RobotSample& r) { out.push_back(r); });
  return out;
}

std::vector<TrackerSample> Storage::tracker_samples(std::int64_t run_id) const {
  std::vector<TrackerSample> out;
  visit_tracker_samples(run_id, [&](const TrackerSample& t) { out.push_back(t); });
  return out;
}

std::vector<AttainedPose> Storage::attained_poses(std::int64_t run_id) const {
  return impl_->read([&](const Db& db) {
    Stmt s(db,
           "SELECT run_id, test, pose_index, cycle, t_host_us, cmd_x_mm, cmd_y_mm, cmd_z_mm, "
           "cmd_a_deg, cmd_b_deg, cmd_c_deg, att_x_mm, att_y_mm, att_z_mm, att_a_deg, att_b_deg, "
           "att_c_deg, label, direction FROM attained_poses WHERE run_id=?1 "
           "ORDER BY t_host_us, rowid");
    s.bind(1, run_id);
    std::vector<AttainedPose> out;
    while (s.step()) {
      AttainedPose p;
      p.run_id = s.i64(0);
      p.test = s.text(1);
      p.pose_index = static_cast<int>(s.i64(2));
      p.cycle = static_cast<int>(s.i64(3));
      p.t_host_us = s.i64(4);
      for (int i = 0; i < 6; ++i) p.commanded[static_cast<std::size_t>(i)] = s.f64(5 + i);
      for (int i = 0; i < 6; ++i) p.attained[static_cast<std::size_t>(i)] = s.f64(11 + i);
      p.label = s.text(17);
      p.direction = s.text(18);
      out.push_back(std::move(p));
    }
    return out;
  });
}

StorageStats Storage::stats() const { return impl_->stats(); }
std::optional<std::string> Storage::fault() const { return impl_->fault(); }
void Storage::simulate_full(std::chrono::milliseconds duration) { impl_->simulate_full(duration); }

}  // namespace cellbench::daemon

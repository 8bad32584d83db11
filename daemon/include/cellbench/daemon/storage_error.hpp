#pragma once

#include <stdexcept>
#include <string>

namespace cellbench::daemon {

/// The database cannot be opened, migrated or written. full(): the write failed for lack of space
/// (SQLITE_FULL: the disk or the daemon.max_db_mb cap; ENOSPC, EDQUOT, EFBIG from the file system).
class StorageError : public std::runtime_error {
 public:
  explicit StorageError(const std::string& what, bool full = false)
      : std::runtime_error(what), full_(full) {}
  [[nodiscard]] bool full() const { return full_; }

 private:
  bool full_ = false;
};

}  // namespace cellbench::daemon

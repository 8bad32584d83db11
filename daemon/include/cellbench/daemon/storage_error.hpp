#pragma once

#include <stdexcept>

namespace cellbench::daemon {

/// The database cannot be opened, migrated or written.
class StorageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace cellbench::daemon

#pragma once

#include <filesystem>
#include <string>

namespace cellbench::test {

/// A fresh directory for one test, removed with everything in it when the object goes away. Its
/// name holds the prefix, the process id and the running test's name, so parallel ctest runs of
/// the same executable never share files.
class TempDir {
 public:
  explicit TempDir(const std::string& prefix);
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  TempDir(TempDir&&) = delete;
  TempDir& operator=(TempDir&&) = delete;

  [[nodiscard]] const std::filesystem::path& path() const { return path_; }
  /// Writes `text` to the file `name` in the directory and returns its full path.
  std::string write(const std::string& name, const std::string& text) const;

 private:
  std::filesystem::path path_;
};

}  // namespace cellbench::test

#pragma once

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace cellbench::daemon {

class Storage;

/// Why an export did not happen; kind() tells the control API which error code to answer.
class RunExportError : public std::runtime_error {
 public:
  enum class Kind {
    kNoSuchRun,    ///< the id names no stored run
    kRelativeDir,  ///< the directory is not an absolute path
    kIo,           ///< the directory or a file cannot be created or written
  };
  RunExportError(Kind kind, const std::string& message)
      : std::runtime_error(message), kind_(kind) {}
  [[nodiscard]] Kind kind() const { return kind_; }

 private:
  Kind kind_;
};

/// One file written by export_run(); rows = data rows (CSV) or top-level entries (JSON).
struct ExportedFile {
  std::string name;
  std::int64_t rows = 0;
};

struct RunExportResult {
  std::filesystem::path dir;
  std::vector<ExportedFile> files;
};

/// Writes the stored data of a run into `dir` (absolute; created with its parents; existing files
/// of the same names are replaced) in the formats the CLI reads (docs/formats.md):
///   run.json             the run record, its parameters and state history
///   attained_poses.csv   ISO 9283 pose data (`cellbench iso9283 pose --input`)
///   robot_samples.csv    every RSI cycle stored for the run
///   tracker_samples.csv  every tracker frame stored for the run
///   results.json         the stored results, {name: value}
///   calibration.json     the calibration the run used or produced (only if it has one)
/// Each file is written under a temporary name and renamed, so a failed export never leaves a
/// truncated file under a final name. Reads what is committed: call Storage::flush() first for a
/// run that is still recording. Throws RunExportError.
RunExportResult export_run(const Storage& storage, std::int64_t run_id,
                           const std::filesystem::path& dir);

}  // namespace cellbench::daemon

#pragma once

#include <nlohmann/json.hpp>
#include <ostream>

namespace cellbench::cli {

/// Prints a run as `runs.get` returns it (docs/api.md) for a person: the run, then its stored
/// results: "summary", "characteristics" (ISO 9283 pose or path tables, the shape of
/// `cellbench iso9283 pose|path --json`), "calibration", "validation", "alarms" and
/// "path_metrics" in that order, every other result as indented JSON.
void print_run_report(std::ostream& out, const nlohmann::json& run);

}  // namespace cellbench::cli

#pragma once

namespace CLI {
class App;
}

namespace cellbench::cli {

struct CommandContext;

/// Registers `report RUN --out DIR`: fetches a stored run from cellbenchd (runs.export into
/// DIR/data, status), derives the path deviation, velocity profile and measuring uncertainty from
/// the samples, and writes DIR/report.html (self-contained), DIR/results.json and
/// DIR/characteristics.csv (docs/report.md).
void add_report_command(CLI::App& app, CommandContext& ctx);

}  // namespace cellbench::cli

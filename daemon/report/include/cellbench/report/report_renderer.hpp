#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cellbench/report/characteristic_table.hpp"
#include "cellbench/report/report_data.hpp"

namespace cellbench::report {

/// Renders the ISO 9283 test report (clause 12 contents) of one run as a self-contained HTML
/// page: inline CSS and inline SVG plots only, no scripts, no fonts, no external references.
/// Sections (element ids): summary, robot, cell, instrument, calibration, conditions,
/// conventions, characteristics, uncertainty, plots (pose-clusters, path-deviation,
/// velocity-profile, calibration-residuals), alarms, history, files, notes.
class ReportRenderer {
 public:
  explicit ReportRenderer(const ReportData& data);

  /// The characteristics with their uncertainty, as in the table of the page.
  [[nodiscard]] const std::vector<CharacteristicRow>& rows() const { return rows_; }
  [[nodiscard]] std::string html() const;
  /// results.json beside the page: the run, the characteristics rows, the uncertainty model and
  /// its inputs, the calibration summary, the per-cycle path deviation and the raw results.
  [[nodiscard]] nlohmann::json results_json() const;
  /// characteristics.csv beside the page (characteristics_csv of rows()).
  [[nodiscard]] std::string characteristics_csv() const;

 private:
  const ReportData& d_;
  MeasurementUncertainty u_;
  std::vector<CharacteristicRow> rows_;
};

}  // namespace cellbench::report

#pragma once

#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cellbench/report/measurement_uncertainty.hpp"

namespace cellbench::report {

/// One computed characteristic with its expanded measuring uncertainty.
struct CharacteristicRow {
  std::string group;  ///< what it belongs to: "P1", "P1 dir 2", "P2-P4", "path", "corner 1", ...
  std::string name;   ///< ISO symbol: AP_p, RP_l, AT_p, AV, ...
  double value = std::numeric_limits<double>::quiet_NaN();
  std::string unit;  ///< mm, deg, %, mm/s, s
  /// U = k u with k = MeasurementUncertainty::kCoverage; NaN when not stated.
  double uncertainty = std::numeric_limits<double>::quiet_NaN();
  std::string clause;  ///< ISO 9283 clause
  std::size_t n = 0;   ///< cycles (0 = not applicable)

  /// U is stated and at most 25 % of |value| (ISO 9283 6.5); false also when U is unknown.
  [[nodiscard]] bool within_iso_fraction() const;
};

/// Every characteristic of a run's `characteristics` result (pose or path types, docs/api.md),
/// flattened, in the order of the result, each with its uncertainty.
[[nodiscard]] std::vector<CharacteristicRow> characteristic_rows(
    const nlohmann::json& characteristics, const MeasurementUncertainty& u);

/// The rows as CSV: group,name,value,unit,U_k2,clause,n,within_25pct (numbers locale-independent,
/// shortest round-trip form; empty where unknown).
[[nodiscard]] std::string characteristics_csv(const std::vector<CharacteristicRow>& rows);

/// The rows as a JSON array of objects with the CSV's columns (null where unknown).
[[nodiscard]] nlohmann::json characteristics_json(const std::vector<CharacteristicRow>& rows);

}  // namespace cellbench::report

#include "cellbench/iso9283/settling_characteristics.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "cellbench/iso9283/iso9283_error.hpp"

namespace cellbench::iso9283 {
namespace {

void check(const Trajectory& tr, const SettlingOptions& opt) {
  validate(tr);
  if (tr.size() < 2) {
    throw Iso9283Error(Iso9283ErrorKind::kInsufficientData,
                       "cycle " + std::to_string(tr.cycle) + ": need at least 2 samples");
  }
  if (!(opt.band_mm > 0.0) || !(opt.final_window_s >= 0.0)) {
    throw Iso9283Error(Iso9283ErrorKind::kInvalidInput,
                       "band must be positive and the final window non-negative");
  }
}

Eigen::Vector3d final_position(const Trajectory& tr, double window_s) {
  const double t_from = tr.t_s.back() - window_s;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int n = 0;
  for (std::size_t k = tr.size(); k-- > 0 && tr.t_s[k] >= t_from;) {
    sum += tr.p_mm.col(static_cast<Eigen::Index>(k));
    ++n;
  }
  return sum / n;  // n >= 1: the last sample is always inside the window
}

// Time where the distance crosses `band` between samples k-1 and k (linear in distance).
double crossing_time(const Trajectory& tr, const std::vector<double>& d, std::size_t k,
                     double band) {
  const double u = (d[k - 1] - band) / (d[k - 1] - d[k]);
  return tr.t_s[k - 1] + u * (tr.t_s[k] - tr.t_s[k - 1]);
}

struct Settle {
  double t_first_entry = 0.0;
  double t_settled = 0.0;
  std::size_t first_inside = 0;
  double overshoot = 0.0;
};

Settle settle(const Trajectory& tr, const Eigen::Vector3d& final, double band) {
  std::vector<double> d(tr.size());
  for (std::size_t k = 0; k < tr.size(); ++k) {
    d[k] = (tr.p_mm.col(static_cast<Eigen::Index>(k)) - final).norm();
  }
  if (d.back() > band) {
    throw Iso9283Error(Iso9283ErrorKind::kInsufficientData,
                       "cycle " + std::to_string(tr.cycle) + ": the measuring point is " +
                           std::to_string(d.back()) +
                           " mm from its final position at the end (band " + std::to_string(band) +
                           " mm): it did not settle");
  }
  Settle s;
  std::size_t first = 0;
  while (d[first] > band) ++first;
  s.first_inside = first;
  s.t_first_entry = first == 0 ? tr.t_s[0] : crossing_time(tr, d, first, band);
  std::size_t last_out = tr.size();
  for (std::size_t k = tr.size(); k-- > first;) {
    if (d[k] > band) {
      last_out = k;
      break;
    }
  }
  if (last_out == tr.size()) {
    s.t_settled = s.t_first_entry;
  } else {
    s.t_settled = crossing_time(tr, d, last_out + 1, band);
    s.overshoot = *std::max_element(d.begin() + static_cast<std::ptrdiff_t>(first), d.end());
  }
  return s;
}

}  // namespace

SettlingResult analyze_settling(const Trajectory& tr, const SettlingOptions& opt) {
  check(tr, opt);
  SettlingResult r;
  r.final_mm = final_position(tr, opt.final_window_s);
  const Settle s = settle(tr, r.final_mm, opt.band_mm);
  r.t_first_entry_s = s.t_first_entry;
  r.t_settled_s = s.t_settled;
  r.stabilisation_time_s = s.t_settled - s.t_first_entry;
  r.overshoot_mm = s.overshoot;
  return r;
}

PosingTimeResult analyze_posing_time(const Trajectory& tr, const SettlingOptions& opt) {
  check(tr, opt);
  PosingTimeResult r;
  const Eigen::Vector3d start = tr.p_mm.col(0);
  const Eigen::Vector3d final = final_position(tr, opt.final_window_s);
  r.step_mm = (final - start).norm();
  if (r.step_mm <= 2.0 * opt.band_mm) {
    throw Iso9283Error(Iso9283ErrorKind::kDegenerate,
                       "cycle " + std::to_string(tr.cycle) + ": the step (" +
                           std::to_string(r.step_mm) + " mm) is not larger than twice the band");
  }
  std::size_t k = 1;
  while (k < tr.size() && (tr.p_mm.col(static_cast<Eigen::Index>(k)) - start).norm() <= opt.band_mm)
    ++k;
  const double d0 = (tr.p_mm.col(static_cast<Eigen::Index>(k - 1)) - start).norm();
  const double d1 = (tr.p_mm.col(static_cast<Eigen::Index>(k)) - start).norm();
  const double u = (opt.band_mm - d0) / (d1 - d0);
  r.t_leave_s = tr.t_s[k - 1] + u * (tr.t_s[k] - tr.t_s[k - 1]);
  r.t_settled_s = settle(tr, final, opt.band_mm).t_settled;
  r.posing_time_s = r.t_settled_s - r.t_leave_s;
  return r;
}

SettlingSummary combine(const std::vector<SettlingResult>& cycles, const SettlingOptions& opt) {
  if (cycles.empty()) {
    throw Iso9283Error(Iso9283ErrorKind::kInsufficientData, "no settling cycles to combine");
  }
  SettlingSummary s;
  s.cycles = cycles.size();
  for (const auto& c : cycles) {
    s.stabilisation_time_s = opt.time_combination == CycleCombination::kMean
                                 ? s.stabilisation_time_s + c.stabilisation_time_s
                                 : std::max(s.stabilisation_time_s, c.stabilisation_time_s);
    s.overshoot_mm = opt.overshoot_combination == CycleCombination::kMean
                         ? s.overshoot_mm + c.overshoot_mm
                         : std::max(s.overshoot_mm, c.overshoot_mm);
  }
  const double n = static_cast<double>(cycles.size());
  if (opt.time_combination == CycleCombination::kMean) s.stabilisation_time_s /= n;
  if (opt.overshoot_combination == CycleCombination::kMean) s.overshoot_mm /= n;
  return s;
}

std::vector<double> minimum_posing_time_steps_mm() { return {-10, 20, -50, 100, -200, 500, -1000}; }

}  // namespace cellbench::iso9283

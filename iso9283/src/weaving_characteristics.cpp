#include "cellbench/iso9283/weaving_characteristics.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "cellbench/iso9283/iso9283_error.hpp"

namespace cellbench::iso9283 {

WeavingReport analyze_weaving(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                              const WeaveCommand& weave, const std::vector<Trajectory>& cycles,
                              const WeavingOptions& opt) {
  const Eigen::Vector3d line = to - from;
  const double L = line.norm();
  if (!(L > 1e-9) || !(weave.amplitude_mm > 0.0) || !(weave.frequency_hz > 0.0)) {
    throw Iso9283Error(Iso9283ErrorKind::kInvalidInput,
                       "weaving needs a non-zero line, a positive amplitude and frequency");
  }
  const Eigen::Vector3d u = line / L;
  Eigen::Vector3d w = weave.direction - weave.direction.dot(u) * u;
  if (!(w.norm() > 1e-9)) {
    throw Iso9283Error(Iso9283ErrorKind::kInvalidInput, "weave direction is parallel to the path");
  }
  w.normalize();
  if (cycles.empty()) throw Iso9283Error(Iso9283ErrorKind::kInsufficientData, "no cycles");
  const double h = opt.hysteresis_fraction * weave.amplitude_mm;
  WeavingReport rep;
  rep.S_c_mm = weave.amplitude_mm;
  rep.F_c_hz = weave.frequency_hz;
  for (const auto& tr : cycles) {
    validate(tr);
    // Hysteresis state machine over the lateral deviation e(t).
    int state = 0;                 // +1 after passing +h, -1 after passing -h, 0 not yet decided
    std::vector<double> change_t;  // interpolated times of the threshold passes
    std::vector<double> peaks;     // peak |e| of each complete half-wave between two passes
    double peak = 0.0;
    bool region_complete = false;  // the current half-wave began with a recorded pass
    double e_prev = 0.0;
    double t_prev = 0.0;
    bool have_prev = false;
    for (std::size_t k = 0; k < tr.size(); ++k) {
      const Eigen::Vector3d d = tr.p_mm.col(static_cast<Eigen::Index>(k)) - from;
      const double s = d.dot(u);
      if (s < opt.margin_fraction * L || s > (1.0 - opt.margin_fraction) * L) {
        have_prev = false;
        continue;
      }
      const double e = d.dot(w);
      const double t = tr.t_s[k];
      const int want = e > h ? 1 : (e < -h ? -1 : state);
      if (want != state) {
        if (have_prev) {
          const double thr = want > 0 ? h : -h;
          change_t.push_back(t_prev + (thr - e_prev) / (e - e_prev) * (t - t_prev));
          if (region_complete) peaks.push_back(peak);
          region_complete = true;
        } else {
          region_complete = false;
        }
        state = want;
        peak = 0.0;
      }
      peak = std::max(peak, std::abs(e));
      e_prev = e;
      t_prev = t;
      have_prev = true;
    }
    if (change_t.size() < 3) {
      throw Iso9283Error(Iso9283ErrorKind::kInsufficientData,
                         "cycle " + std::to_string(tr.cycle) +
                             ": less than one full weave found (" +
                             std::to_string(change_t.size()) + " half-wave changes at +/-" +
                             std::to_string(h) + " mm)");
    }
    WeavingCycle c;
    c.cycle = tr.cycle;
    c.half_waves = peaks.size();
    double sum = 0.0;
    for (double p : peaks) sum += p;
    c.stroke_mm = sum / static_cast<double>(peaks.size());
    const double half_period =
        (change_t.back() - change_t.front()) / static_cast<double>(change_t.size() - 1);
    c.frequency_hz = 1.0 / (2.0 * half_period);
    rep.cycles.push_back(c);
    rep.S_mean_mm += c.stroke_mm / static_cast<double>(cycles.size());
    rep.F_mean_hz += c.frequency_hz / static_cast<double>(cycles.size());
  }
  rep.WS_pct = (rep.S_mean_mm - rep.S_c_mm) / rep.S_c_mm * 100.0;
  rep.WF_pct = (rep.F_mean_hz - rep.F_c_hz) / rep.F_c_hz * 100.0;
  return rep;
}

}  // namespace cellbench::iso9283

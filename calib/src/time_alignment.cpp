#include "cellbench/calib/time_alignment.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "cellbench/calib/calib_error.hpp"

namespace cellbench::calib {
namespace {

struct Speed {
  std::vector<double> t;        // interval midpoints
  std::vector<double> v;        // mm/s
  std::vector<bool> gap_after;  // the interval to the next sample spans a dropout
};

Speed speed_of(std::span<const double> stamps, const Eigen::Ref<const Eigen::Matrix3Xd>& p,
               const char* name, double max_gap_s) {
  if (stamps.size() != static_cast<std::size_t>(p.cols())) {
    throw CalibError(CalibErrorKind::kInvalidInput,
                     std::string(name) + " stream: " + std::to_string(stamps.size()) +
                         " stamps but " + std::to_string(p.cols()) + " points");
  }
  if (stamps.size() < 3) {
    throw CalibError(CalibErrorKind::kInvalidInput,
                     std::string(name) + " stream: at least 3 samples are needed");
  }
  Speed s;
  for (std::size_t i = 0; i + 1 < stamps.size(); ++i) {
    const double dt = stamps[i + 1] - stamps[i];
    if (!(dt > 0.0) || !std::isfinite(dt)) {
      throw CalibError(CalibErrorKind::kInvalidInput,
                       std::string(name) + " stream: stamps not strictly increasing at sample " +
                           std::to_string(i + 1));
    }
    const auto k = static_cast<Eigen::Index>(i);
    if (!p.col(k).allFinite() || !p.col(k + 1).allFinite()) {
      throw CalibError(CalibErrorKind::kInvalidInput, std::string(name) + " stream: point " +
                                                          std::to_string(i) + " is not finite");
    }
    if (dt > max_gap_s) {
      if (!s.gap_after.empty()) s.gap_after.back() = true;
      continue;
    }
    s.t.push_back(0.5 * (stamps[i] + stamps[i + 1]));
    s.v.push_back((p.col(k + 1) - p.col(k)).norm() / dt);
    s.gap_after.push_back(false);
  }
  return s;
}

// Linear interpolation of the speed at t; nullopt outside or across a dropout.
std::optional<double> sample(const Speed& s, double t) {
  if (s.t.size() < 2 || t < s.t.front() || t > s.t.back()) return std::nullopt;
  auto it = std::upper_bound(s.t.begin(), s.t.end(), t);
  std::size_t hi = static_cast<std::size_t>(it - s.t.begin());
  if (hi == s.t.size()) hi = s.t.size() - 1;
  const std::size_t lo = hi - 1;
  if (s.gap_after[lo]) return std::nullopt;
  const double a = (t - s.t[lo]) / (s.t[hi] - s.t[lo]);
  return (1.0 - a) * s.v[lo] + a * s.v[hi];
}

// Centred box filter of 2h+1 samples (shrinking at the ends, so it shifts nothing).
std::vector<double> box(const std::vector<double>& x, std::size_t h) {
  std::vector<double> prefix(x.size() + 1, 0.0);
  for (std::size_t i = 0; i < x.size(); ++i) prefix[i + 1] = prefix[i] + x[i];
  std::vector<double> y(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    const std::size_t w = std::min({h, i, x.size() - 1 - i});
    y[i] = (prefix[i + w + 1] - prefix[i - w]) / static_cast<double>(2 * w + 1);
  }
  return y;
}

}  // namespace

TimeAlignmentResult estimate_latency(std::span<const double> robot_stamps_s,
                                     const Eigen::Ref<const Eigen::Matrix3Xd>& robot_mm,
                                     std::span<const double> tracker_stamps_s,
                                     const Eigen::Ref<const Eigen::Matrix3Xd>& tracker_mm,
                                     const TimeAlignmentOptions& options) {
  if (!(options.grid_dt_s > 0.0) || !(options.max_lag_s > 0.0)) {
    throw CalibError(CalibErrorKind::kInvalidInput, "grid step and lag window must be positive");
  }
  const Speed robot = speed_of(robot_stamps_s, robot_mm, "robot", options.max_gap_s);
  const Speed tracker = speed_of(tracker_stamps_s, tracker_mm, "tracker", options.max_gap_s);
  if (robot.t.size() < 2 || tracker.t.size() < 2) {
    throw CalibError(CalibErrorKind::kInvalidInput, "streams have no gap-free intervals");
  }

  // The tracker grid spans the overlap shrunk by the lag window, so every lag sees the same
  // tracker samples and the robot signal exists at all shifted times.
  const double dt = options.grid_dt_s;
  const double t0 = std::max(robot.t.front() + options.max_lag_s, tracker.t.front());
  const double t1 = std::min(robot.t.back() - options.max_lag_s, tracker.t.back());
  const double overlap = t1 - t0;
  if (!(overlap > 10.0 * options.smoothing_s + 20.0 * dt)) {
    throw CalibError(
        CalibErrorKind::kInvalidInput,
        "streams overlap too little for the lag window (" + std::to_string(overlap) + " s usable)");
  }
  const auto lag_steps = static_cast<std::ptrdiff_t>(std::ceil(options.max_lag_s / dt));
  const auto n = static_cast<std::size_t>(std::floor(overlap / dt)) + 1;
  const std::size_t n_robot = n + 2 * static_cast<std::size_t>(lag_steps);
  const double robot_t0 = t0 - static_cast<double>(lag_steps) * dt;

  // Resample; a grid point inside a dropout gets NaN and is left out of the correlation.
  auto resample = [](const Speed& s, double start, std::size_t count, double step) {
    std::vector<double> v(count);
    for (std::size_t i = 0; i < count; ++i) {
      v[i] = sample(s, start + static_cast<double>(i) * step).value_or(std::nan(""));
    }
    return v;
  };
  std::vector<double> vt = resample(tracker, t0, n, dt);
  std::vector<double> vr = resample(robot, robot_t0, n_robot, dt);
  // Fill dropouts with the neighbouring value before smoothing, remembering where they were.
  auto fill = [](std::vector<double>& v) {
    std::vector<bool> valid(v.size());
    double last = std::nan("");
    for (std::size_t i = 0; i < v.size(); ++i) {
      valid[i] = std::isfinite(v[i]);
      if (valid[i])
        last = v[i];
      else
        v[i] = last;
    }
    const auto first = std::find_if(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
    if (first != v.end()) std::fill(v.begin(), first, *first);
    return valid;
  };
  const std::vector<bool> valid_t = fill(vt);
  const std::vector<bool> valid_r = fill(vr);
  const auto h = static_cast<std::size_t>(std::round(0.5 * options.smoothing_s / dt));
  vt = box(vt, h);
  vr = box(vr, h);

  auto span_of = [](const std::vector<double>& v) {
    const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
    return *hi - *lo;
  };
  if (span_of(vt) < options.min_speed_variation_mm_s ||
      span_of(vr) < options.min_speed_variation_mm_s) {
    throw CalibError(CalibErrorKind::kDegenerate,
                     "speed profile does not vary enough to carry timing information (move the "
                     "robot with changing speed)");
  }

  // Normalised cross-correlation: tracker(t) against robot(t - lag).
  const std::size_t n_lags = 2 * static_cast<std::size_t>(lag_steps) + 1;
  std::vector<double> ncc(n_lags, -2.0);
  for (std::size_t li = 0; li < n_lags; ++li) {
    // lag = (li - lag_steps) dt; robot index of tracker sample i: i + lag_steps - (li - lag_steps).
    const std::size_t offset = 2 * static_cast<std::size_t>(lag_steps) - li;
    double sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0;
    double m = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t j = i + offset;
      if (!valid_t[i] || !valid_r[j]) continue;
      const double a = vt[i];
      const double b = vr[j];
      sa += a;
      sb += b;
      saa += a * a;
      sbb += b * b;
      sab += a * b;
      m += 1;
    }
    if (m < 10) continue;
    const double cov = sab - sa * sb / m;
    const double var = (saa - sa * sa / m) * (sbb - sb * sb / m);
    if (var > 0.0) ncc[li] = cov / std::sqrt(var);
  }
  const auto best =
      static_cast<std::size_t>(std::max_element(ncc.begin(), ncc.end()) - ncc.begin());
  if (best == 0 || best + 1 == n_lags) {
    throw CalibError(CalibErrorKind::kDegenerate,
                     "correlation peak at the edge of the +-" + std::to_string(options.max_lag_s) +
                         " s lag window: the latency is outside it or the streams do not match");
  }
  const double cm = ncc[best - 1];
  const double c0 = ncc[best];
  const double cp = ncc[best + 1];
  const double denom = cm - 2.0 * c0 + cp;
  const double delta = denom < 0.0 ? 0.5 * (cm - cp) / denom : 0.0;
  TimeAlignmentResult out;
  out.latency_s = (static_cast<double>(best) - static_cast<double>(lag_steps) + delta) * dt;
  out.peak_correlation = c0;
  out.overlap_s = overlap;
  return out;
}

}  // namespace cellbench::calib

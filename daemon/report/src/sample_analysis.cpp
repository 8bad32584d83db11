#include "cellbench/report/sample_analysis.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>

#include "cellbench/iso9283/command_path.hpp"
#include "cellbench/iso9283/plane_crossing.hpp"
#include "cellbench/iso9283/trajectory.hpp"

namespace cellbench::report {
namespace {

Eigen::Vector3d vec(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }

}  // namespace

std::vector<PathPass> find_line_passes(const SampleTrack& track,
                                       const std::array<double, 3>& from_mm,
                                       const std::array<double, 3>& to_mm, double capture_mm,
                                       double start_fraction) {
  std::vector<PathPass> passes;
  const Eigen::Vector3d a = vec(from_mm);
  const Eigen::Vector3d d = vec(to_mm) - a;
  const double length = d.norm();
  if (!(length > 0.0)) return passes;
  const Eigen::Vector3d u = d / length;
  const double lo = start_fraction * length;
  const double hi = (1.0 - start_fraction) * length;
  // Candidate start: the latest on-line sample near the start, reset by leaving the line.
  std::ptrdiff_t start = -1;
  for (std::size_t i = 0; i < track.p_mm.size(); ++i) {
    const Eigen::Vector3d r = vec(track.p_mm[i]) - a;
    const double s = r.dot(u);
    const double off = (r - s * u).norm();
    if (off > capture_mm) {
      start = -1;
      continue;
    }
    if (s < lo) {
      start = static_cast<std::ptrdiff_t>(i);
    } else if (s > hi && start >= 0) {
      PathPass p;
      p.first = static_cast<std::size_t>(start);
      p.last = i;
      p.cycle = static_cast<int>(passes.size()) + 1;
      passes.push_back(std::move(p));
      start = -1;
    }
  }
  return passes;
}

void measure_line_deviation(const SampleTrack& track, const std::array<double, 3>& from_mm,
                            const std::array<double, 3>& to_mm, std::vector<PathPass>& passes,
                            std::size_t planes) {
  const iso9283::CommandPath line = iso9283::CommandPath::line(vec(from_mm), vec(to_mm));
  const auto normal_planes = line.normal_planes(planes);
  for (auto& p : passes) {
    iso9283::Trajectory tr;
    tr.cycle = p.cycle;
    std::vector<std::size_t> keep;
    for (std::size_t i = p.first; i <= p.last && i < track.t_s.size(); ++i) {
      if (!tr.t_s.empty() && !(track.t_s[i] > tr.t_s.back())) continue;
      tr.t_s.push_back(track.t_s[i]);
      keep.push_back(i);
    }
    tr.p_mm.resize(3, static_cast<Eigen::Index>(keep.size()));
    for (std::size_t k = 0; k < keep.size(); ++k) {
      tr.p_mm.col(static_cast<Eigen::Index>(k)) = vec(track.p_mm[keep[k]]);
    }
    p.s_mm.clear();
    p.deviation_mm.clear();
    p.speed_mm_s.clear();
    p.max_deviation_mm = 0.0;
    p.missing = 0;
    if (tr.size() < 2) {
      p.missing = normal_planes.size();
      continue;
    }
    const auto crossings = iso9283::associate_crossings(tr, normal_planes);
    for (std::size_t i = 0; i < crossings.size(); ++i) {
      if (!crossings[i].found) {
        ++p.missing;
        continue;
      }
      const double dev = (crossings[i].p_mm - normal_planes[i].point_mm).norm();
      p.s_mm.push_back(normal_planes[i].s_mm);
      p.deviation_mm.push_back(dev);
      p.speed_mm_s.push_back(crossings[i].v_mm_s);
      p.max_deviation_mm = std::max(p.max_deviation_mm, dev);
    }
  }
}

double estimate_noise_mm(const SampleTrack& track) {
  if (track.p_mm.empty()) return std::numeric_limits<double>::quiet_NaN();
  return estimate_noise_mm(track, {{0, track.p_mm.size() - 1}});
}

double estimate_noise_mm(const SampleTrack& track,
                         const std::vector<std::pair<std::size_t, std::size_t>>& ranges) {
  std::vector<double> d2;
  for (const auto& [first, last_in] : ranges) {
    if (track.p_mm.empty()) break;
    const std::size_t last = std::min(last_in, track.p_mm.size() - 1);
    for (std::size_t i = first + 1; i + 1 <= last; ++i) {
      for (std::size_t k = 0; k < 3; ++k) {
        d2.push_back(
            std::fabs(track.p_mm[i + 1][k] - 2.0 * track.p_mm[i][k] + track.p_mm[i - 1][k]));
      }
    }
  }
  if (d2.size() < 9) return std::numeric_limits<double>::quiet_NaN();
  const auto mid = d2.begin() + static_cast<std::ptrdiff_t>(d2.size() / 2);
  std::nth_element(d2.begin(), mid, d2.end());
  return *mid / (0.6745 * std::sqrt(6.0));
}

std::vector<std::pair<std::size_t, std::size_t>> stationary_ranges(const SampleTrack& track,
                                                                   double radius_mm,
                                                                   std::size_t min_samples) {
  std::vector<std::pair<std::size_t, std::size_t>> out;
  const std::size_t n = track.p_mm.size();
  const std::size_t m = std::max<std::size_t>(3, min_samples);
  for (std::size_t i = 0; i + m <= n;) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (std::size_t k = i; k < i + m; ++k) mean += vec(track.p_mm[k]);
    mean /= static_cast<double>(m);
    bool still = true;
    for (std::size_t k = i; k < i + m && still; ++k) {
      still = (vec(track.p_mm[k]) - mean).norm() <= radius_mm;
    }
    if (still) {
      out.emplace_back(i, i + m - 1);
      i += m;
    } else {
      ++i;
    }
  }
  return out;
}

std::vector<double> speed_profile(const SampleTrack& track, std::size_t first, std::size_t last,
                                  std::size_t half_window, std::vector<double>& t_out) {
  std::vector<double> v;
  t_out.clear();
  const std::size_t n = track.t_s.size();
  if (n == 0) return v;
  last = std::min(last, n - 1);
  const std::size_t w = std::max<std::size_t>(1, half_window);
  for (std::size_t i = first + w; i + w <= last; ++i) {
    const double dt = track.t_s[i + w] - track.t_s[i - w];
    if (!(dt > 0.0)) continue;
    const Eigen::Vector3d dp = vec(track.p_mm[i + w]) - vec(track.p_mm[i - w]);
    v.push_back(dp.norm() / dt);
    t_out.push_back(track.t_s[i]);
  }
  return v;
}

}  // namespace cellbench::report

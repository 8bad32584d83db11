#include "cellbench/iso9283/command_path.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>

#include "cellbench/iso9283/iso9283_error.hpp"

namespace cellbench::iso9283 {
namespace {

constexpr double kRadPerDeg = M_PI / 180.0;

Eigen::Vector4d to_wxyz(const Eigen::Matrix3d& R) {
  if (!R.allFinite() || !(R.transpose() * R).isApprox(Eigen::Matrix3d::Identity(), 1e-6) ||
      R.determinant() < 0.0) {
    throw Iso9283Error(Iso9283ErrorKind::kInvalidInput, "command orientation is not a rotation");
  }
  const Eigen::Quaterniond q(R);
  return {q.w(), q.x(), q.y(), q.z()};
}

Eigen::Quaterniond from_wxyz(const Eigen::Vector4d& v) { return {v(0), v(1), v(2), v(3)}; }

}  // namespace

CommandPath::CommandPath(const Eigen::Vector3d& start_mm) : start_mm_(start_mm) {
  if (!start_mm.allFinite()) {
    throw Iso9283Error(Iso9283ErrorKind::kInvalidInput, "path start must be finite");
  }
}

CommandPath CommandPath::line(const Eigen::Vector3d& from_mm, const Eigen::Vector3d& to_mm) {
  CommandPath p(from_mm);
  p.line_to(to_mm);
  return p;
}

CommandPath CommandPath::circle(const Eigen::Vector3d& center_mm, const Eigen::Vector3d& normal,
                                const Eigen::Vector3d& start_mm, double sweep_deg) {
  CommandPath p(start_mm);
  p.arc(center_mm, normal, sweep_deg);
  return p;
}

CommandPath CommandPath::polyline(const std::vector<Eigen::Vector3d>& points, bool closed) {
  if (points.size() < 2) {
    throw Iso9283Error(Iso9283ErrorKind::kInvalidInput, "a polyline needs at least 2 points");
  }
  CommandPath p(points.front());
  for (std::size_t i = 1; i < points.size(); ++i) p.line_to(points[i]);
  if (closed) p.line_to(points.front());
  return p;
}

CommandPath CommandPath::rectangle(const std::vector<Eigen::Vector3d>& e) {
  if (e.size() != 4) {
    throw Iso9283Error(Iso9283ErrorKind::kInvalidInput,
                       "a rectangle needs 4 corners E1..E4, got " + std::to_string(e.size()));
  }
  const Eigen::Vector3d mid = 0.5 * (e[3] + e[0]);
  CommandPath p(mid);
  p.line_to(e[0]).line_to(e[1]).line_to(e[2]).line_to(e[3]).line_to(mid);
  return p;
}

void CommandPath::push(Segment seg) {
  seg.s0 = length_mm_;
  length_mm_ += seg.length;
  segments_.push_back(seg);
}

CommandPath& CommandPath::line_to(const Eigen::Vector3d& to_mm) {
  if (!to_mm.allFinite()) {
    throw Iso9283Error(Iso9283ErrorKind::kInvalidInput, "path point must be finite");
  }
  Segment s;
  s.a = end_mm();
  s.b = to_mm;
  s.length = (s.b - s.a).norm();
  if (!(s.length > 1e-9)) {
    throw Iso9283Error(Iso9283ErrorKind::kDegenerate,
                       "path segment " + std::to_string(segments_.size() + 1) + " has zero length");
  }
  push(s);
  return *this;
}

CommandPath& CommandPath::arc(const Eigen::Vector3d& center_mm, const Eigen::Vector3d& normal,
                              double sweep_deg) {
  if (!center_mm.allFinite() || !normal.allFinite() || !std::isfinite(sweep_deg) ||
      !(normal.norm() > 1e-12) || !(sweep_deg > 0.0)) {
    throw Iso9283Error(Iso9283ErrorKind::kInvalidInput,
                       "arc needs a finite centre, a non-zero normal and a positive sweep");
  }
  const Eigen::Vector3d n = normal.normalized();
  const Eigen::Vector3d r = end_mm() - center_mm;
  const Eigen::Vector3d r_in_plane = r - r.dot(n) * n;
  if (r_in_plane.norm() < 1e-9 || std::abs(r.dot(n)) > 1e-6 * std::max(1.0, r.norm())) {
    throw Iso9283Error(Iso9283ErrorKind::kDegenerate,
                       "arc start must lie in the circle's plane, away from the centre");
  }
  Segment s;
  s.is_arc = true;
  s.a = center_mm;
  s.radius = r_in_plane.norm();
  s.u = r_in_plane / s.radius;
  s.v = n.cross(s.u);
  s.length = s.radius * sweep_deg * kRadPerDeg;
  push(s);
  return *this;
}

CommandPath& CommandPath::set_orientation(const Eigen::Matrix3d& R_command) {
  return set_orientation(R_command, R_command);
}

CommandPath& CommandPath::set_orientation(const Eigen::Matrix3d& R_start,
                                          const Eigen::Matrix3d& R_end) {
  q_start_wxyz_ = to_wxyz(R_start);
  q_end_wxyz_ = to_wxyz(R_end);
  has_orientation_ = true;
  return *this;
}

CommandPath& CommandPath::set_velocity_mm_s(double v_mm_s) {
  if (!std::isfinite(v_mm_s) || !(v_mm_s > 0.0)) {
    throw Iso9283Error(Iso9283ErrorKind::kInvalidInput, "commanded path velocity must be positive");
  }
  velocity_mm_s_ = v_mm_s;
  return *this;
}

Eigen::Vector3d CommandPath::end_mm() const {
  return segments_.empty() ? start_mm_ : point_at(length_mm_);
}

const CommandPath::Segment& CommandPath::segment_at(double s, double& local) const {
  if (segments_.empty()) {
    throw Iso9283Error(Iso9283ErrorKind::kDegenerate, "the command path has no segments");
  }
  s = std::clamp(s, 0.0, length_mm_);
  auto it = std::upper_bound(segments_.begin(), segments_.end(), s,
                             [](double x, const Segment& seg) { return x < seg.s0; });
  const Segment& seg = *(it == segments_.begin() ? it : it - 1);
  local = std::clamp(s - seg.s0, 0.0, seg.length);
  return seg;
}

Eigen::Vector3d CommandPath::point_at(double s_mm) const {
  double l = 0.0;
  const Segment& g = segment_at(s_mm, l);
  if (!g.is_arc) return g.a + (g.b - g.a) * (l / g.length);
  const double th = l / g.radius;
  return g.a + g.radius * (std::cos(th) * g.u + std::sin(th) * g.v);
}

Eigen::Vector3d CommandPath::tangent_at(double s_mm) const {
  double l = 0.0;
  const Segment& g = segment_at(s_mm, l);
  if (!g.is_arc) return (g.b - g.a) / g.length;
  const double th = l / g.radius;
  return -std::sin(th) * g.u + std::cos(th) * g.v;
}

Eigen::Matrix3d CommandPath::orientation_at(double s_mm) const {
  if (!has_orientation_) return Eigen::Matrix3d::Identity();
  const double u = length_mm_ > 0.0 ? std::clamp(s_mm / length_mm_, 0.0, 1.0) : 0.0;
  return from_wxyz(q_start_wxyz_).slerp(u, from_wxyz(q_end_wxyz_)).toRotationMatrix();
}

std::vector<NormalPlane> CommandPath::normal_planes(std::size_t m, double margin_fraction) const {
  if (segments_.empty()) {
    throw Iso9283Error(Iso9283ErrorKind::kDegenerate, "the command path has no segments");
  }
  if (m == 0 || !(margin_fraction >= 0.0 && margin_fraction < 0.5)) {
    throw Iso9283Error(Iso9283ErrorKind::kInvalidInput,
                       "need at least one normal plane and a margin fraction in [0, 0.5)");
  }
  const double keep = 1.0 - 2.0 * margin_fraction;
  const double usable = length_mm_ * keep;  // each segment keeps the same fraction
  std::vector<NormalPlane> planes;
  planes.reserve(m);
  std::size_t k = 0;
  double used_before = 0.0;  // usable length of the segments before k
  for (std::size_t i = 0; i < m; ++i) {
    const double target = (static_cast<double>(i) + 0.5) * usable / static_cast<double>(m);
    while (k + 1 < segments_.size() && target > used_before + segments_[k].length * keep) {
      used_before += segments_[k].length * keep;
      ++k;
    }
    const Segment& g = segments_[k];
    NormalPlane p;
    p.s_mm = g.s0 + margin_fraction * g.length + (target - used_before);
    p.point_mm = point_at(p.s_mm);
    p.normal = tangent_at(p.s_mm);
    p.segment = k;
    planes.push_back(p);
  }
  return planes;
}

std::vector<PathCorner> CommandPath::corners() const {
  std::vector<PathCorner> out;
  for (std::size_t k = 0; k + 1 < segments_.size(); ++k) {
    const Segment& a = segments_[k];
    const Segment& b = segments_[k + 1];
    if (a.is_arc || b.is_arc) continue;
    const Eigen::Vector3d u_in = (a.b - a.a) / a.length;
    const Eigen::Vector3d u_out = (b.b - b.a) / b.length;
    if (u_in.dot(u_out) > std::cos(kRadPerDeg)) continue;
    PathCorner c;
    c.index = out.size();
    c.point_mm = a.b;
    c.u_in = u_in;
    c.u_out = u_out;
    c.len_in_mm = a.length;
    c.len_out_mm = b.length;
    out.push_back(c);
  }
  return out;
}

}  // namespace cellbench::iso9283

#include "stream_math.hpp"

#include <Eigen/Geometry>
#include <cmath>

#include "cellbench/calib/kuka_abc.hpp"

namespace cellbench::orchestrator {

std::vector<daemon::TrackerObservation> visible(const std::vector<daemon::TrackerObservation>& f) {
  std::vector<daemon::TrackerObservation> out;
  out.reserve(f.size());
  for (const auto& o : f) {
    if (o.visible) out.push_back(o);
  }
  return out;
}

MarkerMean mean_marker(const std::vector<daemon::TrackerObservation>& frames) {
  MarkerMean m;
  if (frames.empty()) return m;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& f : frames) sum += vec(f.p_tracker_mm);
  const Eigen::Vector3d mean = sum / static_cast<double>(frames.size());
  Eigen::Vector3d ss = Eigen::Vector3d::Zero();
  for (const auto& f : frames) ss += (vec(f.p_tracker_mm) - mean).cwiseAbs2();
  m.mean_mm = arr3(mean);
  if (frames.size() > 1) {
    m.sd_mm = arr3((ss / static_cast<double>(frames.size() - 1)).cwiseSqrt());
  }
  return m;
}

double spread_rms_mm(const std::vector<daemon::TrackerObservation>& frames) {
  const Eigen::Vector3d mean = vec(mean_marker(frames).mean_mm);
  double ss = 0.0;
  for (const auto& f : frames) ss += (vec(f.p_tracker_mm) - mean).squaredNorm();
  return frames.empty() ? 0.0 : std::sqrt(ss / static_cast<double>(frames.size()));
}

std::array<double, 6> mean_pose(const std::vector<daemon::RobotObservation>& states) {
  std::array<double, 6> out{};
  if (states.empty()) return out;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector4d q_sum = Eigen::Vector4d::Zero();
  Eigen::Quaterniond q_ref;
  for (std::size_t i = 0; i < states.size(); ++i) {
    const auto& s = states[i].pose_robot;
    p += Eigen::Vector3d(s[0], s[1], s[2]);
    Eigen::Quaterniond q(calib::rotation_from_kuka_abc_deg(s[3], s[4], s[5]));
    if (i == 0) q_ref = q;
    if (q.coeffs().dot(q_ref.coeffs()) < 0.0) q.coeffs() *= -1.0;  // same hemisphere
    q_sum += q.coeffs();
  }
  p /= static_cast<double>(states.size());
  Eigen::Quaterniond q_mean;
  q_mean.coeffs() = q_sum.normalized();
  const Eigen::Vector3d abc = calib::kuka_abc_deg_from_rotation(q_mean.toRotationMatrix());
  return {p.x(), p.y(), p.z(), abc.x(), abc.y(), abc.z()};
}

iso9283::Trajectory to_trajectory(const std::vector<daemon::TrackerObservation>& frames,
                                  const daemon::CellCalibration& calibration, std::int64_t t0_us,
                                  double time_scale, int cycle) {
  iso9283::Trajectory t;
  t.cycle = cycle;
  std::vector<Eigen::Vector3d> pts;
  for (const auto& f : frames) {
    if (!f.visible) continue;
    const double ts = static_cast<double>(f.t_host_us - t0_us) * 1e-6 * time_scale;
    if (!t.t_s.empty() && !(ts > t.t_s.back())) continue;
    t.t_s.push_back(ts);
    pts.push_back(vec(calibration.p_robot_from_tracker(f.p_tracker_mm)));
  }
  t.p_mm.resize(3, static_cast<Eigen::Index>(pts.size()));
  for (std::size_t i = 0; i < pts.size(); ++i) t.p_mm.col(static_cast<Eigen::Index>(i)) = pts[i];
  return t;
}

void append(iso9283::Trajectory& into, const iso9283::Trajectory& more) {
  std::vector<Eigen::Index> keep;
  for (std::size_t i = 0; i < more.t_s.size(); ++i) {
    const double last = into.t_s.empty() ? -1e300 : into.t_s.back();
    if (more.t_s[i] > last) {
      into.t_s.push_back(more.t_s[i]);
      keep.push_back(static_cast<Eigen::Index>(i));
    }
  }
  const Eigen::Index n0 = into.p_mm.cols();
  into.p_mm.conservativeResize(3, n0 + static_cast<Eigen::Index>(keep.size()));
  for (std::size_t k = 0; k < keep.size(); ++k) {
    into.p_mm.col(n0 + static_cast<Eigen::Index>(k)) = more.p_mm.col(keep[k]);
  }
}

}  // namespace cellbench::orchestrator

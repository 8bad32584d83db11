#include "cellbench/daemon/online_calibration_monitor.hpp"

#include <cmath>
#include <deque>
#include <sstream>
#include <stdexcept>

#include "calibration_eigen.hpp"
#include "cellbench/calib/calib_error.hpp"
#include "cellbench/calib/online_registration.hpp"
#include "cellbench/calib/registration_uncertainty.hpp"

namespace cellbench::daemon {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

calib::OnlineRegistrationOptions registration_options(const OnlineMonitorOptions& o,
                                                      double scale_mm) {
  calib::OnlineRegistrationOptions r;
  if (o.forgetting > 0.0) {
    r.forgetting_factor = o.forgetting;
  } else {
    r.window = static_cast<std::size_t>(o.window);
  }
  r.measurement_sigma_mm = scale_mm;
  return r;
}

}  // namespace

struct OnlineCalibrationMonitor::Impl {
  Impl(const CellCalibration& s, const OnlineMonitorOptions& o)
      : start(s),
        options(o),
        T_start(detail::T_tracker_robot(s)),
        scale_mm(std::sqrt(std::max(o.noise_mm * o.noise_mm, s.rms_mm * s.rms_mm / 3.0) +
                           s.tre_mm * s.tre_mm / 3.0)),
        online(registration_options(o, scale_mm)),
        drift(o.drift) {
    // The robot points kept for the online fit's covariance: the window, or ~3 / (1 - λ).
    keep = o.forgetting > 0.0 ? static_cast<std::size_t>(std::min(3.0 / (1.0 - o.forgetting), 1e4))
                              : static_cast<std::size_t>(o.window);
    if (o.forgetting >= 1.0) keep = 10000;
  }

  CellCalibration start;
  OnlineMonitorOptions options;
  Eigen::Isometry3d T_start;
  double scale_mm;
  calib::OnlineRegistration online;
  calib::DriftMonitor drift;
  std::deque<Eigen::Vector3d> robot_points;
  std::size_t keep = 50;
  std::size_t updates = 0;
  bool valid = false;
  double last_innovation_mm = 0.0;
  double last_d2 = 0.0;

  [[nodiscard]] Eigen::Vector3d centroid() const {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const auto& p : robot_points) c += p;
    return robot_points.empty() ? c : Eigen::Vector3d(c / double(robot_points.size()));
  }

  [[nodiscard]] nlohmann::json state() const {
    Eigen::Vector3d shift = Eigen::Vector3d::Zero();
    double rot_deg = 0.0;
    nlohmann::json rms = nullptr;
    if (valid) {
      const calib::RigidEstimate& fit = *online.current();
      const Eigen::Vector3d c = centroid();
      shift = fit.T_tracker_robot * c - T_start * c;
      rot_deg =
          Eigen::AngleAxisd(fit.T_tracker_robot.linear() * T_start.linear().transpose()).angle() *
          kRadToDeg;
      rms = fit.rms_mm;
    }
    return {
        {"updates", updates},
        {"poses", online.size()},
        {"online_valid", valid},
        {"rms_mm", rms},
        {"t_shift_mm", detail::arr(shift)},
        {"rot_shift_deg", rot_deg},
        {"innovation_mm", last_innovation_mm},
        {"d2", last_d2},
        {"cusum", drift.cusum()},
        {"scale_mm", scale_mm},
        {"alarm", drift.alarm()},
        {"alarm_at", drift.alarm() ? nlohmann::json(drift.alarm_at()) : nlohmann::json(nullptr)}};
  }
};

OnlineCalibrationMonitor::OnlineCalibrationMonitor(const CellCalibration& start,
                                                   OnlineMonitorOptions options) {
  if (!std::isfinite(options.forgetting) || options.forgetting < 0.0 || options.forgetting > 1.0) {
    throw std::invalid_argument("online calibration: forgetting " +
                                std::to_string(options.forgetting) + " is not in [0, 1]");
  }
  if (options.forgetting == 0.0 && options.window < 3) {
    throw std::invalid_argument("online calibration: window " + std::to_string(options.window) +
                                " is below 3 poses");
  }
  if (!std::isfinite(options.noise_mm) || options.noise_mm <= 0.0) {
    throw std::invalid_argument("online calibration: noise_mm " + std::to_string(options.noise_mm) +
                                " is not positive");
  }
  impl_ = std::make_unique<Impl>(start, options);
}

OnlineCalibrationMonitor::~OnlineCalibrationMonitor() = default;

OnlineUpdate OnlineCalibrationMonitor::update(const StationaryMeasurement& m) {
  Impl& s = *impl_;
  const Eigen::Vector3d x = detail::vec(s.start.p_robot_marker(m.pose_robot));
  const Eigen::Vector3d y = detail::vec(m.p_tracker_mm);
  if (!x.allFinite() || !y.allFinite()) {
    throw std::invalid_argument("online calibration: measurement '" + m.label +
                                "' has a non-finite position");
  }
  OnlineUpdate u;
  const Eigen::Vector3d e = y - s.T_start * x;
  u.innovation_mm = e.norm();
  u.chi2 = e.squaredNorm() / (s.scale_mm * s.scale_mm);
  const bool was_alarmed = s.drift.alarm();
  s.drift.update(u.chi2);
  ++s.updates;
  s.last_innovation_mm = u.innovation_mm;
  s.last_d2 = u.chi2;

  s.online.add(x, y);
  s.robot_points.push_back(x);
  while (s.robot_points.size() > s.keep) s.robot_points.pop_front();
  if (s.online.size() >= 3) {
    try {
      (void)s.online.solve();
      s.valid = true;
    } catch (const calib::CalibError&) {
      // collinear so far (e.g. a linear path's poses); keep the previous fit or the start
    }
  }
  u.state = s.state();
  if (s.drift.alarm() && !was_alarmed) {
    u.alarm = true;
    std::ostringstream why;
    why.precision(3);
    why << "calibration drift at '" << m.label << "' (update " << s.updates
        << "): the stored calibration no longer holds; last innovation " << u.innovation_mm
        << " mm (d2 " << u.chi2 << ", scale " << s.scale_mm << " mm per axis), CUSUM "
        << s.drift.cusum();
    if (s.valid) {
      const auto& t = u.state["t_shift_mm"];
      why << "; online fit moved by [" << t[0].get<double>() << ", " << t[1].get<double>() << ", "
          << t[2].get<double>() << "] mm, " << u.state["rot_shift_deg"].get<double>() << " deg";
    }
    u.reason = why.str();
  }
  return u;
}

bool OnlineCalibrationMonitor::alarmed() const { return impl_->drift.alarm(); }

CellCalibration OnlineCalibrationMonitor::current() const {
  const Impl& s = *impl_;
  if (!s.valid) return s.start;
  const calib::RigidEstimate& fit = *s.online.current();
  CellCalibration c = s.start;
  c.id.reset();
  c.q_tracker_robot = detail::quat_arr(fit.q_tracker_robot);
  c.t_tracker_robot_mm = detail::arr(fit.T_tracker_robot.translation());
  c.rms_mm = fit.rms_mm;
  try {
    Eigen::Matrix3Xd p(3, static_cast<Eigen::Index>(s.robot_points.size()));
    for (std::size_t i = 0; i < s.robot_points.size(); ++i) {
      p.col(static_cast<Eigen::Index>(i)) = s.robot_points[i];
    }
    const calib::RegistrationCovariance cov =
        calib::registration_covariance(p, fit.T_tracker_robot, s.scale_mm);
    c.std_rotation_rad = detail::arr(cov.rotation_rad2.diagonal().cwiseMax(0.0).cwiseSqrt());
    c.std_translation_mm = detail::arr(cov.translation_mm2.diagonal().cwiseMax(0.0).cwiseSqrt());
    Eigen::Matrix3Xd target(3, 1);
    target.col(0) = p.rowwise().mean();
    c.tre_mm = calib::predicted_tre_mm(p, std::sqrt(3.0) * s.scale_mm, target).front();
  } catch (const calib::CalibError&) {
    // collinear kept points: the start's uncertainty stands
  }
  return c;
}

}  // namespace cellbench::daemon

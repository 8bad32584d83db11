#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <deque>
#include <optional>

#include "cellbench/calib/horn_solver.hpp"
#include "cellbench/calib/point_registration.hpp"

namespace cellbench::calib {

struct OnlineRegistrationOptions {
  /// Exponential forgetting lambda in (0, 1]: every add first scales the accumulated weight by
  /// lambda (effective window ~ 1 / (1 - lambda)). 1 = no forgetting.
  double forgetting_factor = 1.0;
  /// Exact sliding window of the last `window` pairs (0 = unbounded). The window's pairs are kept
  /// (O(window) memory) so the leaving pair can be removed; each add stays O(1).
  std::size_t window = 0;
  /// With a window, the moments are rebuilt from the stored pairs after this many downdates, which
  /// bounds the rounding error of repeated removal.
  std::size_t rebuild_every = 4096;
  /// Per-axis tracker noise for the drift test (mm); 0 = use the fit's own residual estimate.
  double measurement_sigma_mm = 0.0;
  RegistrationOptions registration;
};

/// Innovation of one new pair against the current fit.
struct Innovation {
  Eigen::Vector3d residual_mm = Eigen::Vector3d::Zero();  ///< p_tracker - T * p_robot
  /// Mahalanobis d^2 = e^T (sigma^2 I + J Sigma_x J^T)^-1 e, chi-square with 3 dof without drift.
  double d2 = 0.0;
};

/// Running weighted registration: add a pair in O(1) (Welford co-moment updates of the centred
/// sums, numerically stable at metres from the origin), re-solve with one 4x4 eigenproblem through
/// solve_horn, with optional exponential forgetting or an exact sliding window.
class OnlineRegistration {
 public:
  explicit OnlineRegistration(OnlineRegistrationOptions options = {});

  /// Adds one pair (mm) with a positive weight. Throws CalibError (kInvalidInput) on NaN/Inf or a
  /// non-positive weight, leaving the accumulator unchanged.
  void add(const Eigen::Vector3d& p_robot_mm, const Eigen::Vector3d& p_tracker_mm,
           double weight = 1.0);

  /// Solves the current moments and keeps the result as the reference for innovation(). Throws
  /// CalibError for fewer than 3 pairs or degenerate geometry.
  const RigidEstimate& solve();

  /// Innovation of a new pair against the last solve(); nullopt before the first solve.
  [[nodiscard]] std::optional<Innovation> innovation(const Eigen::Vector3d& p_robot_mm,
                                                     const Eigen::Vector3d& p_tracker_mm) const;

  /// Last solve() result, if any.
  [[nodiscard]] const std::optional<RigidEstimate>& current() const { return fit_; }
  [[nodiscard]] const CentredMoments& moments() const { return m_; }
  [[nodiscard]] std::size_t size() const { return m_.n; }
  void reset();

 private:
  struct Pair {
    Eigen::Vector3d x;
    Eigen::Vector3d y;
    double w;
  };
  void update(const Eigen::Vector3d& x, const Eigen::Vector3d& y, double w);
  void downdate(const Pair& p);
  void rebuild();

  OnlineRegistrationOptions options_;
  CentredMoments m_;
  std::deque<Pair> window_;
  std::size_t downdates_ = 0;
  std::optional<RigidEstimate> fit_;
  CentredMoments fit_moments_;  // the moments the current fit was solved from
  double fit_sigma_mm_ = 0.0;
};

}  // namespace cellbench::calib

#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <vector>

namespace cellbench::iso9283 {

/// A normal plane of the command path (8.2): through the command point, perpendicular to the path.
struct NormalPlane {
  double s_mm = 0.0;  ///< arc length from the path start
  Eigen::Vector3d point_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();  ///< unit tangent, direction of travel
  std::size_t segment = 0;
};

/// An interior vertex of a polyline command path, where corner deviations (8.5) are measured.
struct PathCorner {
  std::size_t index = 0;  ///< 0-based among the corners
  Eigen::Vector3d point_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d u_in = Eigen::Vector3d::UnitX();   ///< unit direction of the incoming segment
  Eigen::Vector3d u_out = Eigen::Vector3d::UnitY();  ///< unit direction of the outgoing segment
  double len_in_mm = 0.0;
  double len_out_mm = 0.0;
};

/// The command path of a path test: straight lines and circular arcs, continuous in position,
/// parametrised by arc length, with the commanded path velocity and an optional command
/// orientation (constant, or interpolated by arc length between a start and an end orientation
/// for the reorientation test 8.4).
class CommandPath {
 public:
  /// A path that starts at `start_mm`; add segments with line_to / arc.
  explicit CommandPath(const Eigen::Vector3d& start_mm);

  /// Linear path (e.g. P2 -> P4).
  static CommandPath line(const Eigen::Vector3d& from_mm, const Eigen::Vector3d& to_mm);
  /// Circle or arc about `center_mm` with axis `normal` (right-hand sense of travel), starting at
  /// `start_mm`, sweeping `sweep_deg` (360 = full circle).
  static CommandPath circle(const Eigen::Vector3d& center_mm, const Eigen::Vector3d& normal,
                            const Eigen::Vector3d& start_mm, double sweep_deg = 360.0);
  /// Straight segments through the points; `closed` returns to the first point.
  static CommandPath polyline(const std::vector<Eigen::Vector3d>& points_mm, bool closed = false);
  /// Rectangle E1..E4 traversed E1 -> E2 -> E3 -> E4, starting and ending at the midpoint of E4-E1
  /// so that all four corners are interior (each corner is entered and left at speed).
  static CommandPath rectangle(const std::vector<Eigen::Vector3d>& corners_mm);

  CommandPath& line_to(const Eigen::Vector3d& to_mm);
  CommandPath& arc(const Eigen::Vector3d& center_mm, const Eigen::Vector3d& normal,
                   double sweep_deg);

  /// Constant command orientation (rotation base -> tool).
  CommandPath& set_orientation(const Eigen::Matrix3d& R_command);
  /// Orientation interpolated (slerp) by arc length from R_start to R_end.
  CommandPath& set_orientation(const Eigen::Matrix3d& R_start, const Eigen::Matrix3d& R_end);
  CommandPath& set_velocity_mm_s(double v_mm_s);

  [[nodiscard]] double length_mm() const { return length_mm_; }
  [[nodiscard]] double velocity_mm_s() const { return velocity_mm_s_; }
  [[nodiscard]] bool has_orientation() const { return has_orientation_; }
  [[nodiscard]] std::size_t segment_count() const { return segments_.size(); }
  [[nodiscard]] Eigen::Vector3d start_mm() const { return start_mm_; }
  [[nodiscard]] Eigen::Vector3d end_mm() const;

  [[nodiscard]] Eigen::Vector3d point_at(double s_mm) const;
  [[nodiscard]] Eigen::Vector3d tangent_at(double s_mm) const;
  /// Command orientation at arc length s (identity if none is set).
  [[nodiscard]] Eigen::Matrix3d orientation_at(double s_mm) const;

  /// m normal planes spread evenly by arc length over the usable part of the path: each segment
  /// loses margin_fraction of its length at both ends (path ends and corners stay free, as ISO
  /// asks). Plane i sits at the centre of the i-th of m equal parts of the usable length.
  [[nodiscard]] std::vector<NormalPlane> normal_planes(std::size_t m,
                                                       double margin_fraction = 0.05) const;

  /// Interior vertices between two straight segments with a direction change of more than 1 deg.
  [[nodiscard]] std::vector<PathCorner> corners() const;

  /// Start and end arc length of segment k.
  [[nodiscard]] double segment_start_mm(std::size_t k) const { return segments_.at(k).s0; }
  [[nodiscard]] double segment_length_mm(std::size_t k) const { return segments_.at(k).length; }

 private:
  struct Segment {
    bool is_arc = false;
    Eigen::Vector3d a = Eigen::Vector3d::Zero();  // line start / arc centre
    Eigen::Vector3d b = Eigen::Vector3d::Zero();  // line end
    Eigen::Vector3d u = Eigen::Vector3d::Zero();  // arc: unit centre -> start
    Eigen::Vector3d v = Eigen::Vector3d::Zero();  // arc: unit in-plane, direction of travel
    double radius = 0.0;
    double s0 = 0.0;
    double length = 0.0;
  };
  [[nodiscard]] const Segment& segment_at(double s_mm, double& local) const;
  void push(Segment seg);

  Eigen::Vector3d start_mm_;
  std::vector<Segment> segments_;
  double length_mm_ = 0.0;
  double velocity_mm_s_ = 0.0;
  bool has_orientation_ = false;
  Eigen::Vector4d q_start_wxyz_ = Eigen::Vector4d(1, 0, 0, 0);
  Eigen::Vector4d q_end_wxyz_ = Eigen::Vector4d(1, 0, 0, 0);
};

}  // namespace cellbench::iso9283

#pragma once

#include <Eigen/Core>
#include <array>
#include <string>

namespace cellbench::iso9283 {

/// One of the four diagonal planes of the cube (ISO 9283 6.8.3), its corners in cyclic order.
struct DiagonalPlane {
  int number = 1;                   ///< 1..4
  std::string name;                 ///< e.g. "C1-C2-C7-C8"
  std::array<int, 4> corner_ids{};  ///< vertex numbers 1..8 in cyclic order
  std::array<Eigen::Vector3d, 4> corners_mm{};
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< unit normal, base frame
};

/// The five test poses P1..P5 (positions of the measuring point, base frame, mm).
struct CubePoses {
  DiagonalPlane plane;
  double fraction = 0.1;  ///< distance of P2..P5 from the corners, as a fraction of the diagonal
  std::array<Eigen::Vector3d, 5> p_mm{};  ///< index 0 = P1 ... 4 = P5

  [[nodiscard]] const Eigen::Vector3d& pose(int k) const {
    return p_mm.at(static_cast<std::size_t>(k - 1));
  }
};

/// The ISO 9283 test cube C1..C8 (6.8), given by its centre, side length and orientation.
///
/// Labelling (the only one that yields the four diagonal planes C1-C2-C7-C8, C2-C3-C8-C5,
/// C3-C4-C5-C6, C4-C1-C6-C7): in cube coordinates with h = L/2, C1..C4 are the lower face in cyclic
/// order C1 (-,-,-), C2 (+,-,-), C3 (+,+,-), C4 (-,+,-), and C5..C8 lie above them
/// (C5 = (-,-,+) ... C8 = (-,+,+)). Edges are parallel to the base axes unless a rotation is given.
/// Poses on plane Q1-Q2-Q3-Q4: P1 = centre, P2 near Q1, P3 near Q2, P4 near Q3, P5 near Q4, so
/// P2/P4 share the diagonal Q1-Q3 and P3/P5 the diagonal Q2-Q4 [U: ISO's corner assignment].
class TestCube {
 public:
  /// Throws Iso9283Error if side_mm is not positive and finite or R_base_cube is not a rotation.
  TestCube(const Eigen::Vector3d& center_mm, double side_mm,
           const Eigen::Matrix3d& R_base_cube = Eigen::Matrix3d::Identity());

  [[nodiscard]] const Eigen::Vector3d& center_mm() const { return center_mm_; }
  [[nodiscard]] double side_mm() const { return side_mm_; }
  [[nodiscard]] const Eigen::Matrix3d& R_base_cube() const { return R_base_cube_; }

  /// Vertex C<k>, k = 1..8 (base frame, mm).
  [[nodiscard]] Eigen::Vector3d vertex(int k) const;
  /// Diagonal plane 1..4 (1 = C1-C2-C7-C8, the common default).
  [[nodiscard]] DiagonalPlane plane(int number) const;
  /// P1..P5 on the given plane; fraction must lie in [0.08, 0.12] (ISO: (10 +/- 2) %).
  [[nodiscard]] CubePoses poses(int plane_number = 1, double fraction = 0.1) const;

  /// Flange position that puts a measuring point offset p_flange_mp_mm (flange frame) at p_mp_mm
  /// with flange orientation R_base_flange: p_flange = p_mp - R_base_flange * p_flange_mp.
  [[nodiscard]] static Eigen::Vector3d flange_position(const Eigen::Vector3d& p_mp_mm,
                                                       const Eigen::Matrix3d& R_base_flange,
                                                       const Eigen::Vector3d& p_flange_mp_mm);

 private:
  Eigen::Vector3d center_mm_;
  double side_mm_;
  Eigen::Matrix3d R_base_cube_;
};

}  // namespace cellbench::iso9283

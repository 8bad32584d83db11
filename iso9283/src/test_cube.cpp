#include "cellbench/iso9283/test_cube.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <string>

#include "cellbench/iso9283/iso9283_error.hpp"

namespace cellbench::iso9283 {
namespace {

// Sign pattern of C1..C8 in cube coordinates (see the class comment).
constexpr int kSigns[8][3] = {{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1},
                              {-1, -1, 1},  {1, -1, 1},  {1, 1, 1},  {-1, 1, 1}};
constexpr int kPlanes[4][4] = {{1, 2, 7, 8}, {2, 3, 8, 5}, {3, 4, 5, 6}, {4, 1, 6, 7}};

}  // namespace

TestCube::TestCube(const Eigen::Vector3d& center_mm, double side_mm,
                   const Eigen::Matrix3d& R_base_cube)
    : center_mm_(center_mm), side_mm_(side_mm), R_base_cube_(R_base_cube) {
  if (!center_mm.allFinite()) {
    throw Iso9283Error(Iso9283ErrorKind::kInvalidInput, "cube centre must be finite");
  }
  if (!std::isfinite(side_mm) || !(side_mm > 0.0)) {
    throw Iso9283Error(Iso9283ErrorKind::kInvalidInput,
                       "cube side length must be positive, got " + std::to_string(side_mm));
  }
  if (!R_base_cube.allFinite() ||
      !(R_base_cube.transpose() * R_base_cube).isApprox(Eigen::Matrix3d::Identity(), 1e-9) ||
      R_base_cube.determinant() < 0.0) {
    throw Iso9283Error(Iso9283ErrorKind::kInvalidInput,
                       "cube orientation is not a rotation matrix");
  }
}

Eigen::Vector3d TestCube::vertex(int k) const {
  if (k < 1 || k > 8) {
    throw Iso9283Error(Iso9283ErrorKind::kInvalidInput,
                       "cube vertex must be C1..C8, got C" + std::to_string(k));
  }
  const int* s = kSigns[k - 1];
  const Eigen::Vector3d local(s[0], s[1], s[2]);
  return center_mm_ + R_base_cube_ * (0.5 * side_mm_ * local);
}

DiagonalPlane TestCube::plane(int number) const {
  if (number < 1 || number > 4) {
    throw Iso9283Error(Iso9283ErrorKind::kInvalidInput,
                       "diagonal plane must be 1..4, got " + std::to_string(number));
  }
  DiagonalPlane p;
  p.number = number;
  for (int i = 0; i < 4; ++i) {
    const int id = kPlanes[number - 1][i];
    p.corner_ids[static_cast<std::size_t>(i)] = id;
    p.corners_mm[static_cast<std::size_t>(i)] = vertex(id);
    p.name += (i ? "-C" : "C") + std::to_string(id);
  }
  p.normal =
      (p.corners_mm[1] - p.corners_mm[0]).cross(p.corners_mm[3] - p.corners_mm[0]).normalized();
  return p;
}

CubePoses TestCube::poses(int plane_number, double fraction) const {
  if (!(fraction >= 0.08 && fraction <= 0.12)) {
    throw Iso9283Error(Iso9283ErrorKind::kInvalidInput,
                       "pose fraction must lie in [0.08, 0.12] (ISO 9283: (10 +/- 2) % of the "
                       "diagonal), got " +
                           std::to_string(fraction));
  }
  CubePoses out;
  out.plane = plane(plane_number);
  out.fraction = fraction;
  out.p_mm[0] = center_mm_;
  const double s = 1.0 - 2.0 * fraction;  // P1 -> corner is half a diagonal
  for (std::size_t k = 0; k < 4; ++k) {
    out.p_mm[k + 1] = center_mm_ + s * (out.plane.corners_mm[k] - center_mm_);
  }
  return out;
}

Eigen::Vector3d TestCube::flange_position(const Eigen::Vector3d& p_mp_mm,
                                          const Eigen::Matrix3d& R_base_flange,
                                          const Eigen::Vector3d& p_flange_mp_mm) {
  return p_mp_mm - R_base_flange * p_flange_mp_mm;
}

}  // namespace cellbench::iso9283

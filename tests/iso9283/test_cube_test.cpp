#include "cellbench/iso9283/test_cube.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "cellbench/iso9283/iso9283_error.hpp"
#include "cellbench/iso9283/orientation.hpp"

namespace cellbench::iso9283 {
namespace {

double coplanarity(const CubePoses& p) {
  // det[P3 - P2, P4 - P2, P5 - P2] = 0 for coplanar points (the known TypeScript bug gives a
  // regular tetrahedron with a large determinant); P1 must lie in the same plane too.
  Eigen::Matrix3d M;
  M << p.pose(3) - p.pose(2), p.pose(4) - p.pose(2), p.pose(5) - p.pose(2);
  return M.determinant();
}

TEST(TestCube, VerticesOfAnAxisAlignedCube) {
  const TestCube cube(Eigen::Vector3d(1000, 0, 500), 400);
  // h = 200: C1 = centre + (-h,-h,-h), C7 = centre + (h,h,h), C8 = centre + (-h,h,h).
  EXPECT_TRUE(cube.vertex(1).isApprox(Eigen::Vector3d(800, -200, 300)));
  EXPECT_TRUE(cube.vertex(3).isApprox(Eigen::Vector3d(1200, 200, 300)));
  EXPECT_TRUE(cube.vertex(7).isApprox(Eigen::Vector3d(1200, 200, 700)));
  EXPECT_TRUE(cube.vertex(8).isApprox(Eigen::Vector3d(800, 200, 700)));
  EXPECT_THROW((void)cube.vertex(0), Iso9283Error);
  EXPECT_THROW((void)cube.vertex(9), Iso9283Error);
}

TEST(TestCube, TheFourDiagonalPlanesContainTheirCornersAndTheCentre) {
  const TestCube cube(Eigen::Vector3d(0, 0, 0), 2);
  const char* names[4] = {"C1-C2-C7-C8", "C2-C3-C8-C5", "C3-C4-C5-C6", "C4-C1-C6-C7"};
  for (int n = 1; n <= 4; ++n) {
    const DiagonalPlane p = cube.plane(n);
    EXPECT_EQ(p.name, names[n - 1]);
    for (const auto& c : p.corners_mm) EXPECT_NEAR(p.normal.dot(c - cube.center_mm()), 0.0, 1e-12);
    // Cyclic order: an L x L*sqrt(2) rectangle whose diagonals are cube space diagonals.
    EXPECT_NEAR((p.corners_mm[1] - p.corners_mm[0]).norm(), 2.0, 1e-12);
    EXPECT_NEAR((p.corners_mm[2] - p.corners_mm[1]).norm(), 2.0 * std::sqrt(2.0), 1e-12);
    EXPECT_NEAR((p.corners_mm[2] - p.corners_mm[0]).norm(), 2.0 * std::sqrt(3.0), 1e-12);
  }
  // Plane 1 is y = z: normal +/-(0, 1, -1)/sqrt(2).
  EXPECT_NEAR(std::abs(cube.plane(1).normal.dot(Eigen::Vector3d(0, 1, -1).normalized())), 1.0,
              1e-12);
  EXPECT_THROW((void)cube.plane(5), Iso9283Error);
}

TEST(TestCube, PosesAreCoplanarOnOppositeDiagonalsAtTheFraction) {
  const TestCube cube(Eigen::Vector3d(0, 0, 0), 500);
  for (int n = 1; n <= 4; ++n) {
    for (double f : {0.08, 0.1, 0.12}) {
      const CubePoses p = cube.poses(n, f);
      EXPECT_NEAR(coplanarity(p), 0.0, 1e-6) << "plane " << n << " f " << f;
      for (int k = 1; k <= 5; ++k) EXPECT_NEAR(p.plane.normal.dot(p.pose(k)), 0.0, 1e-9);
      // P2/P4 on one diagonal through P1, P3/P5 on the other.
      EXPECT_NEAR((p.pose(2) + p.pose(4)).norm(), 0.0, 1e-9);
      EXPECT_NEAR((p.pose(3) + p.pose(5)).norm(), 0.0, 1e-9);
      EXPECT_GT((p.pose(2) - p.pose(3)).norm(), 1.0);
      // Distance from the corner = f * diagonal (L sqrt 3).
      EXPECT_NEAR((p.pose(2) - p.plane.corners_mm[0]).norm(), f * 500 * std::sqrt(3.0), 1e-9);
    }
  }
  // Nominal f = 0.1, axis aligned: each coordinate is +/-0.4 L; |P2P4| = 0.8 sqrt(3) L.
  const CubePoses p = cube.poses();
  EXPECT_TRUE(p.pose(2).isApprox(Eigen::Vector3d(-200, -200, -200)));
  EXPECT_TRUE(p.pose(4).isApprox(Eigen::Vector3d(200, 200, 200)));
  EXPECT_TRUE(p.pose(3).isApprox(Eigen::Vector3d(200, -200, -200)));
  EXPECT_NEAR((p.pose(2) - p.pose(4)).norm(), 0.8 * std::sqrt(3.0) * 500, 1e-9);
}

TEST(TestCube, TheKnownNonCoplanarLayoutFailsTheCoplanarityCheck) {
  // The public TypeScript layout (-k,-k,-0.4L), (k,k,-0.4L), (k,-k,0.4L), (-k,k,0.4L), k = 0.4 L.
  CubePoses bad;
  const double k = 0.4 * 500;
  bad.p_mm = {Eigen::Vector3d::Zero(), Eigen::Vector3d(-k, -k, -k), Eigen::Vector3d(k, k, -k),
              Eigen::Vector3d(k, -k, k), Eigen::Vector3d(-k, k, k)};
  EXPECT_GT(std::abs(coplanarity(bad)), 1e6);
}

TEST(TestCube, RotatedCubeKeepsItsGeometry) {
  const Eigen::Matrix3d R = rotation_from_kuka_abc_deg(Eigen::Vector3d(30, 10, -20));
  const TestCube cube(Eigen::Vector3d(100, 200, 300), 600, R);
  const CubePoses p = cube.poses(3, 0.11);
  EXPECT_NEAR(coplanarity(p), 0.0, 1e-5);
  EXPECT_NEAR((cube.vertex(7) - cube.vertex(1)).norm(), 600 * std::sqrt(3.0), 1e-9);
  EXPECT_TRUE((cube.vertex(2) - cube.vertex(1)).normalized().isApprox(R.col(0)));
}

TEST(TestCube, RejectsBadParameters) {
  EXPECT_THROW(TestCube(Eigen::Vector3d::Zero(), 0.0), Iso9283Error);
  EXPECT_THROW(TestCube(Eigen::Vector3d::Zero(), -1.0), Iso9283Error);
  EXPECT_THROW(TestCube(Eigen::Vector3d::Zero(), 1.0, 2.0 * Eigen::Matrix3d::Identity()),
               Iso9283Error);
  const TestCube cube(Eigen::Vector3d::Zero(), 100);
  EXPECT_THROW((void)cube.poses(1, 0.079), Iso9283Error);
  EXPECT_THROW((void)cube.poses(1, 0.121), Iso9283Error);
}

TEST(TestCube, FlangePositionForAMeasuringPointOffset) {
  // MP 100 mm along the tool z; tool z pointing down (rotation of 180 deg about base Y).
  const Eigen::Matrix3d R = rotation_from_kuka_abc_deg(Eigen::Vector3d(0, 180, 0));
  const Eigen::Vector3d f =
      TestCube::flange_position(Eigen::Vector3d(500, 0, 400), R, Eigen::Vector3d(0, 0, 100));
  EXPECT_TRUE(f.isApprox(Eigen::Vector3d(500, 0, 500), 1e-12));
}

}  // namespace
}  // namespace cellbench::iso9283

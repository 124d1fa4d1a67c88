#include "graspmap/object/mesh.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "graspmap/core/error.hpp"
#include "graspmap/object/mass_properties.hpp"
#include "test_helpers.hpp"

using namespace graspmap::object;
using graspmap::InputError;

TEST(MassProperties, TheUnitCubeHasVolumeOneAndAreaSix) {
  const TriangleMesh cube = transformed(makeBox({1, 1, 1}), Eigen::Matrix3d::Identity(), {0.5, 0.5, 0.5});
  const MassProperties mp = massProperties(cube);
  EXPECT_NEAR(mp.signed_volume, 1.0, 1e-12);
  EXPECT_EIGEN_NEAR(mp.center_of_mass, Eigen::Vector3d(0.5, 0.5, 0.5), 1e-12);
  EXPECT_NEAR(mp.area, 6.0, 1e-12);
}

TEST(MassProperties, ARigidMotionMovesTheCentreAndKeepsVolumeAndArea) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Vector3d t(0.3, -1.2, 2.5);
  const TriangleMesh box = transformed(makeBox({0.2, 0.05, 0.11}), R, t);
  const MassProperties mp = massProperties(box);
  EXPECT_NEAR(mp.signed_volume, 0.2 * 0.05 * 0.11, 1e-15);
  EXPECT_EIGEN_NEAR(mp.center_of_mass, t, 1e-12);
  EXPECT_NEAR(mp.area, 2 * (0.2 * 0.05 + 0.2 * 0.11 + 0.05 * 0.11), 1e-14);
}

TEST(MassProperties, SphereWithinPolyhedralBounds) {
  // An icosphere is inscribed in the sphere: its volume is below 4/3 pi r^3 and above the sphere
  // of the smallest face-centroid radius. Its centre of mass is the centre by symmetry.
  const double r = 0.04;
  const Eigen::Vector3d c(0.1, 0.2, -0.3);
  const TriangleMesh s = transformed(makeSphere(r, 4), Eigen::Matrix3d::Identity(), c);
  const MassProperties mp = massProperties(s);
  double rin = r;
  for (std::size_t f = 0; f < s.faces.size(); ++f) {
    const Eigen::Vector3d m = (s.vertices[s.faces[f][0]] + s.vertices[s.faces[f][1]] + s.vertices[s.faces[f][2]]) / 3.0;
    rin = std::min(rin, (m - c).norm());
  }
  EXPECT_LT(mp.signed_volume, 4.0 / 3.0 * std::numbers::pi * r * r * r);
  EXPECT_GT(mp.signed_volume, 4.0 / 3.0 * std::numbers::pi * rin * rin * rin);
  EXPECT_NEAR(mp.signed_volume / (4.0 / 3.0 * std::numbers::pi * r * r * r), 1.0, 5e-3);
  EXPECT_EIGEN_NEAR(mp.center_of_mass, c, 1e-12);
}

TEST(MassProperties, InvertedOrientationGivesNegativeVolume) {
  TriangleMesh box = makeBox({1, 2, 3});
  flipFaces(box);
  EXPECT_NEAR(massProperties(box).signed_volume, -6.0, 1e-12);
}

TEST(Topology, ClosedPrimitivesAreWatertight) {
  for (const TriangleMesh& m : {makeBox({1, 1, 1}), makeCylinder(0.04, 0.12, 32), makeSphere(1.0, 2)}) {
    const MeshTopology t = analyseTopology(m);
    EXPECT_TRUE(t.watertight());
    EXPECT_EQ(t.components, 1u);
  }
}

TEST(Topology, OpenMeshHasBoundary) {
  TriangleMesh box = makeBox({1, 1, 1});
  box.faces.pop_back();
  box.faces.pop_back();  // one quad removed
  const MeshTopology t = analyseTopology(box);
  EXPECT_FALSE(t.watertight());
  EXPECT_EQ(t.boundary_edges, 4u);
}

TEST(Topology, AFlippedFaceMakesThreeInconsistentEdges) {
  TriangleMesh box = makeBox({1, 1, 1});
  std::swap(box.faces[0][1], box.faces[0][2]);
  const MeshTopology t = analyseTopology(box);
  EXPECT_FALSE(t.watertight());
  EXPECT_EQ(t.inconsistent_edges, 3u);
}

TEST(Topology, TwoDisjointBoxesAreTwoComponents) {
  TriangleMesh a = makeBox({1, 1, 1});
  const TriangleMesh b = transformed(makeBox({1, 1, 1}), Eigen::Matrix3d::Identity(), {5, 0, 0});
  const auto base = static_cast<std::uint32_t>(a.vertices.size());
  a.vertices.insert(a.vertices.end(), b.vertices.begin(), b.vertices.end());
  for (auto f : b.faces) a.faces.push_back({f[0] + base, f[1] + base, f[2] + base});
  const MeshTopology t = analyseTopology(a);
  EXPECT_TRUE(t.watertight());
  EXPECT_EQ(t.components, 2u);
  EXPECT_NEAR(massProperties(a).signed_volume, 2.0, 1e-12);
}

TEST(Weld, TriangleSoupBecomesClosed) {
  const TriangleMesh box = makeBox({1, 1, 1});
  TriangleMesh soup;
  for (const auto& f : box.faces) {
    const auto base = static_cast<std::uint32_t>(soup.vertices.size());
    for (auto v : f) soup.vertices.push_back(box.vertices[v]);
    soup.faces.push_back({base, base + 1, base + 2});
  }
  EXPECT_FALSE(analyseTopology(soup).watertight());
  const TriangleMesh welded = weldVertices(soup);
  EXPECT_EQ(welded.vertices.size(), 8u);
  EXPECT_TRUE(analyseTopology(welded).watertight());
}

TEST(ValidateMesh, RejectsBadInput) {
  EXPECT_THROW_MSG(validateMesh(TriangleMesh{}, "empty.obj"), InputError, "empty.obj: empty mesh");
  TriangleMesh nan = makeBox({1, 1, 1});
  nan.vertices[3].y() = std::nan("");
  EXPECT_THROW_MSG(validateMesh(nan, "nan.obj"), InputError, "vertex 3 has a non-finite coordinate");
  TriangleMesh flat;
  flat.vertices = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  flat.faces = {{0, 1, 2}};
  EXPECT_THROW_MSG(validateMesh(flat, "flat.obj"), InputError, "every face has zero area");
  TriangleMesh bad_index = makeBox({1, 1, 1});
  bad_index.faces[0][0] = 99;
  EXPECT_THROW_MSG(validateMesh(bad_index, "idx.obj"), InputError, "references vertex 99");
}

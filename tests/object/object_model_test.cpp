#include "graspmap/object/object_model.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "graspmap/core/error.hpp"
#include "shapes.hpp"
#include "test_helpers.hpp"

using namespace graspmap::object;
using graspmap::InputError;

TEST(ObjectModel, ARotatedBoxHasItsClosedFormVolumeAndCentreOfMass) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d t(0.1, 0.2, 0.3);
  const ObjectModel m = buildObjectModel(transformed(makeBox({0.06, 0.04, 0.1}), R, t), "box", {});
  EXPECT_TRUE(m.watertight);
  ASSERT_TRUE(m.volume.has_value());
  EXPECT_NEAR(*m.volume, 0.06 * 0.04 * 0.1, 1e-15);
  EXPECT_EIGEN_NEAR(m.center_of_mass, t, 1e-12);
  EXPECT_EQ(m.center_of_mass_method, "solid");
  EXPECT_EQ(m.self_intersections, 0u);
  // Torque scale: the farthest sample is at most the half-diagonal away.
  const double half_diag = 0.5 * std::sqrt(0.06 * 0.06 + 0.04 * 0.04 + 0.1 * 0.1);
  EXPECT_LE(m.torque_scale, half_diag + 1e-12);
  EXPECT_GT(m.torque_scale, half_diag - 0.004);
  EXPECT_TRUE(m.inside(t));
  EXPECT_FALSE(m.inside(t + Eigen::Vector3d(0, 0, 0.051)));
  EXPECT_NEAR(m.signedDistance(t), -0.02, 1e-12);
  EXPECT_NEAR(m.signedDistance(t + Eigen::Vector3d(0, 0, 0.06)), 0.01, 1e-12);
}

TEST(ObjectModel, ScaleConvertsMillimetres) {
  ObjectOptions opt;
  opt.scale = 0.001;
  const ObjectModel m = buildObjectModel(makeBox({60, 60, 60}), "box_mm", opt);
  EXPECT_NEAR(*m.volume, 0.06 * 0.06 * 0.06, 1e-15);
  EXPECT_TRUE(m.warnings.empty());
}

TEST(ObjectModel, WarnsWhenLargerThanTwoMetres) {
  ObjectOptions opt;
  opt.sampling.spacing = 0.5;
  const ObjectModel m = buildObjectModel(makeBox({3, 1, 1}), "huge", opt);
  ASSERT_FALSE(m.warnings.empty());
  EXPECT_NE(m.warnings.back().find("are the units right"), std::string::npos);
}

TEST(ObjectModel, InvertedMeshIsFlipped) {
  TriangleMesh box = makeBox({0.1, 0.1, 0.1});
  flipFaces(box);
  const ObjectModel m = buildObjectModel(box, "inverted", {});
  EXPECT_TRUE(m.orientation_flipped);
  EXPECT_GT(*m.volume, 0.0);
  for (std::size_t i = 0; i < m.samples.size(); ++i) EXPECT_GT(m.samples.normals[i].dot(m.samples.points[i]), 0.0);
}

TEST(ObjectModel, OpenMeshReportedNotWatertight) {
  TriangleMesh box = makeBox({0.1, 0.1, 0.1});
  box.faces.resize(10);
  const ObjectModel m = buildObjectModel(box, "open", {});
  EXPECT_FALSE(m.watertight);
  EXPECT_FALSE(m.volume.has_value());
  EXPECT_EQ(m.center_of_mass_method, "surface");
  EXPECT_THROW_MSG((void)m.inside(Eigen::Vector3d::Zero()), InputError, "needs a closed (watertight) mesh");
  bool warned = false;
  for (const auto& w : m.warnings) warned |= w.find("not watertight") != std::string::npos;
  EXPECT_TRUE(warned);
}

TEST(ObjectModel, OverlappingBoxesAreReportedAsSelfIntersecting) {
  // Two overlapping boxes in one mesh: closed, two parts, intersecting.
  TriangleMesh a = makeBox({0.1, 0.1, 0.1});
  const TriangleMesh b = transformed(makeBox({0.1, 0.1, 0.1}), Eigen::Matrix3d::Identity(), {0.05, 0.03, 0.02});
  const auto base = static_cast<std::uint32_t>(a.vertices.size());
  a.vertices.insert(a.vertices.end(), b.vertices.begin(), b.vertices.end());
  for (auto f : b.faces) a.faces.push_back({f[0] + base, f[1] + base, f[2] + base});
  const ObjectModel m = buildObjectModel(a, "overlap", {});
  EXPECT_GT(m.self_intersections, 0u);
  EXPECT_EQ(m.topology->components, 2u);
}

TEST(ObjectModel, ATorusHoleIsOutsideAndItsTubeInside) {
  const ObjectModel m = buildObjectModel(graspmap::test::makeTorus(0.05, 0.015), "torus", {});
  EXPECT_TRUE(m.watertight);
  EXPECT_TRUE(m.inside({0.05, 0, 0}));
  EXPECT_FALSE(m.inside({0, 0, 0}));  // the hole
  EXPECT_EIGEN_NEAR(m.center_of_mass, Eigen::Vector3d::Zero(), 1e-12);
  // The inscribed cylinder lives in the *filled* slices (a mug's cavity counts as inside, see
  // docs/object-model.md), so the hole is filled: R < r_c <= R + r.
  EXPECT_GT(m.cylinder.radius, 0.05);
  EXPECT_LE(m.cylinder.radius, 0.065);
}

TEST(ObjectModel, RejectsBadOptions) {
  ObjectOptions opt;
  opt.scale = -1;
  EXPECT_THROW_MSG(buildObjectModel(makeBox({1, 1, 1}), "b", opt), InputError, "scale = -1: must be");
  opt = {};
  opt.gravity = Eigen::Vector3d::Zero();
  EXPECT_THROW_MSG(buildObjectModel(makeBox({1, 1, 1}), "b", opt), InputError, "gravity");
  opt = {};
  opt.sampling.spacing = std::nan("");
  EXPECT_THROW_MSG(buildObjectModel(makeBox({1, 1, 1}), "b", opt), InputError, "spacing");
}

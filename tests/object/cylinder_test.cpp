#include "graspmap/object/cylinder.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "graspmap/object/sampling.hpp"

using namespace graspmap::object;

TEST(InscribedCylinder, OfACylinderMeshIsTheCylinder) {
  // A 64-gon prism of circumradius R: the largest axis-centred disk inside has radius R cos(pi/64),
  // sampled at azimuth bin centres it lies in [R cos(pi/64), R]; the caps are exact.
  const double R = 0.04, H = 0.12;
  const TriangleMesh m = makeCylinder(R, H, 64);
  const InscribedCylinder c = inscribedCylinder(m, Eigen::Vector3d::Zero(), {0, 0, -1});
  EXPECT_GE(c.radius, R * std::cos(std::numbers::pi / 64) - 1e-12);
  EXPECT_LE(c.radius, R + 1e-12);
  EXPECT_NEAR(c.h_top, H / 2, 1e-12);
  EXPECT_NEAR(c.h_bottom, H / 2, 1e-12);
}

TEST(InscribedCylinder, OffCentreMassAndTiltedGravity) {
  // The same cylinder lying along x, gravity along +x, centre of mass 0.02 m towards -x:
  // top (towards -g = -x) is 0.04 away, bottom 0.08.
  const double R = 0.03, H = 0.12;
  const Eigen::Matrix3d Rot = Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const TriangleMesh m = transformed(makeCylinder(R, H, 128), Rot, {0.5, 0.2, 0.1});
  const InscribedCylinder c = inscribedCylinder(m, Eigen::Vector3d(0.48, 0.2, 0.1), {1, 0, 0});
  EXPECT_NEAR(c.h_top, 0.04, 1e-12);
  EXPECT_NEAR(c.h_bottom, 0.08, 1e-12);
  EXPECT_GE(c.radius, R * std::cos(std::numbers::pi / 128) - 1e-12);
  EXPECT_LE(c.radius, R + 1e-12);
}

TEST(InscribedCylinder, SphereGivesMaximumVolumeCylinder) {
  // Largest cylinder in a sphere of radius a: r = a sqrt(2/3), half-height a / sqrt(3).
  const double a = 0.05;
  const InscribedCylinder c = inscribedCylinder(makeSphere(a, 5), Eigen::Vector3d::Zero(), {0, 0, -1});
  EXPECT_NEAR(c.radius, a * std::sqrt(2.0 / 3.0), 0.01 * a);
  EXPECT_NEAR(c.h_top, a / std::sqrt(3.0), 0.02 * a);
  EXPECT_NEAR(c.h_bottom, a / std::sqrt(3.0), 0.02 * a);
}

TEST(InscribedCylinder, FromPointsAgreesWithMesh) {
  const TriangleMesh m = makeCylinder(0.04, 0.12, 64);
  const SurfaceSamples s = sampleSurface(m, {0.002, 1, 24});
  const InscribedCylinder c = inscribedCylinder(s.points, Eigen::Vector3d::Zero(), {0, 0, -1});
  EXPECT_NEAR(c.radius, 0.04, 0.002);
  EXPECT_NEAR(c.h_top, 0.06, 0.003);
  EXPECT_NEAR(c.h_bottom, 0.06, 0.003);
}

TEST(InscribedCylinder, AxisMissingTheObjectGivesZeroRadius) {
  // Centre of mass of a torus lies in its hole.
  TriangleMesh ring = makeCylinder(0.01, 0.02, 32);
  ring = transformed(ring, Eigen::Matrix3d::Identity(), {0.05, 0, 0});
  const InscribedCylinder c = inscribedCylinder(ring, Eigen::Vector3d::Zero(), {0, 0, -1});
  EXPECT_EQ(c.radius, 0.0);
}

// The exact capsule-against-triangles test of the phalanges (lib/collision/capsule_mesh.hpp).
#include "capsule_mesh.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <utility>

#include "graspmap/collision/hand_collision.hpp"
#include "graspmap/core/random.hpp"
#include "graspmap/io/object_io.hpp"
#include "graspmap/object/object_model.hpp"

using namespace graspmap;
using collision::detail::pointTriangleDistanceSquared;
using collision::detail::segmentTriangleDistanceSquared;
using collision::detail::TriangleTree;

namespace {

Eigen::Vector3d randomPoint(SplitMix64& rng, double scale) {
  return scale * Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal());
}

/// Distance between the segment and the triangle by dense sampling of both (an upper bound that
/// is within the sampling's resolution of the true distance).
double sampledDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& q, const Eigen::Vector3d& a,
                       const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  constexpr int kS = 60, kT = 40;
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= kT; ++i)
    for (int j = 0; i + j <= kT; ++j) {
      const Eigen::Vector3d x = a + (b - a) * (i / double(kT)) + (c - a) * (j / double(kT));
      for (int k = 0; k <= kS; ++k) best = std::min(best, (p + (q - p) * (k / double(kS)) - x).norm());
    }
  return best;
}

const object::ObjectModel& mug() {
  static const object::ObjectModel m = [] {
    object::ObjectOptions o;
    o.sampling.spacing = 0.006;
    return io::loadObject(std::string(GRASPMAP_SOURCE_DIR) + "/meshes/025_mug.ply", o);
  }();
  return m;
}

/// A random segment near the mug's surface: its start within about `spread` of a random sample,
/// its axis about 2 cm long.
std::pair<Eigen::Vector3d, Eigen::Vector3d> segmentNearTheMug(SplitMix64& rng, double spread) {
  const auto& s = mug().samples.points[rng.next() % mug().samples.size()];
  const Eigen::Vector3d p = s + randomPoint(rng, spread);
  return {p, p + randomPoint(rng, 0.02)};
}

double bruteDistance(const object::TriangleMesh& mesh, const Eigen::Vector3d& p, const Eigen::Vector3d& q) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& f : mesh.faces)
    best = std::min(
        best, segmentTriangleDistanceSquared(p, q, mesh.vertices[f[0]], mesh.vertices[f[1]], mesh.vertices[f[2]]));
  return std::sqrt(best);
}

}  // namespace

// Closed forms on the triangle (0,0,0), (1,0,0), (0,1,0): above the face, beyond a vertex, beside
// an edge, and a segment piercing the face.
TEST(CapsuleMesh, PointAndSegmentDistancesToATriangleInClosedForm) {
  const Eigen::Vector3d a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  EXPECT_DOUBLE_EQ(pointTriangleDistanceSquared({0.2, 0.3, 0.5}, a, b, c), 0.25);
  EXPECT_DOUBLE_EQ(pointTriangleDistanceSquared({2, 0, 0}, a, b, c), 1.0);                        // vertex b
  EXPECT_DOUBLE_EQ(pointTriangleDistanceSquared({-1, -1, 0}, a, b, c), 2.0);                      // vertex a
  EXPECT_NEAR(pointTriangleDistanceSquared({1, 1, 0}, a, b, c), 0.5, 1e-15);                      // edge bc
  EXPECT_DOUBLE_EQ(pointTriangleDistanceSquared({0.5, -0.25, 0}, a, b, c), 0.0625);               // edge ab
  EXPECT_DOUBLE_EQ(segmentTriangleDistanceSquared({0.2, 0.2, -1}, {0.2, 0.2, 1}, a, b, c), 0.0);  // pierces
  EXPECT_DOUBLE_EQ(segmentTriangleDistanceSquared({0.2, 0.2, 0.5}, {0.2, 0.2, 1}, a, b, c), 0.25);
  // Parallel to the face above edge ab's outside: the edge is nearest.
  EXPECT_NEAR(segmentTriangleDistanceSquared({-1, -0.3, 0.4}, {2, -0.3, 0.4}, a, b, c), 0.25, 1e-15);
  // A degenerate (zero-area) triangle is its edges.
  EXPECT_DOUBLE_EQ(pointTriangleDistanceSquared({0.5, 1, 0}, a, b, {2, 0, 0}), 1.0);
}

// Random segments and triangles: the distance is never above the densely sampled one and within
// the sampling's resolution of it.
TEST(CapsuleMesh, SegmentTriangleDistanceMatchesDenseSampling) {
  SplitMix64 rng(11);
  for (int t = 0; t < 150; ++t) {
    const Eigen::Vector3d a = randomPoint(rng, 1), b = randomPoint(rng, 1), c = randomPoint(rng, 1);
    const Eigen::Vector3d p = randomPoint(rng, 1), q = t % 9 == 0 ? p : randomPoint(rng, 1);
    const double d = std::sqrt(segmentTriangleDistanceSquared(p, q, a, b, c));
    const double s = sampledDistance(p, q, a, b, c);
    EXPECT_LE(d, s + 1e-12) << t;
    EXPECT_GE(d, s - 0.15) << t;  // the sampling's resolution on unit-sized shapes
  }
}

// The tree against the brute force over all 16,384 triangles of the YCB mug, on random capsules
// near the surface and on capsules whose radius is the exact distance plus or minus 1e-9 m: the
// same answer, and the decision flips exactly at the distance.
TEST(CapsuleMesh, TreeEqualsBruteForceOnTheMugToTheNanometre) {
  const auto& m = mug();
  ASSERT_TRUE(m.mesh.has_value());
  const object::TriangleMesh& mesh = *m.mesh;
  const TriangleTree tree(mesh.vertices, mesh.faces);
  SplitMix64 rng(13);
  int hits = 0;
  for (int t = 0; t < 300; ++t) {
    const auto [p, q] = segmentNearTheMug(rng, 0.01);
    const double d = bruteDistance(mesh, p, q);
    const double r = 0.003 + 0.01 * rng.uniform();
    EXPECT_EQ(tree.anyWithin(p, q, r), d <= r) << t;
    EXPECT_TRUE(tree.anyWithin(p, q, d + 1e-9)) << t;
    EXPECT_TRUE(d <= 2e-9 || !tree.anyWithin(p, q, d - 1e-9)) << t;
    hits += d <= r ? 1 : 0;
  }
  EXPECT_GT(hits, 30);  // both outcomes occur
  EXPECT_LT(hits, 270);
}

// An independent oracle, FCL's capsule-mesh distance (capsuleClearance when the capsule is
// clear): it equals the exact distance minus the radius to FCL's own accuracy (its GJK stops a few
// micrometres short: measured 1-4 um above the exact distance at 7 mm), and never lies below it.
TEST(CapsuleMesh, ClearCapsulesHaveFclsDistance) {
  const auto& m = mug();
  const collision::ObjectCollider c(m);
  const object::TriangleMesh& mesh = *m.mesh;
  SplitMix64 rng(17);
  int clear = 0;
  for (int t = 0; t < 200; ++t) {
    const auto [p, q] = segmentNearTheMug(rng, 0.012);
    const double r = 0.002 + 0.004 * rng.uniform();
    if (c.capsuleHitsExact(p, q, r)) continue;
    ++clear;
    const double fcl = c.capsuleClearance(p, q, r), exact = bruteDistance(mesh, p, q) - r;
    EXPECT_NEAR(fcl, exact, 1e-5) << t;
    EXPECT_GE(fcl, exact - 1e-9) << t;
  }
  EXPECT_GT(clear, 50);
}

// The fine field's node values: the tree's capped point distance equals CGAL's exact point-mesh
// distance (an independent implementation) to round-off, capped.
TEST(CapsuleMesh, CappedPointDistanceEqualsCgalsDistance) {
  const auto& m = mug();
  ASSERT_NE(m.distance, nullptr);
  const TriangleTree tree(m.mesh->vertices, m.mesh->faces);
  SplitMix64 rng(23);
  int capped = 0;
  for (int t = 0; t < 500; ++t) {
    const auto& s = m.samples.points[rng.next() % m.samples.size()];
    const Eigen::Vector3d p = s + randomPoint(rng, 0.015);
    const double exact = m.distance->distance(p);
    EXPECT_NEAR(tree.distanceCapped(p, 0.02), std::min(exact, 0.02), 1e-12) << t;
    EXPECT_NEAR(tree.distanceCapped(p, std::numeric_limits<double>::infinity()), exact, 1e-12) << t;
    capped += exact > 0.02 ? 1 : 0;
  }
  EXPECT_GT(capped, 10);  // the cap is reached, and not everywhere
  EXPECT_LT(capped, 450);
}

// The ICR's own 6-D hull (lib/grasp/hull6) against qhull "Qt": the same supporting planes and the
// same vertices, on random clouds, on grasps' primitive wrenches (8 coplanar points per contact) and
// on a cube (32 vertices per facet); lower-dimensional input is refused.
#include "hull6.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "graspmap/core/random.hpp"
#include "graspmap/grasp/wrench.hpp"
#include "qhull_epsilon.hpp"

using namespace graspmap;
using namespace graspmap::grasp;

namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;

/// Every plane of `a` is a plane of `b` (normal and distance within tolerance).
bool planesIn(const std::vector<detail::HullFacet>& a, const std::vector<detail::HullFacet>& b, double tol) {
  for (const auto& f : a) {
    bool found = false;
    for (const auto& g : b)
      found = found || ((f.normal - g.normal).norm() < tol && std::abs(f.distance - g.distance) < tol);
    if (!found) return false;
  }
  return true;
}

std::set<int> vertexSet(const std::vector<detail::HullFacet>& fs) {
  std::set<int> v;
  for (const auto& f : fs) v.insert(f.vertices.begin(), f.vertices.end());
  return v;
}

void expectSameHull(const WrenchSet& W, const std::string& what) {
  std::vector<detail::HullFacet> own;
  detail::Hull6Stats st;
  ASSERT_TRUE(detail::hull6(W, own, &st)) << what << ": " << (st.failure ? st.failure : "");
  const std::vector<detail::HullFacet> ref = detail::qhullFacets(W);
  ASSERT_FALSE(ref.empty()) << what;
  EXPECT_TRUE(planesIn(own, ref, 1e-9)) << what;
  EXPECT_TRUE(planesIn(ref, own, 1e-9)) << what;
  EXPECT_EQ(vertexSet(own), vertexSet(ref)) << what;
  // Every facet is a supporting plane through its own vertices.
  for (const auto& f : own) {
    EXPECT_NEAR(f.normal.norm(), 1.0, 1e-12);
    for (const int v : f.vertices) EXPECT_NEAR(f.normal.dot(W.col(v)), f.distance, 1e-12) << what;
    for (Eigen::Index i = 0; i < W.cols(); ++i) EXPECT_LE(f.normal.dot(W.col(i)), f.distance + 1e-10) << what;
  }
}

}  // namespace

TEST(Hull6, RandomCloudsGiveQhullsFacets) {
  SplitMix64 rng(7);
  for (int t = 0; t < 40; ++t) {
    const int n = 8 + t % 25;
    WrenchSet W(6, n);
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < 6; ++k) W(k, i) = rng.normal();
    expectSameHull(W, "cloud " + std::to_string(t));
  }
}

TEST(Hull6, GraspWrenchesGiveQhullsFacetsAndVertices) {
  // Contacts on an ellipsoid: each contact's 8 primitive wrenches lie on one ellipse in a 2-D plane.
  SplitMix64 rng(11);
  const Eigen::Vector3d ax(0.05, 0.03, 0.04);
  int tested = 0;
  for (int t = 0; t < 2000 && tested < 150; ++t) {
    const int contacts = 3 + t % 2;
    std::vector<Contact> cs;
    for (int c = 0; c < contacts; ++c) {
      Eigen::Vector3d d(rng.normal(), rng.normal(), rng.normal());
      d.normalize();
      cs.push_back({d.cwiseProduct(ax), d.cwiseQuotient(ax).normalized()});
    }
    const WrenchSet W = primitiveWrenches(cs, {0.5, t % 3 == 0 ? 4 : 8}, Eigen::Vector3d::Zero(), 0.05);
    if (forceClosure(W) != FcStatus::ForceClosure) continue;
    expectSameHull(W, "grasp " + std::to_string(t));
    ++tested;
  }
  EXPECT_EQ(tested, 150);
}

TEST(Hull6, CubeCornersGiveTheTwelvePlanesOrAnHonestRefusal) {
  WrenchSet W(6, 64);
  for (int i = 0; i < 64; ++i)
    for (int k = 0; k < 6; ++k) W(k, i) = (i >> k) & 1 ? 1.0 : -1.0;
  std::vector<detail::HullFacet> own;
  detail::Hull6Stats st;
  if (!detail::hull6(W, own, &st)) {
    EXPECT_NE(st.failure, nullptr);  // the caller falls back to qhull
    return;
  }
  std::set<std::pair<int, int>> planes;  // (axis, sign)
  for (const auto& f : own) {
    Eigen::Index k = 0;
    f.normal.cwiseAbs().maxCoeff(&k);
    EXPECT_NEAR(std::abs(f.normal[k]), 1.0, 1e-12);
    EXPECT_NEAR(f.distance, 1.0, 1e-12);
    planes.insert({static_cast<int>(k), f.normal[k] > 0 ? 1 : -1});
  }
  EXPECT_EQ(planes.size(), 12u);
  EXPECT_EQ(vertexSet(own).size(), 64u);
}

TEST(Hull6, LowerDimensionalPointsAreRefused) {
  SplitMix64 rng(3);
  WrenchSet W(6, 20);
  for (int i = 0; i < 20; ++i) {
    for (int k = 0; k < 5; ++k) W(k, i) = rng.normal();
    W(5, i) = 0.25 * W(0, i) - W(3, i);  // every point in one hyperplane through the origin
  }
  std::vector<detail::HullFacet> own;
  detail::Hull6Stats st;
  EXPECT_FALSE(detail::hull6(W, own, &st));
  ASSERT_NE(st.failure, nullptr);
  EXPECT_STREQ(st.failure, "the points span fewer than 6 dimensions");
  EXPECT_TRUE(own.empty());
  EXPECT_FALSE(detail::hull6(WrenchSet(6, 5), own, &st));  // fewer than 7 points
}

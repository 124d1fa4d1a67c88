#include "graspmap/collision/hand_collision.hpp"

#include <gtest/gtest.h>

#include "graspmap/core/random.hpp"
#include "graspmap/hand/kinematics.hpp"
#include "graspmap/io/object_io.hpp"
#include "graspmap/object/object_model.hpp"
#include "hand_fixtures.hpp"
#include "test_helpers.hpp"

using namespace graspmap;
using collision::ObjectCollider;

namespace {

object::ObjectModel boxObject(const Eigen::Vector3d& size, double spacing = 0.004) {
  object::ObjectOptions o;
  o.sampling.spacing = spacing;
  return object::buildObjectModel(object::makeBox(size), "box", o);
}

const object::ObjectModel& cube() {
  static const object::ObjectModel m = boxObject({0.1, 0.1, 0.1});
  return m;
}

Eigen::Isometry3d boxPose(const Eigen::Vector3d& t, const Eigen::Quaterniond& q = Eigen::Quaterniond::Identity()) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = q.toRotationMatrix();
  T.translation() = t;
  return T;
}

}  // namespace

// Closed form: the cube's top face is z = 0.05. A part whose lowest point lies 0.1 mm above it is
// clear, 0.1 mm below it hits; the grid-filtered and the exact tests agree.
TEST(Collision, PartsAgainstACubeFace) {
  const ObjectCollider c(cube());
  const double r = 0.009, d = 1e-4;
  for (double s : {-1.0, 1.0}) {
    const double z = 0.05 + r + s * d;
    const bool hit = s < 0;
    EXPECT_EQ(c.capsuleHits({-0.02, 0.0, z}, {0.02, 0.01, z}, r), hit) << s;
    EXPECT_EQ(c.capsuleHitsExact({-0.02, 0.0, z}, {0.02, 0.01, z}, r), hit) << s;
    EXPECT_EQ(c.sphereHits({0.01, 0.02, z}, r), hit) << s;
    EXPECT_EQ(c.sphereHitsExact({0.01, 0.02, z}, r), hit) << s;
    const Eigen::Vector3d half(0.02, 0.05, 0.045);
    EXPECT_EQ(c.boxHits(boxPose({0.0, 0.0, 0.05 + half.z() + s * d}), half), hit) << s;
    EXPECT_EQ(c.boxHitsExact(boxPose({0.0, 0.0, 0.05 + half.z() + s * d}), half), hit) << s;
  }
  // Clearances: 5 mm above the face.
  EXPECT_NEAR(c.sphereClearance({0.0, 0.0, 0.05 + r + 0.005}, r), 0.005, 1e-9);
  EXPECT_NEAR(c.capsuleClearance({-0.02, 0.0, 0.05 + r + 0.005}, {0.02, 0.0, 0.05 + r + 0.005}, r), 0.005, 1e-6);
  EXPECT_NEAR(c.boxClearance(boxPose({0.0, 0.0, 0.05 + 0.01 + 0.005}), {0.01, 0.01, 0.01}), 0.005, 1e-6);
  // 3 mm into the face: the capsule's depth.
  EXPECT_NEAR(c.capsuleClearance({-0.02, 0.0, 0.05 + r - 0.003}, {0.02, 0.0, 0.05 + r - 0.003}, r), -0.003, 3e-4);
}

// A part wholly inside the solid touches no triangle: the inside test catches it.
TEST(Collision, PartsBuriedInTheSolidHit) {
  const ObjectCollider c(cube());
  EXPECT_TRUE(c.capsuleHitsExact({-0.01, 0, 0}, {0.01, 0, 0}, 0.005));
  EXPECT_TRUE(c.capsuleHits({-0.01, 0, 0}, {0.01, 0, 0}, 0.005));
  EXPECT_TRUE(c.boxHitsExact(boxPose({0, 0, 0}), {0.01, 0.01, 0.01}));
  EXPECT_TRUE(c.sphereHitsExact({0, 0, 0}, 0.002));
  EXPECT_LT(c.sphereClearance({0, 0, 0}, 0.002), -0.05);
}

// A 1 mm wall pierced by a capsule: no point of the capsule's axis is within the grid's reach of
// deciding, the exact test sees it.
TEST(Collision, ThinWallIsSeen) {
  const object::ObjectModel plate = boxObject({0.1, 0.1, 0.001}, 0.003);
  ASSERT_TRUE(plate.watertight);
  const ObjectCollider c(plate);
  EXPECT_TRUE(c.capsuleHits({0.0, 0.0, -0.03}, {0.0, 0.0, 0.03}, 0.004));
  EXPECT_TRUE(c.capsuleHitsExact({0.0, 0.0, -0.03}, {0.0, 0.0, 0.03}, 0.004));
  // A box straddling the plate (the plate passes through its middle).
  EXPECT_TRUE(c.boxHits(boxPose({0.0, 0.0, 0.0}), {0.01, 0.01, 0.01}));
  // Beside the plate's edge: clear.
  EXPECT_FALSE(c.capsuleHits({0.06, 0.0, -0.03}, {0.06, 0.0, 0.03}, 0.004));
}

namespace {
/// The YCB mug sampled at 6 mm, loaded once for the tests against its surface.
const object::ObjectModel& mug6mm() {
  static const object::ObjectModel mug = [] {
    object::ObjectOptions o;
    o.sampling.spacing = 0.006;
    return io::loadObject(std::string(GRASPMAP_SOURCE_DIR) + "/meshes/025_mug.ply", o);
  }();
  return mug;
}
}  // namespace

// The grid pre-filter only decides where it is sure: on random parts near the YCB mug's surface
// (thin walls, the handle) the filtered test equals the exact one.
TEST(Collision, GridFilterEqualsTheExactTestOnTheMug) {
  const object::ObjectModel& mug = mug6mm();
  ASSERT_TRUE(mug.watertight);
  const ObjectCollider c(mug);
  SplitMix64 rng(3);
  int hits = 0, n = 0;
  for (int t = 0; t < 400; ++t) {
    const auto& s = mug.samples.points[rng.next() % mug.samples.size()];
    const Eigen::Vector3d p = s + 0.02 * Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal());
    const Eigen::Vector3d d = Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()).normalized() * (0.01 + 0.04 * rng.uniform());
    const double r = 0.003 + 0.01 * rng.uniform();
    const bool cap = c.capsuleHits(p, p + d, r);
    EXPECT_EQ(cap, c.capsuleHitsExact(p, p + d, r)) << t;
    EXPECT_EQ(c.sphereHits(p, r), c.sphereHitsExact(p, r)) << t;
    const Eigen::Quaterniond q = Eigen::Quaterniond(rng.normal(), rng.normal(), rng.normal(), rng.normal()).normalized();
    const Eigen::Vector3d half(0.005 + 0.02 * rng.uniform(), 0.005 + 0.05 * rng.uniform(), 0.005 + 0.045 * rng.uniform());
    EXPECT_EQ(c.boxHits(boxPose(p, q), half), c.boxHitsExact(boxPose(p, q), half)) << t;
    hits += cap ? 1 : 0;
    ++n;
  }
  // Both outcomes occur (the test can fail either way).
  EXPECT_GT(hits, n / 10);
  EXPECT_LT(hits, n - n / 10);
}

// linksCertainlyHit() only says "hit" where the exact test agrees: on random link capsules near the
// mug (three a set, as a finger's phalanges), whenever it answers true the exact test finds a
// capsule that meets the object, and it catches most of the sets that do.
TEST(Collision, QuickLinkHitsAreExactHits) {
  const object::ObjectModel& mug = mug6mm();
  const ObjectCollider c(mug);
  SplitMix64 rng(29);
  int hit_sets = 0, quick = 0;
  for (int t = 0; t < 600; ++t) {
    std::vector<collision::Part> parts;
    bool exact = false;
    Eigen::Vector3d p = mug.samples.points[rng.next() % mug.samples.size()] +
                        0.015 * Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal());
    for (int k = 0; k < 3; ++k) {
      collision::Part part;
      part.kind = collision::PartKind::Link;
      part.finger = 1;
      part.index = k;
      part.radius = 0.0085 + 0.0005 * rng.uniform();
      part.a = p;
      part.b =
          p + Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()).normalized() * (0.01 + 0.04 * rng.uniform());
      p = part.b;
      exact = exact || c.capsuleHitsExact(part.a, part.b, part.radius);
      parts.push_back(part);
    }
    const bool q = collision::linksCertainlyHit(c, parts);
    // Its definition, every point asked: some link has a grid point (middle, ends, quarters) whose
    // sphere of the link's radius certainly meets the object.
    bool defined = false;
    for (const auto& part : parts)
      for (const double at : {0.5, 0.0, 1.0, 0.25, 0.75}) {
        const auto g = c.sphereHitsByGrid(part.a + (part.b - part.a) * at, part.radius);
        defined = defined || (g && *g);
      }
    ASSERT_EQ(q, defined) << t;
    if (q) {
      ASSERT_TRUE(exact) << t;
      ASSERT_EQ(collision::checkHand(c, parts).verdict, collision::Verdict::LinkHitsObject) << t;
    }
    hit_sets += exact ? 1 : 0;
    quick += q ? 1 : 0;
  }
  EXPECT_GT(hit_sets, 100);
  EXPECT_LT(hit_sets, 580);
  EXPECT_GT(quick, hit_sets / 2);
}

// Phalanx capsules that graze the mug (clearance within a few millimetres of zero, where the
// coarse signed grid cannot decide): the grid's answer (coarse, then the fine unsigned field),
// where it gives one, equals the exact test, and it decides most of them.
TEST(Collision, FineFieldDecidesGrazingCapsulesLikeTheExactTest) {
  const object::ObjectModel& mug = mug6mm();
  const ObjectCollider c(mug);
  SplitMix64 rng(5);
  int decided = 0, hits = 0, grazing = 0;
  for (int t = 0; t < 600 && grazing < 300; ++t) {
    const std::size_t i = rng.next() % mug.samples.size();
    const double r = 0.0085 + 0.0005 * rng.uniform();
    // Axis start at r + [-4, 4] mm along the normal, direction roughly tangent.
    const Eigen::Vector3d n = mug.samples.normals[i];
    const Eigen::Vector3d p = mug.samples.points[i] + (r + 0.008 * (rng.uniform() - 0.5)) * n;
    Eigen::Vector3d d = Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal());
    d = (d - d.dot(n) * n + 0.2 * rng.normal() * n).normalized() * (0.014 + 0.04 * rng.uniform());
    const double clr = c.capsuleClearance(p, p + d, r);
    if (std::abs(clr) > 0.004) continue;
    ++grazing;
    const bool exact = c.capsuleHitsExact(p, p + d, r);
    const auto g = c.capsuleHitsByGrid(p, p + d, r);
    if (g) {
      ++decided;
      EXPECT_EQ(*g, exact) << "trial " << t << " clearance " << clr;
    }
    hits += exact ? 1 : 0;
  }
  EXPECT_GE(grazing, 200);
  EXPECT_GT(hits, grazing / 10);            // both outcomes occur
  EXPECT_LT(hits, grazing - grazing / 10);
  EXPECT_GT(decided, grazing / 2);          // the fine field decides most grazing capsules
}

TEST(Collision, SegmentDistanceMatchesDenseSampling) {
  SplitMix64 rng(7);
  // An explicit return type: `auto` would return the expression, which refers to a dead temporary.
  auto rnd = [&]() -> Eigen::Vector3d { return Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()) * 0.05; };
  for (int t = 0; t < 200; ++t) {
    const Eigen::Vector3d p0 = rnd(), p1 = (t % 5 == 0) ? p0 : rnd(), q0 = rnd(), q1 = (t % 7 == 0) ? q0 : rnd();
    double best = 1e9;
    for (int i = 0; i <= 200; ++i)
      for (int j = 0; j <= 200; ++j) {
        best = std::min(best, ((p0 + (p1 - p0) * (i / 200.0)) - (q0 + (q1 - q0) * (j / 200.0))).norm());
      }
    const double d = collision::segmentDistance(p0, p1, q0, q1);
    EXPECT_LE(d, best + 1e-12) << t;
    EXPECT_GE(d, best - 0.002) << t;  // the sampling's resolution
  }
  // Parallel segments.
  EXPECT_NEAR(collision::segmentDistance({0, 0, 0}, {1, 0, 0}, {0.5, 0.3, 0}, {2, 0.3, 0}), 0.3, 1e-12);
}

// Clouds: a part collides when a sample lies in it.
TEST(Collision, CloudSamplesInsideAPart) {
  object::PointCloud cloud;
  for (int i = -10; i <= 10; ++i)
    for (int j = -10; j <= 10; ++j) {
      cloud.points.emplace_back(0.003 * i, 0.003 * j, 0.0);
      cloud.normals.emplace_back(0.0, 0.0, 1.0);
    }
  object::ObjectOptions o;
  o.sampling.spacing = 0.003;
  const object::ObjectModel m = object::buildObjectModel(cloud, "sheet", o);
  const ObjectCollider c(m);
  EXPECT_FALSE(c.isMesh());
  EXPECT_TRUE(c.capsuleHits({0.0, 0.0, -0.02}, {0.0, 0.0, 0.02}, 0.002));
  EXPECT_FALSE(c.capsuleHits({0.0, 0.0, 0.005}, {0.02, 0.0, 0.005}, 0.004));
  EXPECT_TRUE(c.sphereHits({0.0, 0.0, 0.004}, 0.005));
  EXPECT_FALSE(c.sphereHits({0.0, 0.0, 0.006}, 0.005));
  // Below the sheet = inside by the normals.
  EXPECT_TRUE(c.sphereHits({0.0, 0.0, -0.01}, 0.001));
  EXPECT_TRUE(c.boxHits(boxPose({0.0, 0.0, 0.0}), {0.005, 0.005, 0.005}));
  EXPECT_FALSE(c.boxHits(boxPose({0.0, 0.0, 0.01}), {0.005, 0.005, 0.005}));
}

// The placed hand: parts at the FK of the given joints; the two fingers flexed into each other
// collide, the open hand does not.
TEST(Collision, PlacedHandAndFingerAgainstFinger) {
  const hand::HandModel h = test::dlrHand();
  std::vector<Eigen::VectorXd> q(h.fingers.size());
  for (std::size_t f = 0; f < h.fingers.size(); ++f) q[f] = Eigen::VectorXd::Zero(h.fingers[f].dofs());
  const auto parts = collision::placeHand(h, Eigen::Isometry3d::Identity(), q, {});
  std::size_t n = h.palm.size();
  for (const auto& f : h.fingers) n += f.links.size() + 1;
  ASSERT_EQ(parts.size(), n);
  // The fingertip part sits at the FK tip.
  const auto tip = std::find_if(parts.begin(), parts.end(), [](const collision::Part& p) {
    return p.kind == collision::PartKind::Fingertip && p.finger == 1;
  });
  ASSERT_NE(tip, parts.end());
  EXPECT_EIGEN_NEAR(tip->a, hand::fingertipPosition(h.fingers[1], q[1]), 1e-12);
  EXPECT_EQ(tip->name(h), "index.tip");
  EXPECT_EQ(collision::checkFingers(parts).verdict, collision::Verdict::Clear);
  // Index abducted fully towards the middle finger, middle abducted towards the index.
  q[1][0] = h.fingers[1].upperLimits()[0];
  q[2][0] = h.fingers[2].lowerLimits()[0];
  const auto a = collision::placeHand(h, Eigen::Isometry3d::Identity(), q, {});
  q[1][0] = h.fingers[1].lowerLimits()[0];
  q[2][0] = h.fingers[2].upperLimits()[0];
  const auto b = collision::placeHand(h, Eigen::Isometry3d::Identity(), q, {});
  const bool ca = collision::checkFingers(a).verdict == collision::Verdict::FingersCollide;
  const bool cb = collision::checkFingers(b).verdict == collision::Verdict::FingersCollide;
  EXPECT_TRUE(ca || cb) << "abducting the index and middle fingers towards each other must make them meet";
}

// checkFingers() skips pairs whose bounding spheres are apart: on random hand configurations
// (every finger anywhere in its joint box) its verdict and first pair equal a brute force over
// every pair of parts of different fingers, and both outcomes occur.
TEST(Collision, FingerCheckEqualsEveryPairOnRandomConfigurations) {
  const hand::HandModel h = test::dlrHand();
  SplitMix64 rng(19);
  int collide = 0;
  for (int t = 0; t < 400; ++t) {
    std::vector<Eigen::VectorXd> q(h.fingers.size());
    for (std::size_t f = 0; f < h.fingers.size(); ++f) q[f] = test::randomJoints(h.fingers[f], rng);
    const auto parts = collision::placeHand(h, Eigen::Isometry3d::Identity(), q, {});
    int bi = -1, bj = -1;
    for (std::size_t i = 0; i < parts.size() && bi < 0; ++i)
      for (std::size_t j = i + 1; j < parts.size() && bi < 0; ++j) {
        if (parts[i].kind == collision::PartKind::Palm || parts[j].kind == collision::PartKind::Palm) continue;
        if (parts[i].finger == parts[j].finger) continue;
        if (collision::segmentDistance(parts[i].a, parts[i].b, parts[j].a, parts[j].b) <=
            parts[i].radius + parts[j].radius) {
          bi = static_cast<int>(i);
          bj = static_cast<int>(j);
        }
      }
    const collision::CheckResult r = collision::checkFingers(parts);
    ASSERT_EQ(r.verdict == collision::Verdict::FingersCollide, bi >= 0) << t;
    if (bi >= 0) {
      ASSERT_EQ(r.part, bi) << t;
      ASSERT_EQ(r.other, bj) << t;
      ++collide;
    }
  }
  EXPECT_GT(collide, 40);
  EXPECT_LT(collide, 390);  // random joints mostly make some fingers meet; some clear ones occur
}

// firstMeeting() decides finger against finger per pair of fingers (the search caches it per pair
// of contacts): on random hand configurations, "some two fingers' parts meet" equals checkFingers'
// verdict over all parts, and the pair it names meets by the brute force of segment distances.
TEST(Collision, PairwiseFingerChecksEqualTheWholeHandCheck) {
  const hand::HandModel h = test::dlrHand();
  SplitMix64 rng(23);
  int collide = 0;
  for (int t = 0; t < 400; ++t) {
    std::vector<std::vector<collision::Part>> per_finger(h.fingers.size());
    std::vector<collision::Part> all;
    for (std::size_t f = 0; f < h.fingers.size(); ++f) {
      collision::placeFinger(h, Eigen::Isometry3d::Identity(), f, test::randomJoints(h.fingers[f], rng), f < 3,
                             per_finger[f]);
      all.insert(all.end(), per_finger[f].begin(), per_finger[f].end());
    }
    bool meet = false;
    for (std::size_t a = 0; a < per_finger.size(); ++a)
      for (std::size_t b = a + 1; b < per_finger.size(); ++b) {
        const auto [i, j] = collision::firstMeeting(per_finger[a], per_finger[b]);
        ASSERT_EQ(i < 0, j < 0) << t;
        if (i < 0) continue;
        meet = true;
        const collision::Part& p = per_finger[a][static_cast<std::size_t>(i)];
        const collision::Part& q = per_finger[b][static_cast<std::size_t>(j)];
        EXPECT_NE(p.finger, q.finger);
        EXPECT_LE(collision::segmentDistance(p.a, p.b, q.a, q.b), p.radius + q.radius) << t;
      }
    ASSERT_EQ(meet, collision::checkFingers(all).verdict == collision::Verdict::FingersCollide) << t;
    collide += meet ? 1 : 0;
    // A set against itself: the parts of one finger never count.
    EXPECT_EQ(collision::firstMeeting(per_finger[1], per_finger[1]).first, -1);
  }
  EXPECT_GT(collide, 40);
  EXPECT_LT(collide, 390);
}

#include "graspmap/grasp/icr_contacts.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "graspmap/core/error.hpp"
#include "graspmap/object/neighbours.hpp"
#include "hand_fixtures.hpp"
#include "test_helpers.hpp"

using namespace graspmap;

namespace {

const object::ObjectModel& cylinder() {
  static const object::ObjectModel m = [] {
    object::ObjectOptions opt;
    opt.sampling.spacing = 0.004;
    return object::buildObjectModel(object::makeCylinder(0.04, 0.12, 48), "cylinder", opt);
  }();
  return m;
}

/// Three contacts 120 deg apart around the cylinder's middle (outward normals).
std::vector<grasp::Contact> tripod(double radius = 0.04) {
  std::vector<grasp::Contact> c;
  for (int k = 0; k < 3; ++k) {
    const double a = 2.0 * std::numbers::pi * k / 3.0;
    const Eigen::Vector3d n(std::cos(a), std::sin(a), 0.0);
    c.push_back({radius * n, n});
  }
  return c;
}

}  // namespace

TEST(ContactIcr, ContactsSnapToTheirNearestSurfaceSamples) {
  const auto& m = cylinder();
  const grasp::ContactIcr r = grasp::computeContactIcr(m, tripod(0.045), {0.5, {}});
  ASSERT_EQ(r.prototype.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    const Eigen::Vector3d p = tripod(0.045)[i].position;
    EXPECT_EQ(r.prototype[i], object::nearestPoint(m.samples.points, p));
    EXPECT_DOUBLE_EQ(r.snap_distances[i], (m.samples.points[r.prototype[i]] - p).norm());
    for (const auto& q : m.samples.points) EXPECT_LE(r.snap_distances[i], (q - p).norm());
  }
}

TEST(ContactIcr, RegionsAreThoseOfComputeIcrOnTheSnappedPrototype) {
  const auto& m = cylinder();
  const grasp::IcrOptions opt{0.3, {0.5, 8}};
  const grasp::ContactIcr r = grasp::computeContactIcr(m, tripod(), opt);
  ASSERT_TRUE(r.icr.ok) << r.icr.failure;
  const object::NeighbourGraph graph =
      object::buildNeighbourGraph(m.samples.points, object::defaultNeighbourRadius(m.samples.points));
  const grasp::IcrResult direct =
      grasp::computeIcr({&m.samples, &graph, m.center_of_mass, m.torque_scale}, r.prototype, opt);
  EXPECT_EQ(r.icr.regions, direct.regions);
  EXPECT_EQ(r.icr.epsilon_prototype, direct.epsilon_prototype);
  EXPECT_NEAR(r.icr.rho, 0.3 * r.icr.epsilon_prototype, 1e-15);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_TRUE(std::binary_search(r.icr.regions[i].begin(), r.icr.regions[i].end(), r.prototype[i]));
  }
}

TEST(ContactIcr, AHandThatReachesNoneOfTheContactsHasNoRegions) {
  const hand::HandModel h = test::dlrHand();
  grasp::IcrHand far{&h, {"thumb", "index", "middle"}, Eigen::Isometry3d::Identity(), 0.004};
  far.pose.translation() = Eigen::Vector3d(0, 0, 1.0);  // a metre above the object
  const grasp::ContactIcr r = grasp::computeContactIcr(cylinder(), tripod(), {0.5, {}}, &far);
  EXPECT_FALSE(r.icr.ok);
  EXPECT_NE(r.icr.failure.find("not reachable"), std::string::npos) << r.icr.failure;
}

TEST(ContactIcr, RefusesTooManyContactsAndFingersThatDoNotMatch) {
  const hand::HandModel h = test::dlrHand();
  std::vector<grasp::Contact> many(17, tripod()[0]);
  EXPECT_THROW_MSG((void)grasp::computeContactIcr(cylinder(), many, {}), InputError,
                   "icr: 17 contacts (limit 16: one per finger)");
  const grasp::IcrHand two{&h, {"thumb", "index"}, Eigen::Isometry3d::Identity(), 0.004};
  EXPECT_THROW_MSG((void)grasp::computeContactIcr(cylinder(), tripod(), {}, &two), InputError,
                   "icr.fingers: 2 fingers for 3 contacts");
  const grasp::IcrHand pinky{&h, {"thumb", "index", "pinky"}, Eigen::Isometry3d::Identity(), 0.004};
  EXPECT_THROW_MSG((void)grasp::computeContactIcr(cylinder(), tripod(), {}, &pinky), InputError,
                   "icr.fingers: the hand has no finger 'pinky'");
  EXPECT_THROW_MSG((void)grasp::computeContactIcr(cylinder(), tripod(), {0.0, {}}), InputError, "quality_fraction = 0");
}

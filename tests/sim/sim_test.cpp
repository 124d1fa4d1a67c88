#include "graspmap/sim/sim.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <numbers>

#include "csv_strict.hpp"
#include "graspmap/core/random.hpp"
#include "graspmap/io/replay_io.hpp"
#include "graspmap/sim/script.hpp"
#include "map_fixtures.hpp"
#include "test_helpers.hpp"

using namespace graspmap;

TEST(Sim, Eq12DistortionKeepsTheMagnitudeAndPushesAwayFromTheGoal) {
  SplitMix64 rng(3);
  for (int k = 0; k < 1000; ++k) {
    const Eigen::Vector3d v(rng.normal(), rng.normal(), rng.normal());
    const Eigen::Vector3d g(rng.normal(), rng.normal(), rng.normal());
    const Eigen::Vector3d w = sim::distort(v, g);
    EXPECT_NEAR(w.norm(), v.norm(), 1e-12);
  }
  // v along x towards a goal at +x and +y: the y component added pushes away (-y), magnitude kept.
  const Eigen::Vector3d w = sim::distort({1, 0, 0}, {1, 1, 1});
  EXPECT_LT(w.y(), 0.0);
  EXPECT_LT(w.z(), 0.0);
  EXPECT_NEAR(w.norm(), 1.0, 1e-15);
  EXPECT_NEAR(w.y() / w.x(), -0.3, 1e-12);  // |off-diagonal| = 0.3, diagonal 1
}

TEST(Sim, ManualStraightLineHasClosedFormTimeAndPath) {
  // A cylinder of radius 0.04 m: samples on its side; start 0.3 m away on +x, 0.05 m/s towards it.
  map::GraspMap m;
  m.sigma = 0.02;
  m.dims = {1, 1, 1};
  m.voxel_first = {0};
  m.voxel_count = {0};
  m.nearest = {-1};
  m.nearest_distance = {-1};
  m.object.cylinder_radius = 0.04;
  for (int i = 0; i < 360; ++i) {
    const float a = static_cast<float>(i * std::numbers::pi / 180.0);
    for (float z : {-0.02f, 0.0f, 0.02f}) {
      m.object.sample_points.emplace_back(0.04f * std::cos(a), 0.04f * std::sin(a), z);
      m.object.sample_normals.emplace_back(std::cos(a), std::sin(a), 0.0f);
    }
  }
  sim::ReplayScript s;
  s.commands = {{0.0, Eigen::Vector3d(-0.05, 0, 0)}};
  s.trigger = 3.0;  // pressed early: the trial ends when the hand is within 0.05 m of the surface
  sim::SimConfig cfg;
  cfg.condition = sim::Condition::Manual;
  const sim::Metrics r = sim::simulate(m, cfg, {0.3, 0, 0}, Eigen::Quaterniond::Identity(), sim::scriptedOperator(s));
  ASSERT_TRUE(r.success) << r.failure;
  // Allowed at x = 0.09: t = 0.21 / 0.05 = 4.2 s (checked at 100 Hz), path 0.21 m.
  EXPECT_NEAR(r.time_to_complete, 4.2, 0.011);
  EXPECT_NEAR(r.path_length, 0.21, 0.0006);
  // Never near enough: failure at the time limit.
  s.commands = {{0.0, Eigen::Vector3d(0, 0.05, 0)}};
  const sim::Metrics f = sim::simulate(m, cfg, {0.3, 0, 0}, Eigen::Quaterniond::Identity(), sim::scriptedOperator(s));
  EXPECT_FALSE(f.success);
  EXPECT_EQ(f.time_to_complete, 20.0);
}

namespace {

// The test cylinder of radius 0.04 m: side samples every degree at five heights.
void addCylinderSamples(map::GraspMap& m) {
  m.object.cylinder_radius = 0.04;
  m.object.cylinder_h_top = m.object.cylinder_h_bottom = 0.02;
  m.object.bbox_min = {-0.04, -0.04, -0.02};
  m.object.bbox_max = {0.04, 0.04, 0.02};
  m.object.torque_scale = std::sqrt(0.04 * 0.04 + 0.02 * 0.02);  // centre to the rim
  for (int i = 0; i < 360; ++i) {
    const float a = static_cast<float>(i * std::numbers::pi / 180.0);
    for (float z : {-0.02f, -0.01f, 0.0f, 0.01f, 0.02f}) {
      m.object.sample_points.emplace_back(0.04f * std::cos(a), 0.04f * std::sin(a), z);
      m.object.sample_normals.emplace_back(std::cos(a), std::sin(a), 0.0f);
    }
  }
}

// z_hand -> -x: rotation of -90 deg about y (hand z -> object -x, hand x -> object z).
const Eigen::Quaterniond kTowardsMinusX(Eigen::AngleAxisd(-std::numbers::pi / 2, Eigen::Vector3d::UnitY()));

// One valid voxel (centre (0.15, 0.01, 0.01)) with one pose, z_hand -> -x; TCP 0.1 m along z_hand,
// so the target TCP is (0.05, 0.01, 0.01), 1 cm off the surface. Proxy spheres: the palm (at the
// TCP, r 8 mm) and one open finger reaching 0.05 m beyond the TCP (r 8 mm) that lies inside the
// object at the target pose (the grasp closes around it).
map::GraspMap targetMap() {
  map::GraspMap m;
  m.sigma = 0.02;
  m.origin = {-0.2, -0.2, -0.2};
  m.dims = {20, 20, 20};
  const std::size_t n = m.dims.size();
  m.fingers = {"a", "b"};
  m.finger_dofs = {1, 1};
  m.voxel_first.assign(n, 0);
  m.voxel_count.assign(n, 0);
  addCylinderSamples(m);
  m.hand.tcp = {0, 0, 0.1};
  m.hand.proxy_spheres = {{0, 0, 0.1f, 0.008f}, {0, 0.02f, 0.15f, 0.008f}};
  const std::size_t v = m.dims.index(17, 10, 10);
  m.voxel_count[v] = 1;
  map::PoseRecord p;
  p.orientation = kTowardsMinusX.cast<float>();
  p.position = m.voxelCenter(v).cast<float>();
  p.epsilon = 0.1f;
  p.ricr_samples = {5, 5};
  p.ricr_area = {1e-4f, 1e-4f};
  p.q_goal = {0.1f, 0.2f};
  p.contacts = {0, 180 * 5};
  m.poses = {p};
  test::fillNearestTable(m);
  m.zone_inscribed = 0.1;
  m.zone_circumscribed = 0.13;
  m.validate("test map");
  return m;
}

}  // namespace

TEST(Sim, ASphereCollidesOnlyWhenDeeperThanTheTolerance) {
  map::GraspMap m;
  addCylinderSamples(m);
  const sim::HandObjectCollision c(m, 0.001);
  EXPECT_TRUE(c.sphereCollides({0.0, 0.0, 0.0}, 0.005));     // centre deep inside: inner side of the tangent plane
  EXPECT_TRUE(c.sphereCollides({0.03, 0.0, 0.0}, 0.005));    // inside, near the wall
  EXPECT_FALSE(c.sphereCollides({0.06, 0.0, 0.0}, 0.005));   // outside
  EXPECT_TRUE(c.sphereCollides({0.043, 0.0, 0.0}, 0.005));   // sample 3 mm from the centre: 2 mm deep
  EXPECT_FALSE(c.sphereCollides({0.043, 0.0, 0.0}, 0.0035)); // 0.5 mm deep: within the 1 mm tolerance
  EXPECT_FALSE(c.sphereCollides({0.2, 0.2, 0.2}, 0.01));
  std::size_t i = 0;
  EXPECT_NEAR(c.nearestSample({0.1, 0.0, 0.0}, 1.0, &i), 0.06, 1e-7);
  EXPECT_EQ(i, 2u);  // angle 0, z = 0
}

// Samples spread over a kilometre (a map passes validation with its box within 1000 m): the
// contact grid takes larger cells rather than 10^15 of them, and still finds the nearest sample.
TEST(Sim, ContactGridOfAFarSpreadObjectStaysSmall) {
  map::GraspMap m;
  m.object.sample_points = {{0.0f, 0.0f, 0.0f}, {999.0f, 999.0f, 999.0f}, {0.04f, 0.0f, 0.0f}};
  m.object.sample_normals = {{1, 0, 0}, {1, 0, 0}, {1, 0, 0}};
  const sim::HandObjectCollision c(m, 0.001);
  std::size_t i = 9;
  EXPECT_NEAR(c.nearestSample({0.1, 0.0, 0.0}, 2000.0, &i), 0.06, 1e-6);
  EXPECT_EQ(i, 2u);
  EXPECT_NEAR(c.nearestSample({1000.0, 999.0, 999.0}, 2000.0, &i), 1.0, 1e-4);
  EXPECT_EQ(i, 1u);
}

TEST(Sim, TcpDrivesDistancesAndPathLength) {
  // As ManualStraightLine..., with a hand whose TCP is 0.1 m along z_hand and z_hand -> -x: the TCP
  // starts at 0.3 m (the wrist at 0.4 m); the trigger is allowed when the TCP is 0.05 m from the surface.
  map::GraspMap m;
  m.dims = {1, 1, 1};
  m.voxel_first = {0};
  m.voxel_count = {0};
  m.nearest = {-1};
  m.nearest_distance = {-1};
  addCylinderSamples(m);
  m.hand.tcp = {0.011, 0.006, 0.102};
  sim::ReplayScript s;
  s.commands = {{0.0, Eigen::Vector3d(-0.05, 0, 0)}};
  s.trigger = 3.0;
  sim::SimConfig cfg;
  cfg.condition = sim::Condition::Manual;
  std::vector<sim::StepRecord> trace;
  const sim::Metrics r = sim::simulate(m, cfg, {0.3, 0, 0}, kTowardsMinusX, sim::scriptedOperator(s), &trace);
  ASSERT_TRUE(r.success) << r.failure;
  EXPECT_NEAR(r.time_to_complete, 4.2, 0.011);
  EXPECT_NEAR(r.path_length, 0.21, 0.0006);
  ASSERT_FALSE(trace.empty());
  // Wrist = TCP - R tcp = (0.3, 0, 0) - (-0.102, 0.006, 0.011).
  EXPECT_EIGEN_NEAR(trace.front().wrist, Eigen::Vector3d(0.402, -0.006, -0.011), 1e-12);
  EXPECT_EQ(r.collisions, 0);
  EXPECT_EQ(r.first_contact_time, -1.0);
}

namespace {
/// A map without poses: the cylinder's samples, a hand of two spheres (r 10 mm) 0 and 0.08 m beyond
/// the TCP, which is 0.1 m along the hand's z.
map::GraspMap poselessCylinderWithTwoSphereHand() {
  map::GraspMap m;
  m.dims = {1, 1, 1};
  m.voxel_first = {0};
  m.voxel_count = {0};
  m.nearest = {-1};
  m.nearest_distance = {-1};
  addCylinderSamples(m);
  m.hand.tcp = {0, 0, 0.1};
  m.hand.proxy_spheres = {{0, 0, 0.1f, 0.01f}, {0, 0, 0.18f, 0.01f}};
  return m;
}
}  // namespace

TEST(Sim, StraightThroughTheObjectStopsAtContact) {
  // Manual, 0.05 m/s along -x from TCP (0.3, 0, 0), never triggered. A fingertip sphere 0.08 m beyond
  // the TCP (r 10 mm): the sample (0.04, 0, 0) gets 1 mm deep (the tolerance) when the sphere centre
  // reaches x = 0.049, i.e. the TCP x = 0.129: after 0.171 m, at t = 3.42 s.
  const map::GraspMap m = poselessCylinderWithTwoSphereHand();
  sim::ReplayScript s;
  s.commands = {{0.0, Eigen::Vector3d(-0.05, 0, 0)}};
  sim::SimConfig cfg;
  cfg.condition = sim::Condition::Manual;
  cfg.time_limit = 6.0;
  std::vector<sim::StepRecord> trace;
  const sim::Metrics r = sim::simulate(m, cfg, {0.3, 0, 0}, kTowardsMinusX, sim::scriptedOperator(s), &trace);
  EXPECT_FALSE(r.success);
  EXPECT_NEAR(r.first_contact_time, 3.42, 0.0015);
  // Every step from the first contact to the end (6 s) is blocked.
  EXPECT_NEAR(static_cast<double>(r.collisions), (6.0 - 3.42) / 0.001 + 1, 2.0);
  double min_x = 1.0;
  for (const auto& st : trace) min_x = std::min(min_x, st.p.x());
  EXPECT_NEAR(min_x, 0.129, 0.0001);  // the hand stays at the last collision-free position
  EXPECT_TRUE(trace.back().blocked);
  EXPECT_NEAR(r.path_length, 0.171, 0.0001);
  // Without the contact check the TCP passes through the object.
  cfg.check_collisions = false;
  trace.clear();
  const sim::Metrics f = sim::simulate(m, cfg, {0.3, 0, 0}, kTowardsMinusX, sim::scriptedOperator(s), &trace);
  min_x = 1.0;
  for (const auto& st : trace) min_x = std::min(min_x, st.p.x());
  EXPECT_LT(min_x, 0.01);  // the TCP is inside the cylinder of radius 0.04 m
  EXPECT_EQ(f.collisions, 0);
}

TEST(Sim, AStartInsideTheObjectIsAFailureNotASuccess) {
  // The same hand and cylinder; the TCP starts at the axis, so the fingertip sphere 0.08 m beyond
  // it is inside the cylinder. Manual trials succeed at the trigger: this one must not.
  const map::GraspMap m = poselessCylinderWithTwoSphereHand();
  sim::ReplayScript s;
  s.commands = {{0.0, Eigen::Vector3d(0.05, 0, 0)}};
  s.trigger = 0.0;
  sim::SimConfig cfg;
  cfg.condition = sim::Condition::Manual;
  cfg.time_limit = 2.0;
  const sim::Metrics r = sim::simulate(m, cfg, {-0.04, 0, 0}, kTowardsMinusX, sim::scriptedOperator(s), nullptr);
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.failure, "the hand starts in contact with the object (the start pose collides)");
  EXPECT_EQ(r.first_contact_time, 0.0);
  // The same script from 0.3 m out is an ordinary trial (it moves away and is never triggered).
  const sim::Metrics out = sim::simulate(m, cfg, {0.3, 0, 0}, kTowardsMinusX, sim::scriptedOperator(s), nullptr);
  EXPECT_EQ(out.failure, "not triggered within the time limit");
}

TEST(Sim, GraspMotionReachesATargetWhoseOpenFingersTouchTheObject) {
  const map::GraspMap m = targetMap();
  const sim::HandObjectCollision c(m);
  // At the target pose the open finger is inside the object, the palm is not.
  const auto at_target = c.collidingSpheres(m.poses[0].position.cast<double>(), kTowardsMinusX);
  EXPECT_EQ(at_target, (std::vector<std::uint8_t>{0, 1}));
  sim::ReplayScript s;
  s.commands = {{0.0, Eigen::Vector3d(-0.05, 0, 0)}};
  // Pressed from 3.0 s (TCP at x = 0.15), allowed once the TCP is in the buffer zone (d_msr <= d1 + d2
  // = 0.13 m from the centre), about 0.42 s later: the fixture pulls it towards the target at 0.05 m/s.
  s.trigger = 3.0;
  sim::SimConfig cfg;
  cfg.condition = sim::Condition::TriggerWhenFar;
  cfg.fixture = fixture::FixtureConfig{0.10, 0.03, 0.12};
  std::vector<sim::StepRecord> trace;
  const sim::Metrics r = sim::simulate(m, cfg, {0.3, 0.01, 0.01}, kTowardsMinusX, sim::scriptedOperator(s), &trace);
  ASSERT_TRUE(r.success) << r.failure;
  EXPECT_EQ(r.collisions, 0);
  EXPECT_EQ(r.first_contact_time, -1.0);
  EXPECT_NEAR(r.triggered_at, 3.42, 0.011);
  const Eigen::Vector3d p_trigger = trace.at(static_cast<std::size_t>(std::llround(r.triggered_at / 0.001))).p;
  EXPECT_LE((p_trigger - m.object.center_of_mass).norm(), 0.13);
  EXPECT_GT((p_trigger - m.object.center_of_mass).norm(), 0.13 - 0.01 * 0.05 - 1e-9);
  // The TCP ends on the target's TCP (0.05, 0.01, 0.01), the wrist on the pose.
  EXPECT_EIGEN_NEAR(trace.back().p, m.poseTcp(0), 1e-6);
  EXPECT_EIGEN_NEAR(trace.back().wrist, m.poses[0].position.cast<double>(), 1e-6);
  // TTC: the trigger with the TCP at x ~ 0.13, then 0.1 m/s to within sigma/2 of x = 0.05: 0.07 m.
  EXPECT_NEAR(r.time_to_complete, r.triggered_at + (p_trigger.x() - 0.06) / 0.1, 0.012);
  EXPECT_NEAR(r.path_length, 0.24, 0.001);

  // Never triggered: the fixture pulls the TCP towards the target; the open finger (0.05 m beyond
  // the TCP, 0.02 m to the side) meets the object first and the hand stops there.
  s.trigger = 100.0;
  cfg.time_limit = 8.0;
  trace.clear();
  const sim::Metrics b = sim::simulate(m, cfg, {0.3, 0.01, 0.01}, kTowardsMinusX, sim::scriptedOperator(s), &trace);
  EXPECT_FALSE(b.success);
  EXPECT_GT(b.collisions, 1000);
  // Contact when the finger centre (x_tcp - 0.05, 0.03, 0.01) is 7 mm from the nearest side sample
  // (0.0262, 0.0302, 0.01): x_tcp ~ 0.083, reached after ~0.217 m at 0.05 m/s.
  EXPECT_GT(b.first_contact_time, 4.2);
  EXPECT_LT(b.first_contact_time, 4.5);
  for (const auto& st : trace) {
    ASSERT_GT(st.p.head<2>().norm(), 0.04);  // the TCP never enters the object
    ASSERT_FALSE(c.collides(st.wrist, st.q)) << "t = " << st.t;
  }
}

TEST(Sim, OrientationTurnsAtTheBoundedRateEverywhere) {
  // The hand starts 90 deg off the target orientation; the fixture and then the grasp motion turn it.
  const map::GraspMap m = targetMap();
  sim::ReplayScript s;
  s.commands = {{0.0, Eigen::Vector3d(-0.05, 0, 0)}};
  s.trigger = 3.0;
  sim::SimConfig cfg;
  cfg.condition = sim::Condition::TriggerWhenFar;
  cfg.fixture = fixture::FixtureConfig{0.10, 0.03, 0.12};
  cfg.check_collisions = false;
  std::vector<sim::StepRecord> trace;
  const sim::Metrics r = sim::simulate(m, cfg, {0.3, 0.01, 0.01}, Eigen::Quaterniond::Identity(), sim::scriptedOperator(s), &trace);
  ASSERT_TRUE(r.success) << r.failure;
  double worst = 0.0;
  for (std::size_t k = 1; k < trace.size(); ++k) worst = std::max(worst, trace[k].q.angularDistance(trace[k - 1].q));
  EXPECT_LE(worst, cfg.fixture.max_angular_rate * cfg.dt + 1e-12);
  EXPECT_GT(worst, 0.0);
  EXPECT_LT(trace.back().q.angularDistance(kTowardsMinusX), 1e-3);
}

namespace {

/// The step of the trace at time t (the 1 kHz steps are recorded in order from t = 0).
const sim::StepRecord& stepAt(const std::vector<sim::StepRecord>& trace, double t) {
  const sim::StepRecord& st = trace.at(static_cast<std::size_t>(std::llround(t / 0.001)));
  EXPECT_NEAR(st.t, t, 1e-9);
  return st;
}

}  // namespace

TEST(Sim, FarTriggerIsTheBufferZoneFromTheCentreNotASurfaceDistance) {
  // DESIGN.md section 4: trigger-when-far is allowed when d_msr = |p_tcp - p_cm| <= d1 + d2. The
  // TCP approaches along +x at 0.05 m/s with the trigger pressed from the start; the map's cylinder
  // (radius 0.04) puts the surface 0.13 m away at d_msr = 0.17 m, where the surface reading fired.
  const map::GraspMap m = targetMap();
  sim::ReplayScript s;
  s.commands = {{0.0, Eigen::Vector3d(-0.05, 0, 0)}};
  s.trigger = 0.0;
  sim::SimConfig cfg;
  cfg.condition = sim::Condition::TriggerWhenFar;
  cfg.fixture = fixture::FixtureConfig{0.10, 0.03, 0.12};
  cfg.check_collisions = false;
  std::vector<sim::StepRecord> trace;
  const sim::Metrics r = sim::simulate(m, cfg, {0.3, 0.01, 0.01}, kTowardsMinusX, sim::scriptedOperator(s), &trace);
  ASSERT_TRUE(r.success) << r.failure;
  const sim::StepRecord& at = stepAt(trace, r.triggered_at);
  const double d = (at.p - m.object.center_of_mass).norm();
  EXPECT_LE(d, 0.13);
  EXPECT_GT(d, 0.13 - 0.01 * 0.05 - 1e-9);  // within one 100 Hz check of the boundary
  EXPECT_EQ(fixture::zoneOf(d, cfg.fixture), fixture::Zone::Buffer);
  // One check earlier the TCP was still outside, in the interpolation zone.
  const sim::StepRecord& before = stepAt(trace, r.triggered_at - 0.01);
  EXPECT_GT((before.p - m.object.center_of_mass).norm(), 0.13);
  EXPECT_EQ(before.zone, fixture::Zone::Interpolation);
}

TEST(Sim, SideApproachReplayFiresTheFarTriggerInTheBufferZone) {
  // config/replay/side_approach.yaml on maps/cylinder_study.gmap (the paper's zones): the reading of
  // 0.13 m as a distance to the surface fired at d_msr = 0.1307 m, in the interpolation zone.
  const map::GraspMap m = map::loadMap(test::sourceDir() + "/maps/cylinder_study.gmap");
  const std::string path = test::sourceDir() + "/config/replay/side_approach.yaml";
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const sim::ReplayScript s = io::parseReplayScript(text, path);
  sim::SimConfig cfg;
  cfg.condition = s.condition;
  cfg.mapping = s.mapping;
  cfg.time_limit = s.time_limit;
  cfg.fixture = fixture::defaultsFromMap(m, *s.d3);
  cfg.fixture.d1 = *s.d1;
  cfg.fixture.d2 = *s.d2;
  std::vector<sim::StepRecord> trace;
  const sim::Metrics r = sim::simulate(m, cfg, s.start_position, s.start_orientation, sim::scriptedOperator(s), &trace);
  ASSERT_GE(r.triggered_at, 4.0);
  const sim::StepRecord& at = stepAt(trace, r.triggered_at);
  const double d = (at.p - m.object.center_of_mass).norm();
  EXPECT_LE(d, cfg.fixture.d1 + cfg.fixture.d2);
  EXPECT_EQ(fixture::zoneOf(d, cfg.fixture), fixture::Zone::Buffer);
  // The replay's trajectory.csv is RFC 4180 with the header's 22 fields in every row.
  const auto rows = test::parseCsvStrict(io::trajectoryCsv(trace));
  ASSERT_EQ(rows.size(), trace.size() + 1);
  for (const auto& row : rows) ASSERT_EQ(row.size(), 22u);
}

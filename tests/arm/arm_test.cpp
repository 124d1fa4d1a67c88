// The arm: forward kinematics against the published Kinova Gen3 checks, the Jacobian against
// central differences, FK(IK(FK(q))) = FK(q) on random reachable poses with the limits respected,
// and the URDF reader's refusals.
#include "graspmap/arm/arm.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "graspmap/core/error.hpp"
#include "graspmap/core/files.hpp"
#include "graspmap/core/random.hpp"
#include "graspmap/io/urdf.hpp"
#include "test_helpers.hpp"

namespace {

using graspmap::InputError;
using graspmap::arm::Arm;

Arm gen3() {
  return graspmap::io::loadArmUrdf(graspmap::test::sourceDir() + "/config/arms/kinova_gen3.urdf");
}

Eigen::VectorXd vec(std::initializer_list<double> v) {
  Eigen::VectorXd q(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double x : v) q[i++] = x;
  return q;
}

Eigen::VectorXd randomWithinLimits(const Arm& a, graspmap::SplitMix64& rng) {
  const Eigen::VectorXd lo = a.lowerLimits(), hi = a.upperLimits();
  Eigen::VectorXd q(a.dofs());
  for (int i = 0; i < a.dofs(); ++i) q[i] = lo[i] + (hi[i] - lo[i]) * rng.uniform();
  return q;
}

TEST(Arm, Gen3UrdfHasSevenJointsWithThePublishedLimits) {
  const Arm a = gen3();
  EXPECT_EQ(a.name, "kinova_gen3_7dof");
  EXPECT_EQ(a.base_link, "base_link");
  EXPECT_EQ(a.flange_link, "end_effector_link");  // the end of the unbranched chain
  ASSERT_EQ(a.dofs(), 7);
  EXPECT_EQ(a.joints.size(), 8u);  // and the fixed end-effector joint
  EXPECT_EQ(a.jointNames(),
            (std::vector<std::string>{"joint_1", "joint_2", "joint_3", "joint_4", "joint_5", "joint_6", "joint_7"}));
  const Eigen::VectorXd hi = a.upperLimits();
  EXPECT_EQ(hi[1], 2.24);
  EXPECT_EQ(hi[3], 2.57);
  EXPECT_EQ(hi[5], 2.09);
  EXPECT_EQ(hi[0], std::numbers::pi);  // continuous: [-pi, pi] for sampling
  EXPECT_EQ(a.joints[0].type, graspmap::arm::JointType::Continuous);
}

TEST(Arm, Gen3ForwardKinematicsMatchesThePublishedPoses) {
  const Arm a = gen3();
  const Eigen::Vector3d zero = graspmap::arm::forwardKinematics(a, Eigen::VectorXd::Zero(7)).translation();
  // At q = 0 the arm stands upright: the link lengths along the vertical add up (0.15643 + 0.12838 +
  // 0.21038 + 0.21038 + 0.20843 + 0.10593 + 0.10593 + 0.061525 = 1.187385 m), the small lateral
  // offsets to y = -(0.005375 + 3 x 0.006375 + 2 x 0.00017505) = -0.0248501 m;
  // published: (0, -0.025, 1.187).
  EXPECT_NEAR(zero.x(), 0.0, 1e-12);
  EXPECT_NEAR(zero.y(), -0.0248501, 1e-9);
  EXPECT_NEAR(zero.z(), 1.187385, 1e-9);
  EXPECT_NEAR(zero.y(), -0.025, 5e-4);
  EXPECT_NEAR(zero.z(), 1.187, 5e-4);
  const Eigen::Vector3d p =
      graspmap::arm::forwardKinematics(a, vec({0, 0.26, 3.14, -2.27, 0, 0.96, 1.57})).translation();
  EXPECT_NEAR(p.x(), 0.456, 1.5e-3);
  EXPECT_NEAR(p.y(), 0.002, 1.5e-3);
  EXPECT_NEAR(p.z(), 0.434, 1.5e-3);
}

TEST(Arm, JacobianIsTheDerivativeOfForwardKinematics) {
  Arm a = gen3();
  a.mount.translation() = Eigen::Vector3d(0.01, -0.02, 0.12);  // a hand frame off the flange
  graspmap::SplitMix64 rng(5);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q = randomWithinLimits(a, rng);
    const auto J = graspmap::arm::jacobian(a, q);
    const double h = 1e-6;
    for (int k = 0; k < 7; ++k) {
      Eigen::VectorXd qp = q, qm = q;
      qp[k] += h;
      qm[k] -= h;
      const Eigen::Isometry3d tp = graspmap::arm::forwardKinematics(a, qp),
                              tm = graspmap::arm::forwardKinematics(a, qm);
      const Eigen::Vector3d v = (tp.translation() - tm.translation()) / (2 * h);
      const Eigen::AngleAxisd w(tp.linear() * tm.linear().transpose());
      const Eigen::Vector3d omega = w.angle() * w.axis() / (2 * h);
      EXPECT_LT((J.col(k).head<3>() - v).norm(), 1e-7) << "joint " << k;
      EXPECT_LT((J.col(k).tail<3>() - omega).norm(), 1e-7) << "joint " << k;
    }
  }
}

TEST(Arm, IkReturnsToRandomReachablePosesWithinTheLimits) {
  const Arm a = gen3();
  graspmap::SplitMix64 rng(7);
  int converged = 0, total = 200;
  for (int trial = 0; trial < total; ++trial) {
    const Eigen::VectorXd q = randomWithinLimits(a, rng);
    const Eigen::Isometry3d target = graspmap::arm::forwardKinematics(a, q);
    const auto r = graspmap::arm::solveIk(a, target, Eigen::VectorXd());
    if (r.status != graspmap::arm::IkStatus::Converged) continue;
    ++converged;
    EXPECT_TRUE(a.withinLimits(r.q)) << r.q.transpose();
    const Eigen::Isometry3d back = graspmap::arm::forwardKinematics(a, r.q);
    EXPECT_LT((back.translation() - target.translation()).norm(), 1e-6);
    EXPECT_LT(Eigen::AngleAxisd(back.linear() * target.linear().transpose()).angle(), 1e-6);
  }
  EXPECT_GE(converged, total * 99 / 100) << converged << " of " << total;
}

TEST(Arm, IkIsDeterministicAndStartsFromTheSeed) {
  const Arm a = gen3();
  const Eigen::VectorXd q = vec({0.3, 0.5, -0.2, 1.4, 0.1, 0.9, -0.4});
  const Eigen::Isometry3d target = graspmap::arm::forwardKinematics(a, q);
  const auto r1 = graspmap::arm::solveIk(a, target, Eigen::VectorXd());
  const auto r2 = graspmap::arm::solveIk(a, target, Eigen::VectorXd());
  ASSERT_EQ(r1.status, graspmap::arm::IkStatus::Converged);
  EXPECT_EQ(r1.q, r2.q);
  EXPECT_EQ(r1.iterations, r2.iterations);
  // From a seed next to a solution the first start converges, near it (the arm is redundant: along
  // its self-motion the solution need not be q itself).
  const auto near = graspmap::arm::solveIk(a, target, q + Eigen::VectorXd::Constant(7, 0.01));
  ASSERT_EQ(near.status, graspmap::arm::IkStatus::Converged);
  EXPECT_EQ(near.starts, 1);
  EXPECT_LT((near.q - q).norm(), 0.05);
}

TEST(Arm, IkReportsUnreachableAndInvalidTargets) {
  const Arm a = gen3();
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() = Eigen::Vector3d(2.0, 0.0, 0.5);  // beyond the 1.19 m reach
  graspmap::arm::IkOptions o;
  o.restarts = 5;
  const auto r = graspmap::arm::solveIk(a, far, Eigen::VectorXd(), o);
  EXPECT_EQ(r.status, graspmap::arm::IkStatus::NotReached);
  EXPECT_GT(r.position_error, 0.7);
  EXPECT_TRUE(a.withinLimits(r.q));
  Eigen::Isometry3d nan = Eigen::Isometry3d::Identity();
  nan.translation().x() = std::nan("");
  EXPECT_EQ(graspmap::arm::solveIk(a, nan, Eigen::VectorXd()).status, graspmap::arm::IkStatus::InvalidInput);
  EXPECT_EQ(graspmap::arm::solveIk(a, far, Eigen::VectorXd::Zero(3)).status, graspmap::arm::IkStatus::InvalidInput);
  EXPECT_THROW_MSG((void)graspmap::arm::forwardKinematics(a, Eigen::VectorXd::Zero(6)), InputError,
                   "6 joint values for 7 joints");
}

TEST(Arm, MountPlacesTheHandFrameOnTheFlange) {
  Arm a = gen3();
  const Eigen::VectorXd q = vec({0.1, -0.3, 0.2, 1.0, -0.5, 0.7, 0.3});
  const Eigen::Isometry3d flange = graspmap::arm::flangePose(a, q);
  a.mount = Eigen::Translation3d(0, 0, 0.1) * Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ());
  const Eigen::Isometry3d hand = graspmap::arm::forwardKinematics(a, q);
  EXPECT_LT((hand.translation() - (flange.translation() + 0.1 * flange.linear().col(2))).norm(), 1e-12);
}

std::string urdf(const std::string& joints,
                 const std::string& links = "<link name='a'/><link name='b'/><link name='c'/>") {
  return "<?xml version='1.0'?><robot name='r'>" + links + joints + "</robot>";
}

TEST(Arm, UrdfRefusalsNameTheFileAndTheJoint) {
  using graspmap::io::parseArmUrdf;
  const std::string j1 =
      "<joint name='j1' type='revolute'><parent link='a'/><child link='b'/><axis xyz='0 0 1'/>"
      "<limit lower='-1' upper='1' effort='1' velocity='1'/></joint>";
  const std::string j2 =
      "<joint name='j2' type='revolute'><parent link='b'/><child link='c'/><axis xyz='0 0 2'/>"
      "<limit lower='-1' upper='1' effort='1' velocity='1'/></joint>";
  const Arm ok = parseArmUrdf(urdf(j1 + j2), "ok.urdf");
  EXPECT_EQ(ok.dofs(), 2);
  EXPECT_EQ(ok.joints[1].axis, Eigen::Vector3d::UnitZ());  // normalised
  EXPECT_THROW_MSG((void)parseArmUrdf("<robot name='r'><link", "x.urdf"), InputError, "x.urdf: not a valid URDF");
  EXPECT_THROW_MSG((void)parseArmUrdf("", "e.urdf"), InputError, "e.urdf: not a valid URDF");
  EXPECT_THROW_MSG((void)parseArmUrdf(urdf(j1 + j2), "b.urdf", {"nowhere", ""}), InputError,
                   "b.urdf: no link 'nowhere' (base_link)");
  EXPECT_THROW_MSG((void)parseArmUrdf(urdf(j1 + j2), "f.urdf", {"c", "a"}), InputError,
                   "f.urdf: link 'a' is not below link 'c'");
  const std::string branch = "<joint name='j3' type='fixed'><parent link='a'/><child link='d'/></joint>";
  EXPECT_THROW_MSG(
      (void)parseArmUrdf(urdf(j1 + j2 + branch, "<link name='a'/><link name='b'/><link name='c'/><link name='d'/>"),
                         "t.urdf"),
      InputError, "t.urdf: the tree branches at link 'a' (b, d): give the flange link (--flange)");
  const std::string nolimit =
      "<joint name='j1' type='prismatic'><parent link='a'/><child link='b'/><axis xyz='1 0 0'/></joint>";
  EXPECT_THROW((void)parseArmUrdf(urdf(nolimit + j2), "l.urdf"), InputError);  // urdfdom or ours: a limit is required
  const std::string zero =
      "<joint name='jz' type='revolute'><parent link='a'/><child link='b'/><axis xyz='0 0 0'/>"
      "<limit lower='-1' upper='1' effort='1' velocity='1'/></joint>";
  EXPECT_THROW_MSG((void)parseArmUrdf(urdf(zero + j2), "z.urdf"), InputError, "z.urdf: joint 'jz': zero axis");
  const std::string floating = "<joint name='jf' type='floating'><parent link='a'/><child link='b'/></joint>";
  EXPECT_THROW_MSG((void)parseArmUrdf(urdf(floating + j2), "fl.urdf"), InputError,
                   "fl.urdf: joint 'jf': floating and planar joints are not supported");
  const std::string inverted =
      "<joint name='ji' type='revolute'><parent link='a'/><child link='b'/><axis xyz='0 0 1'/>"
      "<limit lower='1' upper='-1' effort='1' velocity='1'/></joint>";
  EXPECT_THROW_MSG((void)parseArmUrdf(urdf(inverted + j2), "i.urdf"), InputError,
                   "i.urdf: joint 'ji': limits [1, -1] must be finite and ordered");
  const std::string fixed_only = "<joint name='j0' type='fixed'><parent link='a'/><child link='b'/></joint>";
  EXPECT_THROW_MSG((void)parseArmUrdf(urdf(fixed_only, "<link name='a'/><link name='b'/>"), "n.urdf"), InputError,
                   "n.urdf: the chain a -> b has no moving joint");
  EXPECT_THROW_MSG((void)graspmap::io::loadArmUrdf("/nonexistent/arm.urdf"), InputError, "/nonexistent/arm.urdf");
}

// A joint from the last link back to an earlier one makes the links a cycle: urdfdom accepts the
// file (it finds a root elsewhere or none), and the flange search must not follow the cycle for ever.
TEST(Arm, UrdfJointLoopIsRefusedNotFollowed) {
  using graspmap::io::parseArmUrdf;
  const std::string chain =
      "<joint name='j1' type='revolute'><parent link='a'/><child link='b'/><axis xyz='0 0 1'/>"
      "<limit lower='-1' upper='1' effort='1' velocity='1'/></joint>"
      "<joint name='j2' type='revolute'><parent link='b'/><child link='c'/><axis xyz='0 0 1'/>"
      "<limit lower='-1' upper='1' effort='1' velocity='1'/></joint>";
  const std::string back =
      "<joint name='j3' type='revolute'><parent link='c'/><child link='b'/><axis xyz='0 0 1'/>"
      "<limit lower='-1' upper='1' effort='1' velocity='1'/></joint>";
  bool refused = false;
  try {
    (void)parseArmUrdf(urdf(chain + back), "loop.urdf", {"a", ""});
  } catch (const InputError& e) {
    refused = true;
    EXPECT_NE(std::string(e.what()).find("loop.urdf: "), std::string::npos) << e.what();
  }
  EXPECT_TRUE(refused);
  // A flange given explicitly: the walk up from it must not loop either.
  EXPECT_THROW_MSG((void)parseArmUrdf(urdf(chain + back), "up.urdf", {"a", "c"}), InputError, "up.urdf: ");
}

// A <mimic> joint's value follows another joint's: sampling it as a free joint would give poses the
// arm cannot take, so the chain refuses it.
TEST(Arm, UrdfMimicJointIsRefused) {
  const std::string mimic =
      "<joint name='j1' type='revolute'><parent link='a'/><child link='b'/><axis xyz='0 0 1'/>"
      "<limit lower='-1' upper='1' effort='1' velocity='1'/></joint>"
      "<joint name='j2' type='revolute'><parent link='b'/><child link='c'/><axis xyz='0 0 1'/>"
      "<limit lower='-1' upper='1' effort='1' velocity='1'/><mimic joint='j1' multiplier='1'/></joint>";
  EXPECT_THROW_MSG((void)graspmap::io::parseArmUrdf(urdf(mimic), "m.urdf"), InputError,
                   "m.urdf: joint 'j2' mimics joint 'j1': mimic joints are not supported in an arm");
}

// A file nested far deeper than any robot (60,000 elements, 420 KB, under the size cap) is refused
// at once with one line, before the XML parser recurses into it.
TEST(Arm, UrdfNestedTooDeepIsRefusedQuickly) {
  std::string deep = "<?xml version='1.0'?><robot name='r'><link name='a'/>";
  for (int i = 0; i < 60000; ++i) deep += "<x>";
  for (int i = 0; i < 60000; ++i) deep += "</x>";
  deep += "</robot>";
  EXPECT_THROW_MSG((void)graspmap::io::parseArmUrdf(deep, "deep.urdf"), InputError,
                   "deep.urdf: not a valid URDF: elements nested deeper than 64 levels");
}

}  // namespace

// ---- The reachability map ----

#include "graspmap/arm/reach.hpp"

namespace {

graspmap::arm::ReachMap smallGen3Map(int threads) {
  graspmap::arm::ReachOptions o;
  o.resolution = 0.1;
  o.orientations = 64;
  o.samples = 60000;
  o.checks = 2;
  o.threads = threads;
  return graspmap::arm::buildReachMap(gen3(), o);
}

const graspmap::arm::ReachMap& smallMap() {
  static const graspmap::arm::ReachMap m = smallGen3Map(2);
  return m;
}

TEST(Reach, Gen3IsAxialAndAnArmWithAFixedTurnIsNot) {
  EXPECT_TRUE(graspmap::arm::isAxial(gen3()));
  Arm tilted = gen3();
  tilted.joints[0].origin.translation().x() = 0.05;  // joint 1 off the base z axis
  EXPECT_FALSE(graspmap::arm::isAxial(tilted));
  Arm limited = gen3();
  limited.joints[0].type = graspmap::arm::JointType::Revolute;
  limited.joints[0].lower = -1.0;
  limited.joints[0].upper = 1.0;
  EXPECT_FALSE(graspmap::arm::isAxial(limited));
  EXPECT_TRUE(smallMap().axial);
  EXPECT_EQ(smallMap().dims.ny, 1);
}

TEST(Reach, OneThreadGivesTheSameBytesAsTwo) {
  EXPECT_EQ(graspmap::arm::serializeReachMap(smallGen3Map(1)), graspmap::arm::serializeReachMap(smallMap()));
}

TEST(Reach, LookupIsInvariantUnderTurnsAboutTheBaseAxis) {
  const auto& m = smallMap();
  graspmap::SplitMix64 rng(21);
  const Arm a = gen3();
  for (int i = 0; i < 200; ++i) {
    const Eigen::Isometry3d t = graspmap::arm::forwardKinematics(a, randomWithinLimits(a, rng));
    const Eigen::Isometry3d turned = Eigen::Isometry3d(Eigen::AngleAxisd(2.0 * i, Eigen::Vector3d::UnitZ())) * t;
    EXPECT_EQ(m.lookup(t), m.lookup(turned)) << i;
  }
}

// Every pose the map calls reachable in all its cell's checks is reachable for IK from scratch at
// the cell's centre; poses beyond the arm's reach are never called reachable; and most poses the
// arm reaches (forward kinematics of independent random configurations) are found.
TEST(Reach, ReachedCellsAreReachableAndMostReachablePosesAreFound) {
  const auto& m = smallMap();
  const Arm a = gen3();
  std::size_t full = 0, confirmed = 0;
  for (std::size_t c = 0; c < m.value.size(); c += 7) {
    if (m.value[c] != 255) continue;
    ++full;
    const std::size_t B = m.bins.size();
    Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
    target.linear() = m.bins[c % B].toRotationMatrix();
    target.translation() = m.voxelCenter(c / B);
    if (graspmap::arm::solveIk(a, target, Eigen::VectorXd()).status == graspmap::arm::IkStatus::Converged) ++confirmed;
  }
  ASSERT_GT(full, 50u);
  EXPECT_EQ(confirmed, full);
  graspmap::SplitMix64 rng(99);
  int found = 0, total = 2000;
  for (int i = 0; i < total; ++i)
    if (m.lookup(graspmap::arm::forwardKinematics(a, randomWithinLimits(a, rng))) > 0) ++found;
  EXPECT_GT(found, total * 80 / 100) << found << " of " << total;
  for (double r : {1.3, 1.6, 3.0}) {
    Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
    far.translation() = Eigen::Vector3d(r, 0.0, 0.2);
    EXPECT_EQ(m.lookup(far), 0.0);
  }
}

TEST(Reach, FileRoundTripsAndRefusesDamage) {
  const auto& m = smallMap();
  const std::string bytes = graspmap::arm::serializeReachMap(m);
  const auto back = graspmap::arm::parseReachMap(bytes, "g.reach");
  EXPECT_TRUE(back == m);
  EXPECT_EQ(back.value, m.value);
  EXPECT_EQ(back.arm.dofs(), 7);
  std::string flipped = bytes;
  flipped[bytes.size() / 2] ^= 0x10;
  EXPECT_THROW_MSG((void)graspmap::arm::parseReachMap(flipped, "f.reach"), InputError,
                   "f.reach: corrupted: payload checksum mismatch");
  EXPECT_THROW_MSG((void)graspmap::arm::parseReachMap(bytes.substr(0, bytes.size() - 10), "t.reach"), InputError,
                   "t.reach: truncated");
  EXPECT_THROW_MSG((void)graspmap::arm::parseReachMap(bytes.substr(0, 12), "h.reach"), InputError, "h.reach: truncated");
  std::string magic = bytes;
  magic[0] = 'X';
  EXPECT_THROW_MSG((void)graspmap::arm::parseReachMap(magic, "m.reach"), InputError,
                   "m.reach: not a graspmap reachability file (bad magic)");
  std::string newer = bytes;
  newer[8] = 9;
  EXPECT_THROW_MSG((void)graspmap::arm::parseReachMap(newer, "n.reach"), InputError,
                   "n.reach: format version 9 is newer than this tool's 1");
  // Grid sizes whose product wraps to 0 in 64 bits (2^21 x 2^21 x 2^22) with no cell stored.
  graspmap::arm::ReachMap wrap = m;
  wrap.dims = {1 << 21, 1 << 21, 1 << 22};
  wrap.value.clear();
  EXPECT_THROW_MSG((void)graspmap::arm::parseReachMap(graspmap::arm::serializeReachMap(wrap), "w.reach"), InputError,
                   "w.reach: corrupt grid");
  graspmap::arm::ReachMap wide = m;  // each size fits, the product (2^33 voxels) does not
  wide.dims = {1 << 11, 1 << 11, 1 << 11};
  wide.value.clear();
  EXPECT_THROW_MSG((void)graspmap::arm::parseReachMap(graspmap::arm::serializeReachMap(wide), "v.reach"), InputError,
                   "v.reach: corrupt grid");
  graspmap::arm::ReachOptions bad;
  bad.resolution = 0.0;
  EXPECT_THROW_MSG((void)graspmap::arm::buildReachMap(gen3(), bad), InputError,
                   "reach.resolution = 0: must be in [0.005, 1] m");
}

}  // namespace

// ---- The selector's reach filter ----

#include "graspmap/fixture/fixture.hpp"
#include "graspmap/map/map_file.hpp"

namespace {

struct FilterCase {
  graspmap::map::GraspMap map = graspmap::map::loadMap(graspmap::test::sourceDir() + "/maps/cylinder_study.gmap");
  graspmap::fixture::FixtureConfig config;
  Eigen::Vector3d p_msr{0.3, 0.0, 0.05}, v_user{-0.1, 0.0, 0.0};
  Eigen::Quaterniond q{Eigen::AngleAxisd(-std::numbers::pi / 2, Eigen::Vector3d::UnitY())};
  Eigen::Isometry3d placed(double x, double y, double z) const {
    return Eigen::Isometry3d(Eigen::Translation3d(x, y, z));
  }
};

TEST(ReachFilter, OffOrPermissiveGivesThePlainSelectorsTarget) {
  FilterCase c;
  graspmap::fixture::TargetSelector plain(c.map, c.config), filtered(c.map, c.config);
  const auto t0 = plain.select(c.p_msr, c.q, c.v_user, c.q);
  ASSERT_TRUE(t0.valid);
  graspmap::fixture::ReachFilter f;
  f.reach = &smallMap();
  f.object_in_base = c.placed(0.55, 0.0, 0.25);
  f.min_fraction = 0.0;  // drops nothing
  f.verify_ik = false;
  filtered.setReachFilter(f);
  const auto t1 = filtered.select(c.p_msr, c.q, c.v_user, c.q);
  EXPECT_EQ(t1.pose, t0.pose);
  EXPECT_EQ(t1.lambda, t0.lambda);
  EXPECT_EQ(filtered.filterStats().dropped, 0u);
  EXPECT_GT(filtered.filterStats().rated, 0u);
}

TEST(ReachFilter, AnObjectOutOfReachLeavesNoTarget) {
  FilterCase c;
  graspmap::fixture::TargetSelector s(c.map, c.config);
  graspmap::fixture::ReachFilter f;
  f.reach = &smallMap();
  f.object_in_base = c.placed(3.0, 0.0, 0.2);  // 3 m away: beyond the Gen3's 1.2 m
  s.setReachFilter(f);
  const auto t = s.select(c.p_msr, c.q, c.v_user, c.q);
  EXPECT_FALSE(t.valid);
  EXPECT_EQ(s.filterStats().dropped, s.filterStats().rated);
}

// The verified target is one the arm reaches: FK of its joint values is the target hand pose, and
// it is the best-rated candidate that IK confirms (every better one was refused by IK or the map).
TEST(ReachFilter, TheVerifiedTargetIsReachedByItsJointValues) {
  FilterCase c;
  const Arm a = gen3();
  int valid = 0;
  // The hand comes from the object's +x side pointing along -x: from behind an object at -x of the
  // base the arm reaches it; past an object at +x (reaching round it, pointing back) it does not.
  for (const Eigen::Vector3d& at : {Eigen::Vector3d(-0.6, 0.0, 0.25), Eigen::Vector3d(-0.5, 0.3, 0.0),
                                    Eigen::Vector3d(-0.7, -0.2, 0.5), Eigen::Vector3d(0.55, 0.0, 0.25)}) {
    graspmap::fixture::TargetSelector s(c.map, c.config);
    graspmap::fixture::ReachFilter f;
    f.reach = &smallMap();
    f.object_in_base = c.placed(at.x(), at.y(), at.z());
    s.setReachFilter(f);
    const auto t = s.select(c.p_msr, c.q, c.v_user, c.q);
    const auto& st = s.filterStats();
    EXPECT_LE(st.verified, 4u);
    if (!t.valid) {
      EXPECT_EQ(st.rejected_by_ik, st.verified) << at.transpose();
      continue;
    }
    ASSERT_EQ(t.arm_q.size(), 7);
    EXPECT_TRUE(a.withinLimits(t.arm_q));
    const Eigen::Isometry3d hand = f.object_in_base * (Eigen::Translation3d(t.position) * t.orientation);
    const Eigen::Isometry3d fk = graspmap::arm::forwardKinematics(a, t.arm_q);
    EXPECT_LT((fk.translation() - hand.translation()).norm(), 1e-6) << at.transpose();
    EXPECT_LT(Eigen::AngleAxisd(fk.linear() * hand.linear().transpose()).angle(), 1e-6);
    EXPECT_GE(smallMap().lookup(hand), f.min_fraction);
    EXPECT_EQ(st.verified, st.rejected_by_ik + 1);
    ++valid;
  }
  EXPECT_GE(valid, 3);  // the placements within reach give targets
}

}  // namespace

// ---- The study with the arm (the paper's failure mode and its cure) ----

#include "graspmap/io/replay_io.hpp"
#include "graspmap/sim/study.hpp"

namespace {

/// The study's map and the Gen3 table scene (config/scenes/gen3_table.yaml), with the arm set-up
/// the scene gives: the small reach map of these tests, the object's placement and the reach
/// fraction, the filter on.
struct StudyScene {
  graspmap::map::GraspMap map;
  graspmap::io::Scene scene;
  graspmap::sim::ArmSetup arm;
};

StudyScene studyScene() {
  StudyScene s;
  s.map = graspmap::map::loadMap(graspmap::test::sourceDir() + "/maps/cylinder_study.gmap");
  s.scene = graspmap::io::parseScene(graspmap::readFile(graspmap::test::sourceDir() + "/config/scenes/gen3_table.yaml"),
                                     "gen3_table.yaml");
  s.arm.reach = &smallMap();
  s.arm.object_in_base = s.scene.object_in_base;
  s.arm.min_fraction = s.scene.min_fraction;
  return s;
}

TEST(ArmStudy, TheReachFilterRemovesTheFailuresOfUnreachableTargets) {
  const StudyScene ss = studyScene();
  const auto& map = ss.map;
  graspmap::sim::StudyOptions o;
  o.participants = 1;
  o.repetitions = 1;
  graspmap::sim::ArmSetup arm = ss.arm;
  // The arm's failures: the target grasp unreachable at the trigger, or (since the far trigger waits
  // for the buffer zone, issue 32) the hand held back on the way to it, where the arm stretched out
  // towards a target out of its reach.
  int arm_failed = 0;
  // The oracle: IK with 400 starts from another seed than the simulation's 40.
  auto reachable = [&](std::int64_t pose) {
    const auto& mp = map.poses[static_cast<std::size_t>(pose)];
    const Eigen::Isometry3d hand =
        arm.object_in_base * (Eigen::Translation3d(mp.position.cast<double>()) *
                              Eigen::Quaterniond(mp.orientation.cast<double>()).normalized());
    graspmap::arm::IkOptions ik;
    ik.restarts = 400;
    ik.seed = 977;
    return graspmap::arm::solveIk(smallMap().arm, hand, {}, ik).status == graspmap::arm::IkStatus::Converged;
  };
  auto failures = [&](bool filter, int* arm_unreachable) {
    arm.reach_filter = filter;
    o.arm = arm;
    int failed = 0;
    *arm_unreachable = 0;
    arm_failed = 0;
    (void)graspmap::sim::runStudy(map, o, [&](const graspmap::sim::StudyTrial& t) {
      if (!t.metrics.success) ++failed;
      if (!t.metrics.success && (t.metrics.arm_unreachable || t.metrics.arm_blocked > 0)) ++arm_failed;
      if (t.metrics.arm_unreachable) {
        ++*arm_unreachable;
        EXPECT_EQ(t.metrics.failure.rfind(graspmap::sim::kArmCannotReachTarget, 0), 0u) << t.metrics.failure;
        EXPECT_NE(t.condition, graspmap::sim::Condition::Manual);  // only assisted trials have targets
        ASSERT_GE(t.metrics.target_pose, 0);
        EXPECT_FALSE(reachable(t.metrics.target_pose)) << "pose " << t.metrics.target_pose;
      }
      // Without the filter the paper's failure mode is the only one: every assisted failure is a
      // target out of the arm's reach (issue 32: not the tracking stalling on the way).
      if (!filter && !t.metrics.success && t.condition != graspmap::sim::Condition::Manual) {
        EXPECT_TRUE(t.metrics.arm_unreachable) << t.metrics.failure;
      }
    });
    return failed;
  };
  int unreachable_with = 0, unreachable_without = 0;
  const int with_filter = failures(true, &unreachable_with);
  const int arm_failed_with = arm_failed;
  const int without_filter = failures(false, &unreachable_without);
  EXPECT_EQ(unreachable_with, 0);  // every target the filtered selector gives is verified by IK
  EXPECT_GT(arm_failed, 0) << unreachable_without << " unreachable";
  EXPECT_EQ(unreachable_without, without_filter) << "every failure without the filter: an unreachable target";
  EXPECT_LT(arm_failed_with, arm_failed);
  EXPECT_LT(with_filter, without_filter);
}

TEST(ArmStudy, SceneFilesAreChecked) {
  using graspmap::io::parseScene;
  const auto s = parseScene("object_in_base: {position: [1, 2, 3], orientation: [0, 0, 0, 1]}\n", "s.yaml");
  EXPECT_EQ(s.object_in_base.translation(), Eigen::Vector3d(1, 2, 3));
  EXPECT_LT((s.object_in_base.linear() - Eigen::Matrix3d(Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitZ())))
                .norm(),
            1e-12);
  EXPECT_EQ(s.min_fraction, 0.5);
  EXPECT_THROW_MSG((void)parseScene("description: x\n", "a.yaml"), InputError,
                   "scene.object_in_base: missing (required)");
  EXPECT_THROW_MSG((void)parseScene("object_in_base: {position: [1, 2], orientation: [1, 0, 0, 0]}\n", "b.yaml"),
                   InputError, "scene.object_in_base.position: must be a list of 3 numbers");
  EXPECT_THROW_MSG((void)parseScene("object_in_base: {position: [1, 2, 3], orientation: [2, 0, 0, 0]}\n", "c.yaml"),
                   InputError, "scene.object_in_base.orientation: norm 2");
  EXPECT_THROW_MSG(
      (void)parseScene("object_in_base: {position: [1, 2, 3], orientation: [1, 0, 0, 0]}\nreach_min_fraction: 2\n",
                       "d.yaml"),
      InputError, "scene.reach_min_fraction: 2 (must be in [0, 1])");
  EXPECT_THROW_MSG(
      (void)parseScene("object_in_base: {position: [1, 2, 3], orientation: [1, 0, 0, 0]}\nextra: 1\n", "e.yaml"),
      InputError, "e.yaml");
  EXPECT_THROW_MSG((void)parseScene("object_in_base: [unclosed\n", "f.yaml"), InputError, "f.yaml");
}

}  // namespace

namespace {

// A hand the arm cannot carry any further: the steps it takes between two 100 Hz arm checks are
// undone at the failing check, so they are not travelled. The path length counts only the motion
// the arm followed: at most 10 steps of the command per successful check.
TEST(ArmStudy, UndoneStepsAreNotCountedInThePathLength) {
  const StudyScene ss = studyScene();
  const auto& map = ss.map;
  graspmap::sim::ArmSetup arm = ss.arm;
  arm.reach_filter = false;
  arm.min_fraction = graspmap::sim::ArmSetup{}.min_fraction;  // as this test was written: the set-up's own
  const Eigen::Quaterniond q0 = graspmap::sim::studyStartOrientation();
  const Eigen::Vector3d start = map.object.center_of_mass + graspmap::sim::kStudyDistance * Eigen::Vector3d::UnitX();
  // The highest start above the study's easy start that the arm still reaches, by bisection.
  auto reachable = [&](double z) {
    const Eigen::Vector3d tcp = start + Eigen::Vector3d(0, 0, z);
    const Eigen::Isometry3d hand =
        arm.object_in_base * (Eigen::Translation3d(graspmap::sim::wristFromTcp(map, tcp, q0)) * q0);
    graspmap::arm::IkOptions o;
    o.restarts = 40;
    return graspmap::arm::solveIk(smallMap().arm, hand, {}, o).status == graspmap::arm::IkStatus::Converged;
  };
  double lo = 0.0, hi = 2.0;
  ASSERT_TRUE(reachable(lo));
  ASSERT_FALSE(reachable(hi));
  for (int i = 0; i < 30; ++i) (reachable(0.5 * (lo + hi)) ? lo : hi) = 0.5 * (lo + hi);
  graspmap::sim::SimConfig cfg;
  cfg.condition = graspmap::sim::Condition::Manual;
  cfg.fixture = graspmap::sim::studyZones(map);
  cfg.arm = arm;
  cfg.check_collisions = false;
  cfg.time_limit = 2.0;
  const double speed = 0.05;
  const graspmap::sim::Operator upward = [&](const graspmap::sim::OperatorInput&) {
    return std::make_pair(Eigen::Vector3d(0, 0, speed), false);
  };
  const graspmap::sim::Metrics m = graspmap::sim::simulate(map, cfg, start + Eigen::Vector3d(0, 0, lo), q0, upward);
  ASSERT_FALSE(m.arm_unreachable) << m.failure;
  const auto checks = static_cast<std::int64_t>(std::llround(cfg.time_limit / cfg.selector_period));
  ASSERT_GT(m.arm_blocked, checks / 2) << "the arm should fail to follow most of the time";
  // At most 10 steps of the command per check the arm passed (the undone ones count nothing).
  const double followed = static_cast<double>(checks + 1 - m.arm_blocked) * 10 * speed * cfg.dt;
  EXPECT_LE(m.path_length, followed + 1e-9);
  EXPECT_GE(m.path_length, 0.0);
}

}  // namespace

namespace {

// The path-aware filter (docs/arm.md "The study with the arm"): with it no assisted trial of the
// scene fails; with the first slice's target-only filter some do, because the arm cannot follow
// the hand on the way to targets whose pose it reaches.
TEST(ArmStudy, ThePathAwareFilterLeavesNoAssistedTrialFailing) {
  const StudyScene ss = studyScene();
  const auto& map = ss.map;
  graspmap::sim::StudyOptions o;
  o.participants = 4;  // with 2 the target-only filter has no failing trial either
  o.repetitions = 1;
  graspmap::sim::ArmSetup arm = ss.arm;
  auto run = [&](bool path_aware, std::int64_t* blocked, std::int64_t* dropped) {
    arm.path_aware = path_aware;
    o.arm = arm;
    int failed = 0;
    *blocked = 0;
    *dropped = 0;
    (void)graspmap::sim::runStudy(map, o, [&](const graspmap::sim::StudyTrial& t) {
      if (t.condition == graspmap::sim::Condition::Manual) return;
      if (!t.metrics.success) ++failed;
      *blocked += t.metrics.arm_blocked;
      *dropped += t.metrics.arm_retargets;
      EXPECT_FALSE(t.metrics.arm_unreachable) << t.metrics.failure;
    });
    return failed;
  };
  std::int64_t blocked_path = 0, dropped_path = 0, blocked_pose = 0, dropped_pose = 0;
  const int with_path = run(true, &blocked_path, &dropped_path);
  const int pose_only = run(false, &blocked_pose, &dropped_pose);
  EXPECT_EQ(with_path, 0);
  EXPECT_GT(pose_only, 0);                     // 2 of 48 assisted trials time out, the arm stopped on the way
  EXPECT_GT(blocked_pose, 100);                // 1,939 checks at which the arm could not follow
  EXPECT_LT(blocked_path, blocked_pose / 10);  // none
  EXPECT_EQ(dropped_pose, 0);                  // the target-only filter never falls back
}

}  // namespace

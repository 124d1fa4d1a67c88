// Independent re-check of stored map poses (tests/validity/independent_check.hpp): no lib/collision,
// no FCL, no generator code; dense points of every hand part against the CGAL inside test, and dense
// mesh surface points against every part.

#include "independent_check.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <iostream>
#include <random>

#include "graspmap/core/error.hpp"
#include "graspmap/generate/generate.hpp"
#include "graspmap/hand/kinematics.hpp"
#include "graspmap/io/object_io.hpp"
#include "graspmap/object/object_model.hpp"
#include "hand_fixtures.hpp"
#include "test_helpers.hpp"

using namespace graspmap;
using validity::CheckOptions;
using validity::IndependentChecker;
using validity::Part;

namespace {

const std::string kSource = GRASPMAP_SOURCE_DIR;

std::string failureList(const validity::Report& r, std::size_t max = 40) {
  std::ostringstream s;
  for (std::size_t i = 0; i < r.failures.size() && i < max; ++i) s << "  " << r.failures[i].str() << "\n";
  if (r.failures.size() > max) s << "  ... and " << (r.failures.size() - max) << " more\n";
  return s.str();
}

void printSummary(const std::string& what, const validity::Report& r, double seconds) {
  std::cout << "[validity] " << what << ": " << r.poses_checked << " poses re-checked, " << r.poses_failed
            << " failing (" << r.failures.size() << " failures); " << r.parts_tested << " parts near the object, "
            << r.lattice_queries << " lattice queries, " << r.surface_points_tested << " surface points tested; "
            << seconds << " s\n";
  for (const auto& f : r.failures) std::cout << "[validity]   " << f.str() << "\n";
}

validity::Report timedCheck(const IndependentChecker& checker, const map::GraspMap& m, const std::string& what) {
  const auto t0 = std::chrono::steady_clock::now();
  validity::Report r = checker.checkMap(m);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  printSummary(what, r, s);
  return r;
}

const object::ObjectModel& smallCylinder() {
  static const object::ObjectModel m = [] {
    object::ObjectOptions opt;
    opt.sampling.spacing = 0.004;
    return object::buildObjectModel(object::makeCylinder(0.03, 0.1, 48), "cylinder", opt);
  }();
  return m;
}

const map::GraspMap& smallCylinderMap() {
  static const map::GraspMap m = [] {
    generate::GenerateOptions o;
    o.sigma = 0.02;
    o.orientations = 200;
    o.threads = 2;
    generate::GenerateStats st;
    const auto t0 = std::chrono::steady_clock::now();
    map::GraspMap g = generate::generateMap(smallCylinder(), test::dlrHand(), o, st);
    std::cout << "[validity] generated the small cylinder map: " << g.poses.size() << " poses in "
              << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() << " s\n";
    return g;
  }();
  return m;
}

const object::ObjectModel& mug() {
  static const object::ObjectModel m = [] {
    object::ObjectOptions opt;
    opt.sampling.spacing = 0.004;
    return io::loadObject(kSource + "/meshes/025_mug.ply", opt);
  }();
  return m;
}

const map::GraspMap& smallMugMap() {
  static const map::GraspMap m = [] {
    generate::GenerateOptions o;
    o.sigma = 0.02;
    o.orientations = 200;
    o.threads = 2;
    generate::GenerateStats st;
    const auto t0 = std::chrono::steady_clock::now();
    map::GraspMap g = generate::generateMap(mug(), test::dlrHand(), o, st);
    std::cout << "[validity] generated the small mug map: " << g.poses.size() << " poses in "
              << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() << " s\n";
    return g;
  }();
  return m;
}

/// A few poses only, for the tests that break one pose on purpose.
const map::GraspMap& tinyCylinderMap() {
  static const map::GraspMap m = [] {
    generate::GenerateOptions o;
    o.sigma = 0.03;
    o.orientations = 60;
    o.threads = 2;
    generate::GenerateStats st;
    return generate::generateMap(smallCylinder(), test::dlrHand(), o, st);
  }();
  return m;
}

const IndependentChecker& smallCylinderChecker() {
  static const IndependentChecker c(*smallCylinder().mesh, test::dlrHand());
  return c;
}

// Own forward kinematics, straight from docs/hand-format.md: T = base * prod(origin_k * Rot(axis_k, q_k)).
std::vector<Eigen::Isometry3d> ownChain(const hand::Finger& f, const Eigen::VectorXd& q_act, Eigen::Vector3d& tip) {
  std::vector<double> q(f.joints.size(), 0.0);
  std::size_t a = 0;
  for (std::size_t k = 0; k < f.joints.size(); ++k) {
    const hand::Joint& j = f.joints[k];
    if (j.actuated()) {
      q[k] = q_act[static_cast<Eigen::Index>(a++)];
    } else {
      q[k] = j.ratio * q[static_cast<std::size_t>(j.coupled_to)] + j.offset;
    }
  }
  std::vector<Eigen::Isometry3d> frames;
  Eigen::Isometry3d T = f.base;
  for (std::size_t k = 0; k < f.joints.size(); ++k) {
    T = T * f.joints[k].origin * Eigen::AngleAxisd(q[k], f.joints[k].axis.normalized());
    frames.push_back(T);
  }
  tip = T * f.tip;
  return frames;
}

std::string provenanceValue(const map::GraspMap& m, const std::string& key) {
  for (const auto& [k, v] : m.provenance) {
    if (k == key) return v;
  }
  return {};
}

/// The mesh a map was made for (scaled by the map's object.scale), checked against the map's
/// object bounding box.
std::optional<object::TriangleMesh> meshFor(const map::GraspMap& m, const std::string& mesh_path, std::string& why) {
  object::TriangleMesh mesh = object::weldVertices(io::readMesh(mesh_path));
  const std::string scale = provenanceValue(m, "object.scale");
  if (!scale.empty() && std::stod(scale) != 1.0) {
    mesh = object::transformed(mesh, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(), std::stod(scale));
  }
  Eigen::AlignedBox3d bb;
  for (const auto& v : mesh.vertices) bb.extend(v);
  if ((bb.min() - m.object.bbox_min).norm() > 1e-5 || (bb.max() - m.object.bbox_max).norm() > 1e-5) {
    std::ostringstream s;
    s << mesh_path << " has bounding box (" << bb.min().transpose() << ")-(" << bb.max().transpose()
      << "), the map's object has (" << m.object.bbox_min.transpose() << ")-(" << m.object.bbox_max.transpose() << ")";
    why = s.str();
    return std::nullopt;
  }
  return mesh;
}

enum class LoadResult { Loaded, OldVersion };

LoadResult loadOrOld(const std::string& path, map::GraspMap& out, std::string& message) {
  try {
    out = map::loadMap(path);
    return LoadResult::Loaded;
  } catch (const InputError& e) {
    message = e.what();
    if (message.find("format version 1") != std::string::npos) return LoadResult::OldVersion;
    throw;
  }
}

/// Re-checks every pose of a map file against its object: `mesh_path`, or when empty the file the
/// map's provenance names (object.file) in meshes/. Sets `skip` when the file is an old version 1.
void checkMapFile(const std::string& path, std::string mesh_path, std::string& skip) {
  const std::string name = std::filesystem::path(path).filename().string();
  map::GraspMap m;
  std::string message;
  if (loadOrOld(path, m, message) == LoadResult::OldVersion) {
    skip = name + ": " + message;
    return;
  }
  if (mesh_path.empty()) {
    const std::string file = provenanceValue(m, "object.file");
    ASSERT_FALSE(file.empty()) << name << ": no object.file in the provenance; name the mesh";
    mesh_path = kSource + "/meshes/" + std::filesystem::path(file).filename().string();
  }
  std::string why;
  const auto mesh = meshFor(m, mesh_path, why);
  ASSERT_TRUE(mesh.has_value()) << name << ": " << why;
  const IndependentChecker checker(*mesh, test::dlrHand());
  const validity::Report r = timedCheck(checker, m, name + " (" + std::filesystem::path(mesh_path).filename().string() + ")");
  EXPECT_GT(r.poses_checked, 0u) << name << " stores no pose";
  EXPECT_EQ(r.failures.size(), 0u) << name << ": " << r.poses_failed << " of " << r.poses_checked
                                   << " poses fail the independent check:\n"
                                   << failureList(r);
}

void checkShippedMap(const std::string& map_name, const std::string& mesh_name, std::string& skip) {
  checkMapFile(kSource + "/maps/" + map_name, kSource + "/meshes/" + mesh_name, skip);
}

bool anyFailureNames(const std::vector<validity::Failure>& fs, const std::string& part_substring,
                     const std::string& what_substring) {
  for (const auto& f : fs) {
    if (f.part.find(part_substring) != std::string::npos && f.what.find(what_substring) != std::string::npos) return true;
  }
  return false;
}

std::string list(const std::vector<validity::Failure>& fs) {
  std::string s;
  for (const auto& f : fs) s += "  " + f.str() + "\n";
  return s;
}

/// Mutation test of the oracle's sensitivity: each pose, the hand moved 1.5 mm along the inward
/// normal at the first finger's contact, must be reported with that fingertip penetrating beyond
/// the 0.5 mm tolerance.
void expectEveryPosePushedInFails(const IndependentChecker& checker, const map::GraspMap& m) {
  const std::string tip = m.fingers[0] + " fingertip";
  std::size_t caught = 0;
  for (std::size_t i = 0; i < m.poses.size(); ++i) {
    map::GraspMap bad = m;
    const Eigen::Vector3f n = bad.object.sample_normals[bad.poses[i].contacts[0]].normalized();
    bad.poses[i].position -= 0.0015f * n;
    std::vector<validity::Failure> fs;
    checker.checkPose(bad, i, -1, fs);
    if (anyFailureNames(fs, tip, "penetrates the object beyond the contact tolerance")) {
      ++caught;
    } else {
      ADD_FAILURE() << "pose " << i << " pushed 1.5 mm into the surface is not seen:\n" << list(fs);
    }
  }
  EXPECT_EQ(caught, m.poses.size());
  std::cout << "[validity] mutation: " << caught << " of " << m.poses.size()
            << " poses pushed 1.5 mm into the surface are reported\n";
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// The checker's own pieces.

TEST(ValidityGeometry, SegmentDistanceMatchesDenseSampling) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  auto rnd = [&] { return Eigen::Vector3d(u(rng), u(rng), u(rng)); };
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector3d p0 = rnd(), p1 = trial % 7 == 0 ? p0 : rnd(), q0 = rnd();
    const Eigen::Vector3d q1 = trial % 5 == 0 ? q0 + 0.3 * (p1 - p0) : rnd();  // includes parallel pairs
    double brute = std::numeric_limits<double>::infinity();
    const int n = 400;
    for (int i = 0; i <= n; ++i) {
      const Eigen::Vector3d x = p0 + (p1 - p0) * (static_cast<double>(i) / n);
      brute = std::min(brute, validity::pointSegmentDistance(x, q0, q1));
    }
    const double d = validity::segmentSegmentDistance(p0, p1, q0, q1);
    EXPECT_LE(d, brute + 1e-12);
    EXPECT_NEAR(d, brute, 0.1 / n) << trial;
  }
}

TEST(ValidityGeometry, ForwardKinematicsAgreesWithOwnChain) {
  const hand::HandModel h = test::dlrHand();
  std::mt19937 rng(3);
  for (const auto& f : h.fingers) {
    const Eigen::VectorXd lo = f.lowerLimits(), hi = f.upperLimits();
    for (int trial = 0; trial < 20; ++trial) {
      Eigen::VectorXd q(f.dofs());
      for (int k = 0; k < f.dofs(); ++k) q[k] = std::uniform_real_distribution<double>(lo[k], hi[k])(rng);
      Eigen::Vector3d tip;
      const auto frames = ownChain(f, q, tip);
      const hand::FingerPose fp = hand::forwardKinematics(f, q);
      ASSERT_EQ(fp.frames.size(), frames.size());
      for (std::size_t k = 0; k < frames.size(); ++k) EXPECT_LT((fp.frames[k].matrix() - frames[k].matrix()).norm(), 1e-12);
      EXPECT_EIGEN_NEAR(fp.tip, tip, 1e-12) << f.name;
    }
  }
}

TEST(ValidityChecker, ThinWallPiercedBetweenLatticePointsIsCaughtBySurfacePoints) {
  // A plate 1 mm thick (|z| <= 0.5 mm); a capsule crosses it along z. At a 4 mm lattice the
  // capsule's lattice layers lie at z = -2 mm and +2 mm: no lattice point is in the wall.
  const object::TriangleMesh plate = object::makeBox({0.1, 0.1, 0.001});
  const hand::HandModel h = test::dlrHand();
  const Part cap = Part::capsule("probe capsule", 0, {0.003, -0.002, -0.018}, {0.003, -0.002, 0.018}, 0.008);

  CheckOptions lattice_only;
  lattice_only.lattice_spacing = 0.004;
  lattice_only.use_surface_points = false;
  const IndependentChecker coarse(plate, h, lattice_only);
  EXPECT_FALSE(coarse.penetration(cap, 1e-6).has_value()) << "the coarse lattice was meant to miss the wall";

  CheckOptions surface_only = lattice_only;
  surface_only.use_lattice = false;
  surface_only.use_surface_points = true;
  const IndependentChecker surf(plate, h, surface_only);
  const auto what = surf.penetration(cap, 1e-6);
  ASSERT_TRUE(what.has_value()) << "the surface points miss the pierced 1 mm wall";
  EXPECT_NE(what->find("mesh surface point"), std::string::npos) << *what;

  // The default checker (0.5 mm lattice and surface points) sees it too, and a capsule 1 mm
  // beside the wall's edge is clear.
  const IndependentChecker full(plate, h);
  EXPECT_TRUE(full.penetration(cap, 1e-6).has_value());
  const Part beside = Part::capsule("beside", 0, {0.059, 0.0, -0.018}, {0.059, 0.0, 0.018}, 0.008);
  EXPECT_FALSE(full.penetration(beside, 1e-6).has_value());
  // A capsule that just touches the plate's top (gap 0.05 mm) is clear; 0.05 mm deeper it is not.
  const Part above = Part::capsule("above", 0, {-0.02, 0.01, 0.00855}, {0.02, 0.01, 0.00855}, 0.008);
  EXPECT_FALSE(full.penetration(above, 1e-6).has_value());
  const Part into = Part::capsule("into", 0, {-0.02, 0.01, 0.00845}, {0.02, 0.01, 0.00845}, 0.008);
  EXPECT_TRUE(full.penetration(into, 1e-6).has_value());
}

TEST(ValidityChecker, PartWhollyInsideIsCaughtByTheLattice) {
  // No surface point lies in a capsule buried in a 6 cm box: only the lattice test can see it.
  const object::TriangleMesh box = object::makeBox({0.06, 0.06, 0.06});
  const hand::HandModel h = test::dlrHand();
  const Part cap = Part::capsule("buried", 0, {-0.01, 0.0, 0.0}, {0.01, 0.0, 0.0}, 0.009);
  CheckOptions surface_only;
  surface_only.use_lattice = false;
  EXPECT_FALSE(IndependentChecker(box, h, surface_only).penetration(cap, 1e-6).has_value());
  const auto what = IndependentChecker(box, h).penetration(cap, 1e-6);
  ASSERT_TRUE(what.has_value());
  EXPECT_NE(what->find("lattice point"), std::string::npos) << *what;
  // Boxes: a palm-like box overlapping the cube's corner by 1 mm, and one 1 mm clear of it.
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(0.03 + 0.02 - 0.001, 0.0, 0.0);
  EXPECT_TRUE(IndependentChecker(box, h).penetration(Part::box("palm", pose, {0.02, 0.05, 0.045}), 1e-6).has_value());
  pose.translation().x() += 0.002;
  EXPECT_FALSE(IndependentChecker(box, h).penetration(Part::box("palm", pose, {0.02, 0.05, 0.045}), 1e-6).has_value());
}

TEST(ValidityChecker, LatticeSubdivisionAgreesWithTestingEveryLatticePoint) {
  // Random capsules, spheres and boxes around the mug (handle included), at a 1 mm lattice: the
  // subdivision (one inside test per cell clear of the surface) decides as testing every point.
  const hand::HandModel h = test::dlrHand();
  CheckOptions opt;
  opt.lattice_spacing = 0.001;
  opt.use_surface_points = false;
  const IndependentChecker checker(*mug().mesh, h, opt);
  const Eigen::AlignedBox3d bb = checker.objectBounds();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto inBox = [&] {
    const Eigen::Vector3d t(u(rng), u(rng), u(rng));
    return Eigen::Vector3d(bb.min() + (bb.max() - bb.min()).cwiseProduct(t) * 1.2 - 0.1 * (bb.max() - bb.min()));
  };
  int hits = 0, misses = 0;
  for (int trial = 0; trial < 60; ++trial) {
    Part part;
    const Eigen::Vector3d c = inBox();
    if (trial % 3 == 2) {
      Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
      pose.linear() = Eigen::Quaterniond(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5).normalized().toRotationMatrix();
      pose.translation() = c;
      part = Part::box("box", pose, Eigen::Vector3d(0.002 + 0.01 * u(rng), 0.002 + 0.01 * u(rng), 0.002 + 0.01 * u(rng)));
    } else {
      Eigen::Vector3d d = Eigen::Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5) * 0.06;
      if (trial % 3 == 0) d.setZero();
      part = Part::capsule("capsule", 0, c, c + d, 0.002 + 0.008 * u(rng));
    }
    const bool fast = checker.penetration(part, 1e-6).has_value();
    const bool brute = checker.bruteLatticePenetration(part, 1e-6);
    EXPECT_EQ(fast, brute) << "trial " << trial;
    (brute ? hits : misses)++;
  }
  EXPECT_GT(hits, 5);
  EXPECT_GT(misses, 5);
}

// ---------------------------------------------------------------------------------------------
// Maps.

TEST(Validity, EveryPoseOfAGeneratedCylinderMapPasses) {
  const map::GraspMap& m = smallCylinderMap();
  ASSERT_GT(m.poses.size(), 0u) << "the generator stored no pose: nothing was checked";
  const validity::Report r = timedCheck(smallCylinderChecker(), m, "generated cylinder map");
  EXPECT_EQ(r.poses_checked, m.poses.size());
  EXPECT_GT(r.parts_tested, m.poses.size());  // at least the fingertips were tested in earnest
  EXPECT_EQ(r.failures.size(), 0u) << r.poses_failed << " of " << r.poses_checked << " poses fail:\n" << failureList(r);
  expectEveryPosePushedInFails(smallCylinderChecker(), m);
}

TEST(Validity, EveryPoseOfAGeneratedMugMapPasses) {
  // The YCB mug (16k triangles, a handle with a hole): the object of the issue.
  const map::GraspMap& m = smallMugMap();
  ASSERT_GT(m.poses.size(), 0u) << "the generator stored no pose: nothing was checked";
  const IndependentChecker checker(*mug().mesh, test::dlrHand());
  const validity::Report r = timedCheck(checker, m, "generated mug map");
  EXPECT_EQ(r.failures.size(), 0u) << r.poses_failed << " of " << r.poses_checked << " poses fail:\n" << failureList(r);
  expectEveryPosePushedInFails(checker, m);
}

TEST(Validity, TheCheckerFailsPosesMadeInvalid) {
  const map::GraspMap& m = tinyCylinderMap();
  ASSERT_GT(m.poses.size(), 0u);
  const IndependentChecker& checker = smallCylinderChecker();
  const hand::HandModel h = test::dlrHand();
  std::vector<validity::Failure> fs;
  checker.checkPose(m, 0, -1, fs);
  ASSERT_TRUE(fs.empty()) << list(fs);

  // The hand pushed 1 cm further along its approach direction (z_hand) into the object.
  {
    map::GraspMap bad = m;
    map::PoseRecord& p = bad.poses[0];
    const Eigen::Vector3f z = p.orientation.toRotationMatrix().col(2);
    p.position += 0.01f * z;
    fs.clear();
    checker.checkPose(bad, 0, 7, fs);
    std::cout << "[validity] pose 0 moved 1 cm along the approach:\n" << list(fs);
    ASSERT_FALSE(fs.empty());
    EXPECT_TRUE(anyFailureNames(fs, "", "penetrates the object")) << list(fs);
    EXPECT_TRUE(anyFailureNames(fs, "fingertip", "does not touch its contact")) << list(fs);
    EXPECT_EQ(fs.front().pose, 0u);
    EXPECT_EQ(fs.front().voxel, 7);
    for (const auto& f : fs) EXPECT_FALSE(f.part.empty());
    EXPECT_NE(fs.front().str().find("pose 0 (voxel 7"), std::string::npos) << fs.front().str();
  }
  // The hand moved so that its palm centre is at the object's centre: the palm box is named.
  {
    map::GraspMap bad = m;
    map::PoseRecord& p = bad.poses[0];
    const Eigen::Vector3d palm_centre = h.palm[0].pose.translation();
    const Eigen::Vector3d centre = smallCylinder().bbox.center();
    p.position = (centre - p.orientation.cast<double>().toRotationMatrix() * palm_centre).cast<float>();
    fs.clear();
    checker.checkPose(bad, 0, -1, fs);
    EXPECT_TRUE(anyFailureNames(fs, "palm box 0", "penetrates the object")) << list(fs);
    for (const auto& f : fs) {
      if (f.part == "palm box 0") std::cout << "[validity] palm at the object's centre: " << f.str() << "\n";
    }
  }
  // The same hand pose with the first finger's proximal flexion at its upper limit: the finger
  // curls into the object (or at least leaves its contact), and no joint limit is broken.
  {
    map::GraspMap bad = m;
    const int f = h.fingerIndex(m.fingers[0]);
    const Eigen::VectorXd hi = h.fingers[static_cast<std::size_t>(f)].upperLimits();
    bad.poses[0].q_goal[1] = static_cast<float>(hi[1]);
    fs.clear();
    checker.checkPose(bad, 0, -1, fs);
    std::cout << "[validity] pose 0 with " << m.fingers[0] << " proximal flexion at its upper limit:\n" << list(fs);
    EXPECT_TRUE(anyFailureNames(fs, m.fingers[0], "")) << list(fs);
    EXPECT_FALSE(anyFailureNames(fs, "", "outside its limits")) << list(fs);
  }
  // A joint past its limit, and epsilon 0.
  {
    map::GraspMap bad = m;
    bad.poses[0].q_goal[0] = 1.0f;  // abduction limit is 15 degrees
    bad.poses[0].epsilon = 0.0f;
    fs.clear();
    checker.checkPose(bad, 0, -1, fs);
    EXPECT_TRUE(anyFailureNames(fs, m.fingers[0], "outside its limits")) << list(fs);
    EXPECT_TRUE(anyFailureNames(fs, "grasp", "epsilon")) << list(fs);
  }
  // Two fingers in one place: a hand whose index finger is mounted on the middle finger's base
  // (the object moved away), so the parts of different fingers overlap.
  {
    hand::HandModel twin = h;
    twin.fingers[static_cast<std::size_t>(twin.fingerIndex("index"))].base =
        twin.fingers[static_cast<std::size_t>(twin.fingerIndex("middle"))].base;
    const object::TriangleMesh far_box = object::transformed(object::makeBox({0.01, 0.01, 0.01}),
                                                             Eigen::Matrix3d::Identity(), Eigen::Vector3d(1.0, 1.0, 1.0));
    const IndependentChecker lonely(far_box, twin);
    fs.clear();
    lonely.checkPose(m, 0, -1, fs);
    EXPECT_TRUE(anyFailureNames(fs, "", "overlaps")) << list(fs);
    EXPECT_FALSE(anyFailureNames(fs, "", "penetrates")) << list(fs);
    // The real hand at the same pose, with the object far away: nothing fails (the contact
    // samples are the map's).
    const IndependentChecker alone(far_box, h);
    fs.clear();
    alone.checkPose(m, 0, -1, fs);
    EXPECT_TRUE(fs.empty()) << list(fs);
  }
}

TEST(Validity, EveryPoseOfTheStudyCylinderMapPasses) {
  std::string skip;
  checkShippedMap("cylinder_study.gmap", "cylinder_study.obj", skip);
  if (!skip.empty()) FAIL() << "shipped map could not be checked (regenerate it): " << skip;
}

namespace {

/// Re-checks the shipped maps (maps/*.gmap) that `take` selects by file name. Their objects: the
/// mesh in meshes/ whose name the map's starts with (cylinder_study_coarse -> cylinder_study.obj),
/// the mug for any map named *mug*, else the object.file of the map's provenance.
void checkShippedMaps(const std::function<bool(const std::string&)>& take) {
  namespace fs = std::filesystem;
  std::vector<std::string> skipped, checked;
  std::vector<fs::path> maps;
  for (const auto& e : fs::directory_iterator(kSource + "/maps")) {
    if (e.path().extension() == ".gmap" && take(e.path().filename().string())) maps.push_back(e.path());
  }
  std::sort(maps.begin(), maps.end());
  for (const auto& p : maps) {
    const std::string stem = p.stem().string();
    std::string mesh;
    for (const auto& e : fs::directory_iterator(kSource + "/meshes")) {
      const std::string ms = e.path().stem().string();
      const std::string ext = e.path().extension().string();
      if (ext != ".obj" && ext != ".ply" && ext != ".stl" && ext != ".off") continue;
      const bool prefix = stem.rfind(ms, 0) == 0 && (stem.size() == ms.size() || stem[ms.size()] == '_');
      const bool mug = stem.find("mug") != std::string::npos && ms.find("mug") != std::string::npos;
      if ((prefix || mug) && ms.size() > fs::path(mesh).stem().string().size()) mesh = e.path().filename().string();
    }
    std::string skip;
    // Without a mesh of that name, the object is the one the map's provenance names.
    checkMapFile(p.string(), mesh.empty() ? std::string() : kSource + "/meshes/" + mesh, skip);
    if (!skip.empty()) {
      skipped.push_back(skip);
    } else {
      checked.push_back(p.filename().string() + " (" + mesh + ")");
    }
  }
  for (const auto& c : checked) std::cout << "[validity] checked maps/" << c << "\n";
  // Every shipped map must be readable and checked: an old or unreadable one is a defect.
  for (const auto& s : skipped) ADD_FAILURE() << "shipped map could not be checked (regenerate it): " << s;
  EXPECT_FALSE(checked.empty());
}

}  // namespace

// The mug's map alone (31,854 poses: most of the shipped maps' re-check time, its own test so that
// each stays well inside the per-test timeout on a loaded machine).
TEST(Validity, EveryPoseOfTheShippedMugMapPasses) {
  checkShippedMaps([](const std::string& name) { return name == "025_mug.gmap"; });
}

TEST(Validity, EveryPoseOfTheOtherShippedMapsPasses) {
  checkShippedMaps([](const std::string& name) { return name != "cylinder_study.gmap" && name != "025_mug.gmap"; });
}

TEST(Validity, EveryPoseOfMapFilesNamedInTheEnvironmentPasses) {
  // GRASPMAP_VALIDITY_MAPS=a.gmap:b.gmap re-checks those files (object from their provenance's
  // object.file in meshes/, or GRASPMAP_VALIDITY_MESH): for maps regenerated outside the tree.
  const char* env = std::getenv("GRASPMAP_VALIDITY_MAPS");
  if (env == nullptr || *env == '\0') GTEST_SKIP() << "GRASPMAP_VALIDITY_MAPS is not set";
  const char* mesh_env = std::getenv("GRASPMAP_VALIDITY_MESH");
  std::stringstream ss(env);
  std::string path;
  while (std::getline(ss, path, ':')) {
    if (path.empty()) continue;
    std::string skip;
    checkMapFile(path, mesh_env ? mesh_env : "", skip);
    EXPECT_TRUE(skip.empty()) << skip;
  }
}

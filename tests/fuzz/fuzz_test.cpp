// In-process fuzz targets (docs/robustness.md): mutants of valid inputs of every reader, each run
// in a fork()ed child with a 5 s timeout; accepted, or refused with InputError and a message.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "fuzz_harness.hpp"
#include "fuzz_seeds.hpp"
#include "graspmap/arm/reach.hpp"
#include "graspmap/core/files.hpp"
#include "graspmap/generate/batch_manifest.hpp"
#include "graspmap/generate/config.hpp"
#include "graspmap/grasp/quality.hpp"
#include "graspmap/grasp/wrench.hpp"
#include "graspmap/io/contacts_csv.hpp"
#include "graspmap/io/hand_file.hpp"
#include "graspmap/io/hand_yaml.hpp"
#include "graspmap/io/map_view.hpp"
#include "graspmap/io/object_io.hpp"
#include "graspmap/io/replay_io.hpp"
#include "graspmap/io/urdf.hpp"
#include "graspmap/map/map_file.hpp"
#include "graspmap/map/mapped_map.hpp"
#include "graspmap/map/physics_results.hpp"
#include "map_fixtures.hpp"
#include "test_helpers.hpp"

using namespace graspmap;
using graspmap::fuzz::Campaign;
using graspmap::fuzz::runCampaign;
using graspmap::test::sourceDir;
using graspmap::test::TempDir;

namespace {

std::string shipped(const std::string& rel) {
  return readFile(sourceDir() + "/" + rel);
}

/// Writes `bytes` to `path` and returns it (the child's own temporary input file).
const std::string& writeInput(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
  return path;
}

Campaign meshCampaign(const std::string& target, const std::string& format, std::vector<std::string> seeds,
                      std::uint64_t seed, std::size_t cases) {
  Campaign c;
  c.target = target;
  c.seeds = std::move(seeds);
  c.seed = seed;
  c.cases = cases;
  c.parse = [format](const std::string& bytes) { (void)io::parseMesh(bytes, format, "fuzz." + format); };
  return c;
}

/// The contact-file target: the file, its primitive wrenches and epsilon, as `graspmap grasp
/// quality` computes them (the 2,048-wrench cap is a refusal of the quality step, not of the file).
void contactsQuality(const std::string& text) {
  const auto contacts = io::parseContactsCsv(text, "fuzz.csv");
  grasp::ContactModel model;
  const grasp::WrenchSet W = grasp::primitiveWrenches(contacts, model, Eigen::Vector3d::Zero(), 0.03);
  (void)grasp::epsilon(W, grasp::QualityMethod::Fast);
}

}  // namespace

// ---- meshes: the own PLY, OFF and OBJ readers; STL through assimp ---------------------------

TEST(Fuzz, PlyAsciiMesh) {
  runCampaign(meshCampaign("ply_ascii", "ply", {fuzz::cubePlyAscii()}, 101, 600));
}

TEST(Fuzz, PlyBinaryLittleEndianMesh) {
  runCampaign(
      meshCampaign("ply_binary_le", "ply", {fuzz::cubePlyBinary(false), fuzz::cubePlyBinary(false, true)}, 102, 500));
}

TEST(Fuzz, PlyBinaryBigEndianMesh) {
  runCampaign(
      meshCampaign("ply_binary_be", "ply", {fuzz::cubePlyBinary(true), fuzz::cubePlyBinary(true, true)}, 103, 500));
}

TEST(Fuzz, OffMesh) {
  runCampaign(meshCampaign("off", "off", {fuzz::cubeOff(false), fuzz::cubeOff(true)}, 104, 500));
}

TEST(Fuzz, ObjMesh) {
  runCampaign(meshCampaign("obj", "obj", {fuzz::cubeObj(false), fuzz::cubeObj(true), shipped("meshes/box_60mm.obj")},
                           105, 500));
}

TEST(Fuzz, StlAsciiMesh) {
  runCampaign(meshCampaign("stl_ascii", "stl", {fuzz::cubeStlAscii()}, 106, 400));
}

TEST(Fuzz, StlBinaryMesh) {
  runCampaign(meshCampaign("stl_binary", "stl", {fuzz::cubeStlBinary()}, 107, 400));
}

// ---- point clouds: PCD through PCL, PLY through the own reader (readCloud needs a file) -------

TEST(Fuzz, PcdCloud) {
  TempDir tmp;
  Campaign c;
  c.target = "pcd";
  c.seeds = {fuzz::cloudPcdAscii(false), fuzz::cloudPcdAscii(true), fuzz::cloudPcdBinary(), fuzz::cloudPcdCompressed()};
  c.seed = 201;
  c.cases = 600;
  const std::string path = tmp.file("case.pcd");
  c.parse = [path](const std::string& bytes) { (void)io::readCloud(writeInput(path, bytes)); };
  runCampaign(c);
}

TEST(Fuzz, PlyCloud) {
  TempDir tmp;
  Campaign c;
  c.target = "ply_cloud";
  c.seeds = {fuzz::cloudPly(false), fuzz::cloudPly(true)};
  c.seed = 202;
  c.cases = 400;
  const std::string path = tmp.file("case.ply");
  c.parse = [path](const std::string& bytes) { (void)io::readCloud(writeInput(path, bytes)); };
  runCampaign(c);
}

// ---- map files ------------------------------------------------------------------------------

TEST(Fuzz, MapFileSmall) {
  Campaign c;
  c.target = "map_small";
  c.seeds = {map::serializeMap(test::makeTestMap(1)), map::serializeMap(test::makeTestMap(2))};
  // The surgery helper rebuilds the writer's exact bytes: its mutants differ only where mutated.
  ASSERT_EQ(fuzz::mapfile::assemble(c.seeds[0], fuzz::mapfile::sections(c.seeds[0])), c.seeds[0]);
  c.seed = 301;
  c.cases = 600;
  c.mutate = fuzz::mapfile::mutateMap;
  c.parse = [](const std::string& bytes) { (void)map::parseMap(bytes, "fuzz.gmap"); };
  runCampaign(c);
}

TEST(Fuzz, MapFileShipped) {
  TempDir tmp;
  Campaign c;
  c.target = "map_shipped";
  c.seeds = {shipped("maps/box_60mm_coarse.gmap")};
  ASSERT_EQ(fuzz::mapfile::assemble(c.seeds[0], fuzz::mapfile::sections(c.seeds[0])), c.seeds[0]);
  c.seed = 302;
  c.cases = 300;
  c.mutate = fuzz::mapfile::mutateMap;
  const std::string path = tmp.file("case.gmap");
  c.parse = [path](const std::string& bytes) { (void)map::loadMap(writeInput(path, bytes)); };  // the mmap path
  runCampaign(c);
}

// The light commands' reader (MappedMap, records read from the file when asked) refuses exactly
// what loadMap refuses, with the same message, and otherwise reads the same map, record by record.
TEST(Fuzz, MappedMapRefusesWhatLoadMapRefuses) {
  TempDir tmp;
  Campaign c;
  c.target = "map_mapped";
  c.seeds = {shipped("maps/box_60mm_coarse.gmap"), map::serializeMap(test::makeTestMapWithRegions(1))};
  c.seed = 303;
  c.cases = 300;
  c.mutate = fuzz::mapfile::mutateMap;
  const std::string path = tmp.file("case.gmap");
  c.parse = [path](const std::string& bytes) {
    const std::string file = writeInput(path, bytes);
    std::string loaded_error = "(accepted)", mapped_error = "(accepted)";
    map::GraspMap full;
    try {
      full = map::loadMap(file);
    } catch (const InputError& e) {
      loaded_error = e.what();
    }
    std::unique_ptr<map::MappedMap> mapped;
    try {
      mapped = std::make_unique<map::MappedMap>(file);
    } catch (const InputError& e) {
      mapped_error = e.what();
    }
    if (loaded_error != mapped_error)
      throw std::logic_error("loadMap: " + loaded_error + " | MappedMap: " + mapped_error);
    if (!mapped) throw InputError(loaded_error);
    map::GraspMap header = full;
    header.poses.clear();
    if (!(mapped->map() == header) || mapped->poseCount() != full.poses.size())
      throw std::logic_error("MappedMap's map differs from loadMap's");
    for (std::size_t i = 0; i < full.poses.size(); ++i) {
      const map::PoseRecord r = mapped->pose(i);
      if (!(r == full.poses[i]) || r.region != full.poses[i].region)
        throw std::logic_error("MappedMap's pose " + std::to_string(i) + " differs from loadMap's");
    }
  };
  runCampaign(c);
}

// ---- YAML and CSV inputs --------------------------------------------------------------------

TEST(Fuzz, HandYaml) {
  Campaign c;
  c.target = "hand_yaml";
  c.seeds = {shipped("config/hands/dlr_hit_ii.yaml")};
  c.seed = 401;
  c.cases = 400;
  c.parse = [](const std::string& text) { (void)io::parseHandYaml(text, "fuzz_hand.yaml"); };
  runCampaign(c);
}

TEST(Fuzz, GenerateConfig) {
  Campaign c;
  c.target = "generate_config";
  c.seeds = {shipped("config/generate.yaml")};
  c.seed = 402;
  c.cases = 400;
  c.parse = [](const std::string& text) {
    generate::GenerateConfig config;
    generate::parseGenerateConfig(text, "fuzz_generate.yaml", config);
  };
  runCampaign(c);
}

TEST(Fuzz, ReplayScript) {
  Campaign c;
  c.target = "replay_script";
  c.seeds = {shipped("config/replay/side_approach.yaml"), shipped("config/replay/operator_distorted.yaml")};
  c.seed = 403;
  c.cases = 400;
  c.parse = [](const std::string& text) { (void)io::parseReplayScript(text, "fuzz_replay.yaml"); };
  runCampaign(c);
}

TEST(Fuzz, BatchManifest) {
  Campaign c;
  c.target = "batch_manifest";
  c.seeds = {fuzz::batchManifest()};
  c.seed = 405;
  c.cases = 400;
  c.parse = [](const std::string& text) {
    generate::BatchManifestContext context;
    context.source = "fuzz_manifest.txt";
    context.out_dir = "/maps";
    (void)generate::parseBatchManifest(text, "/data", context);
  };
  runCampaign(c);
}

TEST(Fuzz, ContactsCsv) {
  Campaign c;
  c.target = "contacts_csv";
  c.seeds = {fuzz::contactsCsv()};
  c.seed = 404;
  c.cases = 400;
  c.parse = contactsQuality;
  runCampaign(c);
}

// ---- the arm's files, physics results and trajectories ------------------------------------------

namespace {

/// A small reachability map of the shipped Gen3 (coarse: 0.25 m voxels, 8 orientation bins, 2,000
/// samples): about 2 KB, built in milliseconds.
std::string smallReachFile() {
  arm::ReachOptions o;
  o.resolution = 0.25;
  o.orientations = 8;
  o.samples = 2000;
  o.checks = 1;
  o.threads = 1;
  return arm::serializeReachMap(arm::buildReachMap(io::loadArmUrdf(sourceDir() + "/config/arms/kinova_gen3.urdf"), o));
}

/// A physics results file of two friction values over three poses of a 100-pose map.
std::string smallPhysicsFile() {
  map::PhysicsResults r;
  r.map_xxh3 = "0123456789abcdef";
  r.map_poses = 100;
  r.mu = {0.3, 0.5};
  r.settings = {{"physics.density", "500"}};
  r.poses = {3, 17, 99};
  for (std::size_t m = 0; m < r.mu.size(); ++m) {
    std::vector<map::PhysicsPoseResult> set;
    for (std::size_t k = 0; k < r.poses.size(); ++k) {
      map::PhysicsPoseResult p;
      p.pose = r.poses[k];
      p.pass = (k + m) % 2 == 0;
      p.failure = p.pass ? 0 : 6;
      p.failure_direction = p.pass ? -1 : static_cast<std::int8_t>(k);
      p.simulated = true;
      set.push_back(p);
    }
    r.results.push_back(set);
  }
  return map::serializePhysicsResults(r);
}

/// A replay's trajectory.csv of 40 steps towards the object, the last ones aiming at pose 3.
std::string smallTrajectory() {
  std::vector<sim::StepRecord> trace;
  for (int i = 0; i < 40; ++i) {
    sim::StepRecord r{};
    r.t = 0.01 * i;
    r.p = {0.3 - 0.005 * i, 0.0, 0.0};
    r.q = Eigen::Quaterniond::Identity();
    r.wrist = r.p;
    r.zone = i < 20 ? fixture::Zone::Outer : fixture::Zone::Interpolation;
    r.v_user = r.v_res = {-0.5, 0, 0};
    r.target = i < 30 ? -1 : 3;
    trace.push_back(r);
  }
  return io::trajectoryCsv(trace);
}

}  // namespace

TEST(Fuzz, ReachFile) {
  Campaign c;
  c.target = "reach";
  c.seeds = {smallReachFile()};
  c.seed = 501;
  c.cases = 300;
  // Like the map's surgery: mutants whose checksum is made right again reach the content checks
  // (the grid sizes of the crafted file of issue 31 wrapped to 0 there).
  c.mutate = [](const std::string& input, std::uint64_t seed, std::uint64_t index) {
    const fuzz::Mutator generic;
    fuzz::Mutant m = generic.mutate(input, seed, index);
    if (index % 2 == 0 && m.bytes.size() >= 32 && m.bytes.compare(0, 8, input, 0, 8) == 0) {
      const std::string payload = m.bytes.substr(32);
      const std::uint64_t size = payload.size(), hash = test::gmap::xxh3(payload);
      std::memcpy(m.bytes.data() + 16, &size, 8);
      std::memcpy(m.bytes.data() + 24, &hash, 8);
      m.how += "; header size and checksum re-fixed";
    }
    return m;
  };
  c.parse = [](const std::string& bytes) {
    const arm::ReachMap r = arm::parseReachMap(bytes, "fuzz.reach");
    (void)r.lookup(Eigen::Isometry3d::Identity());  // what arm query and study --arm do with it
  };
  runCampaign(c);
}

TEST(Fuzz, ArmUrdf) {
  Campaign c;
  c.target = "arm_urdf";
  c.seeds = {shipped("config/arms/kinova_gen3.urdf"), shipped("config/arms/kuka_iiwa14.urdf")};
  c.seed = 502;
  c.cases = 300;
  c.parse = [](const std::string& text) { (void)io::parseArmUrdf(text, "fuzz.urdf"); };
  runCampaign(c);
}

// A URDF hand: the URDF mutated with the shipped extra file, then the extra file with the URDF.
TEST(Fuzz, HandUrdf) {
  Campaign c;
  c.target = "hand_urdf";
  c.seeds = {shipped("config/hands/dlr_hit_ii.urdf")};
  c.seed = 504;
  c.cases = 300;
  const std::string extra = shipped("config/hands/dlr_hit_ii.hand.yaml");
  c.parse = [extra](const std::string& text) {
    (void)io::parseHandUrdf(text, "fuzz_hand.urdf", extra, "fuzz_hand.hand.yaml", "/nonexistent");
  };
  runCampaign(c);
}

TEST(Fuzz, HandUrdfExtra) {
  Campaign c;
  c.target = "hand_urdf_extra";
  c.seeds = {shipped("config/hands/dlr_hit_ii.hand.yaml")};
  c.seed = 505;
  c.cases = 300;
  const std::string urdf = shipped("config/hands/dlr_hit_ii.urdf");
  c.parse = [urdf](const std::string& text) {
    (void)io::parseHandUrdf(urdf, "fuzz_hand.urdf", text, "fuzz_hand.hand.yaml", "/nonexistent");
  };
  runCampaign(c);
}

TEST(Fuzz, SceneYaml) {
  Campaign c;
  c.target = "scene_yaml";
  c.seeds = {shipped("config/scenes/gen3_table.yaml")};
  c.seed = 503;
  c.cases = 300;
  c.parse = [](const std::string& text) { (void)io::parseScene(text, "fuzz_scene.yaml"); };
  runCampaign(c);
}

TEST(Fuzz, PhysicsResults) {
  Campaign c;
  c.target = "physics_results";
  c.seeds = {smallPhysicsFile()};
  c.seed = 504;
  c.cases = 300;
  c.parse = [](const std::string& bytes) { (void)map::parsePhysicsResults(bytes, "fuzz.gphys"); };
  runCampaign(c);
}

TEST(Fuzz, TrajectoryCsv) {
  Campaign c;
  c.target = "trajectory_csv";
  c.seeds = {smallTrajectory()};
  c.seed = 505;
  c.cases = 300;
  c.parse = [](const std::string& text) { (void)io::parseTrajectoryCsv(text, "fuzz/trajectory.csv", 100); };
  runCampaign(c);
}

// ---- the harness itself ----------------------------------------------------------------------

/// A sanitizer report in a child (whose stderr is otherwise discarded) reaches the failure message:
/// the CI step scripts/fuzz-asan.sh shows what ASan or UBSan saw, not only "killed by signal 6".
TEST(FuzzHarness, ChildSanitizerReportReachesTheFailure) {
  EXPECT_EQ(fuzz::sanitizerReport("PCL noise\n==7==ERROR: AddressSanitizer: heap-buffer-overflow\n#0 f\n"),
            "==7==ERROR: AddressSanitizer: heap-buffer-overflow\n#0 f\n");
  EXPECT_EQ(fuzz::sanitizerReport("a.cpp:3:5: runtime error: signed integer overflow\n"),
            "a.cpp:3:5: runtime error: signed integer overflow\n");
  EXPECT_EQ(fuzz::sanitizerReport("warning: nothing to see\n"), "");
  if (!GRASPMAP_FUZZ_ASAN) GTEST_SKIP() << "the child's stderr is kept under AddressSanitizer only";
  const fuzz::CaseResult r = fuzz::runInChild(
      [] {
        std::fputs("assimp noise\n==1==ERROR: AddressSanitizer: pretend report\n", stderr);
        std::fflush(stderr);
        std::abort();
      },
      5.0);
  EXPECT_TRUE(r.signaled);
  EXPECT_NE(r.describe().find("sanitizer report of the child:\n==1==ERROR: AddressSanitizer: pretend report"),
            std::string::npos)
      << r.describe();
}

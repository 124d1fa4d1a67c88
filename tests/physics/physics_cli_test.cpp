// graspmap physics on the command line: the output contract and bad input (exit 2, one line on
// stderr, nothing written).
#include <gtest/gtest.h>

#include <filesystem>

#include "graspmap/core/files.hpp"
#include "graspmap/map/map_file.hpp"
#include "graspmap/map/physics_results.hpp"
#include "graspmap/physics/grasp_check.hpp"
#include "test_helpers.hpp"

namespace graspmap {
namespace {

std::string mapPath() {
  return test::sourceDir() + "/maps/cylinder_study.gmap";
}

std::string args(const std::string& extra) {
  const std::string s = test::sourceDir();
  return "physics " + mapPath() + " --object " + s + "/meshes/cylinder_study.obj --hand " + s +
         "/config/hands/dlr_hit_ii.yaml " + extra;
}

std::size_t lines(const std::string& text) {
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}

void expectRefused(const test::RunResult& r, const std::string& message, const test::TempDir& dir) {
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(lines(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
  for (const char* f : {"r.gphys", "r.csv", "s.xml", "t.csv"}) EXPECT_FALSE(std::filesystem::exists(dir.file(f))) << f;
}

TEST(PhysicsCli, OnePoseWritesResultsCsvMjcfAndTrajectory) {
  test::TempDir dir;
  const std::string out = " -o " + dir.file("r.gphys") + " --csv " + dir.file("r.csv");
  const auto r =
      test::runTool(args("--pose 17" + out + " --mjcf " + dir.file("s.xml") + " --trajectory " + dir.file("t.csv")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("pose 17 (voxel "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("mu 0.5"), std::string::npos) << r.out;  // from the map's generate.mu
  const std::string csv = readFile(dir.file("r.csv"));
  EXPECT_EQ(lines(csv), 2u);
  EXPECT_EQ(csv.rfind("pose,voxel,epsilon,ricr_samples,mu,pass,failure,", 0), 0u);
  EXPECT_EQ(csv.substr(csv.find('\n') + 1).rfind("17,", 0), 0u);
  const physics::MjcfSummary s = physics::inspectMjcf(readFile(dir.file("s.xml")));
  EXPECT_EQ(s.error, "");
  EXPECT_EQ(s.actuators, 15);
  EXPECT_EQ(s.keyframes, 1);
  const std::string traj = readFile(dir.file("t.csv"));
  EXPECT_EQ(traj.rfind("phase,time,object_x,", 0), 0u);
  EXPECT_GT(lines(traj), 100u);
  EXPECT_NE(traj.find("\npush-z,"), std::string::npos);
  // The results file: of this map, pose 17 only.
  const map::PhysicsResults res = map::loadPhysicsResults(dir.file("r.gphys"));
  map::checkResultsMatchMap(res, "r", map::xxh3Hex(readFile(mapPath())), map::loadMap(mapPath()).poses.size(), "map");
  EXPECT_EQ(res.poses, std::vector<std::uint32_t>{17});
  EXPECT_EQ(res.mu, std::vector<double>{0.5});
  // Deterministic: the same pose again gives the same bytes.
  const auto again = test::runTool(args("--pose 17 -o " + dir.file("r2.gphys") + " --csv " + dir.file("r2.csv")));
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(readFile(dir.file("r2.csv")), csv);
  EXPECT_EQ(readFile(dir.file("r2.gphys")), readFile(dir.file("r.gphys")));
}

TEST(PhysicsCli, ThreadCountDoesNotChangeTheBytes) {
  test::TempDir dir;
  const std::string poses = "--poses 17,4957,835,1434,5320,6032 --mu 0.3,0.8";
  const auto one =
      test::runTool(args(poses + " --threads 1 -o " + dir.file("1.gphys") + " --csv " + dir.file("1.csv") + " --json"));
  ASSERT_EQ(one.exit_code, 0) << one.err;
  const auto two =
      test::runTool(args(poses + " --threads 2 -o " + dir.file("2.gphys") + " --csv " + dir.file("2.csv") + " --json"));
  ASSERT_EQ(two.exit_code, 0) << two.err;
  EXPECT_EQ(readFile(dir.file("1.gphys")), readFile(dir.file("2.gphys")));
  EXPECT_EQ(readFile(dir.file("1.csv")), readFile(dir.file("2.csv")));
  EXPECT_EQ(lines(readFile(dir.file("1.csv"))), 1u + 2u * 6u);
  EXPECT_EQ(one.err, "");  // --json: no progress
  const map::PhysicsResults res = map::loadPhysicsResults(dir.file("1.gphys"));
  EXPECT_EQ(res.mu, (std::vector<double>{0.3, 0.8}));
  // One result set per friction value, each of the six poses. (Not asserted: more friction holding
  // at least every pose that held with less; it does for these six, but not for 7 of 654 poses of
  // the docs' sweep: the closing dynamics differ with mu.)
  ASSERT_EQ(res.results.size(), 2u);
  EXPECT_EQ(res.poses, (std::vector<std::uint32_t>{17, 835, 1434, 4957, 5320, 6032}));
}

TEST(PhysicsCli, ShardsMergeIntoTheBytesOfOneRun) {
  // Seven poses, two friction values, split 3 ways (thread counts differ per shard too): the merge
  // of the three shard files is the unsharded run's file, byte for byte, whatever the order given.
  test::TempDir dir;
  const std::string sel = "--poses 17,4957,835,1434,5320,6032,4144 --mu 0.3,0.5";
  const auto whole = test::runTool(args(sel + " --threads 2 -o " + dir.file("all.gphys") + " --json"));
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  std::string parts;
  for (int i = 0; i < 3; ++i) {
    const std::string f = dir.file("s" + std::to_string(i) + ".gphys");
    const auto r = test::runTool(args(sel + " --shard " + std::to_string(i) + "/3 --threads " +
                                      std::to_string(1 + i % 2) + " -o " + f + " --json"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(map::loadPhysicsResults(f).poses.size(), i == 0 ? 3u : 2u) << i;
    parts = f + " " + parts;  // reversed order
  }
  const auto m = test::runTool("physics-merge " + parts + "-o " + dir.file("merged.gphys"));
  ASSERT_EQ(m.exit_code, 0) << m.err;
  EXPECT_EQ(readFile(dir.file("merged.gphys")), readFile(dir.file("all.gphys")));
  // A missing shard, a shard twice, an unsharded file, a shard of another split: refused, one line.
  auto refused = [&](const std::string& files, const std::string& message) {
    const auto r = test::runTool("physics-merge " + files + " -o " + dir.file("bad.gphys"));
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(lines(r.err), 1u) << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir.file("bad.gphys")));
  };
  refused(dir.file("s0.gphys") + " " + dir.file("s1.gphys"), "shard 2/3 is missing");
  refused(dir.file("s0.gphys") + " " + dir.file("s0.gphys") + " " + dir.file("s1.gphys"), "given twice");
  refused(dir.file("all.gphys"), "not a shard (no physics.shard setting");
  const auto other = test::runTool(args(sel + " --shard 1/2 -o " + dir.file("h1.gphys") + " --json"));
  ASSERT_EQ(other.exit_code, 0) << other.err;
  refused(dir.file("s0.gphys") + " " + dir.file("h1.gphys"), "of another split");
  const auto mu =
      test::runTool(args(sel.substr(0, sel.find(" --mu")) + " --shard 1/3 -o " + dir.file("m1.gphys") + " --json"));
  ASSERT_EQ(mu.exit_code, 0) << mu.err;
  refused(dir.file("s0.gphys") + " " + dir.file("m1.gphys") + " " + dir.file("s2.gphys"),
          "not of the same physics run");
  expectRefused(test::runTool(args("--top 2 --shard 3/3")), "--shard = '3/3': expected I/N with integers 0 <= I < N",
                dir);
  expectRefused(test::runTool(args("--top 2 --shard x")), "--shard = 'x'", dir);
  expectRefused(test::runTool(args("--pose 2 --shard 0/2")), "--shard: splits a selection", dir);
}

TEST(PhysicsCli, RobustnessIsStoredTheSameForAnyThreadsOrShardsAndShownByInfoAndLookup) {
  // Three poses, K = 3 perturbed executions each: the same bytes with 1 and 2 threads and merged from
  // two shards; the CSV's last columns and the JSON carry the counts; info and lookup show them.
  test::TempDir dir;
  const std::string sel = "--poses 17,835,4957 --robustness --robustness-trials 3";
  const auto one =
      test::runTool(args(sel + " --threads 1 -o " + dir.file("1.gphys") + " --csv " + dir.file("1.csv") + " --json"));
  ASSERT_EQ(one.exit_code, 0) << one.err;
  const auto two = test::runTool(args(sel + " --threads 2 -o " + dir.file("2.gphys") + " --csv " + dir.file("2.csv")));
  ASSERT_EQ(two.exit_code, 0) << two.err;
  EXPECT_NE(two.out.find("robustness (3 executions each): mean "), std::string::npos) << two.out;
  EXPECT_NE(two.out.find("time: robustness "), std::string::npos) << two.out;
  EXPECT_EQ(readFile(dir.file("1.gphys")), readFile(dir.file("2.gphys")));
  EXPECT_EQ(readFile(dir.file("1.csv")), readFile(dir.file("2.csv")));
  const map::PhysicsResults res = map::loadPhysicsResults(dir.file("1.gphys"));
  for (const map::PhysicsPoseResult& r : res.results[0]) {
    EXPECT_EQ(r.robustness_trials, 3u) << r.pose;
    EXPECT_LE(r.robustness_held, 3u) << r.pose;
  }
  const std::string csv = readFile(dir.file("1.csv"));
  EXPECT_NE(csv.substr(0, csv.find('\n')).find(",robustness_trials,robustness_held,robustness"), std::string::npos);
  EXPECT_NE(one.out.find("\"robustness\": {"), std::string::npos) << one.out;
  EXPECT_NE(one.out.find("\"poses_by_held\""), std::string::npos) << one.out;
  bool has_setting = false;
  for (const auto& [k, v] : res.settings) has_setting = has_setting || (k == "physics.robustness_trials" && v == "3");
  EXPECT_TRUE(has_setting);
  for (int i = 0; i < 2; ++i) {
    const auto r = test::runTool(args(sel + " --shard " + std::to_string(i) + "/2 -o " +
                                      dir.file("s" + std::to_string(i) + ".gphys") + " --json"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  const auto merged = test::runTool("physics-merge " + dir.file("s1.gphys") + " " + dir.file("s0.gphys") + " -o " +
                                    dir.file("m.gphys"));
  ASSERT_EQ(merged.exit_code, 0) << merged.err;
  EXPECT_EQ(readFile(dir.file("m.gphys")), readFile(dir.file("1.gphys")));
  // The labels where users look.
  const auto info = test::runTool("info " + mapPath() + " --physics " + dir.file("1.gphys"));
  ASSERT_EQ(info.exit_code, 0) << info.err;
  EXPECT_NE(info.out.find("robustness   3 poses, mean"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("checked voxels hold a pose"), std::string::npos) << info.out;
  const map::PhysicsPoseResult& p17 = res.results[0][0];
  const auto look = test::runTool("lookup " + mapPath() + " --pose 17 --physics " + dir.file("1.gphys"));
  ASSERT_EQ(look.exit_code, 0) << look.err;
  const std::string expected = std::string("physics  mu 0.5: ") + (p17.pass ? "holds" : "fails");
  EXPECT_NE(look.out.find(expected), std::string::npos) << look.out;
  EXPECT_NE(look.out.find("robustness " + std::to_string(p17.robustness_held) + " of 3"), std::string::npos)
      << look.out;
  const auto unchecked =
      test::runTool("lookup " + mapPath() + " --pose 18 --physics " + dir.file("1.gphys") + " --json");
  ASSERT_EQ(unchecked.exit_code, 0) << unchecked.err;
  EXPECT_NE(unchecked.out.find("\"checked\": false"), std::string::npos) << unchecked.out;
  // Bad robustness options: one line, nothing written.
  const std::string out = " -o " + dir.file("r.gphys") + " --csv " + dir.file("r.csv");
  expectRefused(test::runTool(args("--pose 1 --robustness --robustness-trials 0" + out)),
                "--robustness-trials = 0: must be 1 to 255", dir);
  expectRefused(test::runTool(args("--pose 1 --robustness --perturb-position -0.001" + out)), "--perturb-position",
                dir);
  expectRefused(test::runTool(args("--pose 1 --robustness --perturb-angle 90" + out)),
                "--perturb-angle = 90: must be 0 to 45 deg", dir);
  expectRefused(test::runTool(args("--pose 1 --robustness-trials 4" + out)),
                "--robustness-trials requires --robustness", dir);
  expectRefused(test::runTool("lookup " + mapPath() + " --pose 1 --physics-mu 0.5"), "--physics-mu needs --physics",
                dir);
}

TEST(PhysicsCli, AnotherObjectIsCheckedOnlyWhenAllowedAndBothAreRecorded) {
  // The cylinder map's grasps re-checked on another model (the 60 mm box): refused without
  // --allow-other-object (BadInputIsRefused...), run with it, with a one-line warning and both
  // objects' provenance in the results' settings.
  test::TempDir dir;
  const std::string s = test::sourceDir();
  const std::string other = s + "/meshes/box_60mm.obj";
  const std::string base = "physics " + mapPath() + " --object " + other + " --hand " + s +
                           "/config/hands/dlr_hit_ii.yaml --poses 17,835 --allow-other-object";
  const auto r = test::runTool(base + " -o " + dir.file("o.gphys"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: " + other + ": not the object of"), std::string::npos) << r.err;
  const map::PhysicsResults res = map::loadPhysicsResults(dir.file("o.gphys"));
  EXPECT_EQ(res.poses, (std::vector<std::uint32_t>{17, 835}));
  auto setting = [&](const std::string& key) {
    for (const auto& [k, v] : res.settings) {
      if (k == key) return v;
    }
    return std::string("(absent)");
  };
  const map::GraspMap m = map::loadMap(mapPath());
  EXPECT_EQ(setting("physics.other_object"), "true");
  EXPECT_EQ(setting("object.xxh3"), map::xxh3Hex(readFile(other)));
  EXPECT_EQ(setting("map.object.xxh3"), m.provenanceValue("object.xxh3"));
  EXPECT_EQ(setting("map.object.file"), m.provenanceValue("object.file"));
  EXPECT_EQ(setting("object.scale"), "1");
  // The map's own object with the flag: no warning, no second provenance.
  const auto own = test::runTool(args("--poses 17 --allow-other-object -o " + dir.file("own.gphys")));
  ASSERT_EQ(own.exit_code, 0) << own.err;
  EXPECT_EQ(own.err.find("warning"), std::string::npos) << own.err;
  for (const auto& [k, v] : map::loadPhysicsResults(dir.file("own.gphys")).settings)
    EXPECT_NE(k, "physics.other_object");
  // --scale only with the flag, and finite and positive.
  expectRefused(test::runTool(args("--pose 1 --scale 0.001 -o " + dir.file("r.gphys"))),
                "--scale: scales another object (--allow-other-object)", dir);
  expectRefused(test::runTool(base + " --scale -1 -o " + dir.file("r.gphys")),
                "--scale = -1: must be a finite number > 0", dir);
}

TEST(PhysicsCli, BadInputIsRefusedAndNothingWritten) {
  test::TempDir dir;
  const std::string out = " -o " + dir.file("r.gphys") + " --csv " + dir.file("r.csv");
  const std::string one = " --mjcf " + dir.file("s.xml") + " --trajectory " + dir.file("t.csv");
  const std::string s = test::sourceDir();
  expectRefused(test::runTool(args("--pose 9553" + out + one)), "--pose = 9553: must be a pose index in [0, 9553)",
                dir);
  expectRefused(test::runTool(args("--poses 1,x" + out)), "--poses", dir);
  expectRefused(test::runTool(args("--pose 1 --density -1" + out)), "physics.density = -1", dir);
  expectRefused(test::runTool(args("--pose 1 --density 0" + out)), "physics.density = 0", dir);
  expectRefused(test::runTool(args("--pose 1 --collision hulls" + out)), "--collision = hulls: must be boxes or convex",
                dir);
  expectRefused(test::runTool(args("--pose 1 --top 2" + out)), "exactly one of", dir);
  expectRefused(test::runTool(args("--all --top 2" + out)), "exactly one of", dir);
  expectRefused(test::runTool(args("--top 0" + out)), "--top = 0: must be in [1, ", dir);
  expectRefused(test::runTool(args("--top 2" + out + one)), "--mjcf: writes the scene of one pose: give --pose N", dir);
  expectRefused(test::runTool(args("--poses 1,2 --trajectory " + dir.file("t.csv"))), "--trajectory", dir);
  expectRefused(test::runTool(args("--pose 1 --mu 0.5,x" + out)), "--mu", dir);
  expectRefused(test::runTool(args("--pose 1 --mu 0.5,-1" + out)), "--mu = 0.5,-1: every value must be > 0", dir);
  expectRefused(test::runTool(args("--pose 1 --mu 0.5,0.5" + out)), "is given twice", dir);
  expectRefused(test::runTool(args("--pose 1 --threads -1" + out)), "--threads = -1", dir);
  expectRefused(test::runTool(args("--pose 1 --squeeze-force -2" + out)), "physics.squeeze_force = -2", dir);
  expectRefused(test::runTool(args("--pose 1 -o " + dir.file("r.gphys") + " --csv " + dir.file("r.gphys"))),
                "given as two outputs", dir);
  expectRefused(test::runTool(args("--pose 1 -o " + dir.file("no/such/dir/r.gphys"))), "no/such/dir", dir);
  expectRefused(
      test::runTool("physics " + dir.file("missing.gmap") + " --object " + s + "/meshes/cylinder_study.obj --hand " +
                    s + "/config/hands/dlr_hit_ii.yaml --pose 1" + out),
      "missing.gmap", dir);
  expectRefused(test::runTool("physics " + mapPath() + " --object " + dir.file("missing.obj") + " --hand " + s +
                              "/config/hands/dlr_hit_ii.yaml --pose 1" + out),
                "missing.obj", dir);
  expectRefused(test::runTool("physics " + mapPath() + " --object " + s + "/meshes/025_mug.ply --hand " + s +
                              "/config/hands/dlr_hit_ii.yaml --pose 1" + out),
                "not the object of", dir);
  // The map's hand is the YAML file: the same hand as URDF is other files, whose hash differs.
  expectRefused(test::runTool("physics " + mapPath() + " --object " + s + "/meshes/cylinder_study.obj --hand " + s +
                              "/config/hands/dlr_hit_ii.urdf --pose 1" + out),
                "dlr_hit_ii.urdf: not the hand of", dir);
  expectRefused(test::runTool(args("--pose 1 --hand-extra " + s + "/config/hands/dlr_hit_ii.hand.yaml" + out)),
                "--hand-extra is for URDF hands", dir);
}

}  // namespace
}  // namespace graspmap

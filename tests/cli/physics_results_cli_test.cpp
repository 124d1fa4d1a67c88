// The light commands that read physics results files (info, export, replay --physics): no MuJoCo
// here; the file is written by the map library as `graspmap physics -o` writes it.
#include <gtest/gtest.h>

#include <filesystem>

#include "graspmap/core/files.hpp"
#include "graspmap/map/map_file.hpp"
#include "graspmap/map/physics_results.hpp"
#include "test_helpers.hpp"

namespace graspmap {
namespace {

std::string mapPath() {
  return test::sourceDir() + "/maps/cylinder_study.gmap";
}

/// Results of two poses of the study cylinder's map at mu 0.5: pose 17 passed; pose 4633 (the
/// side approach's target, config/replay/side_approach.yaml) moved under the push along +x.
std::string writeResults(const test::TempDir& dir) {
  map::PhysicsResults r;
  r.map_xxh3 = map::xxh3Hex(readFile(mapPath()));
  r.map_poses = static_cast<std::uint32_t>(map::loadMap(mapPath()).poses.size());
  r.mu = {0.5};
  r.settings = {{"physics.max_displacement", "0.05"}, {"physics.max_rotation", "0.2617993878"}};
  r.poses = {17, 4633};
  map::PhysicsPoseResult ok, bad;
  ok.pose = 17;
  ok.pass = true;
  ok.simulated = true;
  ok.displacement.fill(0.002f);
  ok.rotation.fill(0.01f);
  ok.robustness_trials = 8;  // 6 of 8 perturbed executions held; pose 4633 not measured
  ok.robustness_held = 6;
  bad.pose = 4633;
  bad.failure = 5;
  bad.failure_direction = 0;
  bad.simulated = true;
  bad.displacement.fill(0.051f);
  bad.rotation.fill(0.02f);
  r.results = {{ok, bad}};
  const std::string path = dir.file("r.gphys");
  writeFileAtomic(path, map::serializePhysicsResults(r));
  return path;
}

std::string csvRowOfPose(const std::string& csv, int pose) {
  // The poses CSV: "..., pose, tcp_x, tcp_y, tcp_z, physics columns"; find the row whose pose column matches.
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  const auto header = line;
  std::size_t pose_col = 0;
  {
    std::istringstream h(header);
    std::string cell;
    for (std::size_t c = 0; std::getline(h, cell, ','); ++c) {
      if (cell == "pose") pose_col = c;
    }
  }
  while (std::getline(in, line)) {
    std::istringstream row(line);
    std::string cell;
    for (std::size_t c = 0; std::getline(row, cell, ','); ++c) {
      if (c == pose_col && cell == std::to_string(pose)) return line;
    }
  }
  return "";
}

TEST(PhysicsResultsCli, InfoReportsThePassRate) {
  test::TempDir dir;
  const std::string res = writeResults(dir);
  const auto r = test::runTool("info " + mapPath() + " --physics " + res);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("physics mu 0.5  passed 1 of 2 (50.0%)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("failures     moved under a push 1"), std::string::npos) << r.out;
  const auto j = test::runTool("info " + mapPath() + " --physics " + res + " --json");
  ASSERT_EQ(j.exit_code, 0) << j.err;
  EXPECT_NE(j.out.find("\"physics_file\""), std::string::npos);
  EXPECT_NE(j.out.find("\"pass_rate\": 0.5"), std::string::npos) << j.out;
}

TEST(PhysicsResultsCli, ExportAddsThePhysicsColumns) {
  test::TempDir dir;
  const std::string res = writeResults(dir);
  const auto r = test::runTool("export " + mapPath() + " --poses-csv " + dir.file("p.csv") + " --physics " + res);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string csv = readFile(dir.file("p.csv"));
  EXPECT_NE(csv.substr(0, csv.find('\n'))
                .find(",tcp_z,physics_pass_mu0.5,physics_failure_mu0.5,physics_worst_displacement_mu0.5,"
                      "physics_worst_rotation_mu0.5,physics_robustness_mu0.5"),
            std::string::npos);
  const std::string row17 = csvRowOfPose(csv, 17), row4633 = csvRowOfPose(csv, 4633), row18 = csvRowOfPose(csv, 18);
  EXPECT_NE(row17.find(",1,0,0.00200000009,0.00999999978,0.75"), std::string::npos) << row17;
  EXPECT_EQ(row4633.back(), ',') << row4633;  // robustness not measured
  EXPECT_NE(row4633.find(",0,5,0.050999999,"), std::string::npos) << row4633;
  EXPECT_EQ(row18.substr(row18.size() - 5), ",,,,,") << row18;  // not checked
  const auto plain = test::runTool("export " + mapPath() + " --poses-csv " + dir.file("q.csv") + " --physics " + res);
  EXPECT_EQ(readFile(dir.file("q.csv")), csv);
  const auto none = test::runTool("export " + mapPath() + " --ply " + dir.file("v.ply") + " --physics " + res);
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.err.find("--physics: adds columns to --poses-csv"), std::string::npos) << none.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("v.ply")));
}

TEST(PhysicsResultsCli, ReplaySkipsTheFailedTarget) {
  test::TempDir dir;
  const std::string res = writeResults(dir);
  const std::string script = " --script " + test::sourceDir() + "/config/replay/side_approach.yaml -o ";
  const auto plain = test::runTool("replay --map " + mapPath() + script + dir.file("a") + " --json");
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  EXPECT_NE(plain.out.find("\"target_pose\": 4633"), std::string::npos) << plain.out;
  const auto skip = test::runTool("replay --map " + mapPath() + script + dir.file("b") + " --json --physics " + res);
  ASSERT_EQ(skip.exit_code, 0) << skip.err;
  EXPECT_EQ(skip.out.find("\"target_pose\": 4633"), std::string::npos) << skip.out;
  EXPECT_NE(skip.out.find("\"success\": true"), std::string::npos) << skip.out;
  const auto mu =
      test::runTool("replay --map " + mapPath() + script + dir.file("c") + " --physics " + res + " --physics-mu 0.3");
  EXPECT_EQ(mu.exit_code, 2);
  EXPECT_NE(mu.err.find("--physics-mu = 0.3: " + res + " holds results for mu 0.5 only"), std::string::npos) << mu.err;
}

TEST(PhysicsResultsCli, DamagedOrForeignFilesAreRefused) {
  test::TempDir dir;
  const std::string res = writeResults(dir);
  const std::string bytes = readFile(res);
  writeFileAtomic(dir.file("short.gphys"), bytes.substr(0, bytes.size() / 2));
  std::string flipped = bytes;
  flipped[flipped.size() / 2] = static_cast<char>(flipped[flipped.size() / 2] ^ 1);
  writeFileAtomic(dir.file("flip.gphys"), flipped);
  const auto check = [&](const std::string& cmd, const std::string& message) {
    const auto r = test::runTool(cmd);
    EXPECT_EQ(r.exit_code, 2) << cmd;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
  };
  check("info " + mapPath() + " --physics " + dir.file("short.gphys"), "truncated");
  check("info " + mapPath() + " --physics " + dir.file("flip.gphys"), "corrupted: checksum mismatch");
  check("info " + mapPath() + " --physics " + mapPath(), "not a graspmap physics results file (bad magic)");
  check("info " + test::sourceDir() + "/maps/cylinder_study_coarse.gmap --physics " + res,
        "physics results of another map");
  check("study --map " + test::sourceDir() +
            "/maps/cylinder_study_coarse.gmap --participants 1 --repetitions 1 --physics " + res,
        "physics results of another map");
}

}  // namespace
}  // namespace graspmap

// graspmap physics on the command line: the output contract and bad input (exit 2, one line on
// stderr, nothing written).
#include <gtest/gtest.h>

#include <filesystem>

#include "graspmap/core/files.hpp"
#include "graspmap/physics/grasp_check.hpp"
#include "test_helpers.hpp"

namespace graspmap {
namespace {

std::string args(const std::string& extra) {
  const std::string s = test::sourceDir();
  return "physics " + s + "/maps/cylinder_study.gmap --object " + s + "/meshes/cylinder_study.obj --hand " + s +
         "/config/hands/dlr_hit_ii.yaml " + extra;
}

std::size_t lines(const std::string& text) {
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}

void expectRefused(const test::RunResult& r, const std::string& message, const test::TempDir& dir) {
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(lines(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("r.csv")));
  EXPECT_FALSE(std::filesystem::exists(dir.file("s.xml")));
}

TEST(PhysicsCli, OnePoseWritesTheCsvAndALoadableMjcf) {
  test::TempDir dir;
  const auto r = test::runTool(args("--pose 17 -o " + dir.file("r.csv") + " --mjcf " + dir.file("s.xml")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("pose 17 (voxel "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("mu 0.5"), std::string::npos) << r.out;  // from the map's generate.mu
  const std::string csv = readFile(dir.file("r.csv"));
  EXPECT_EQ(lines(csv), 2u);
  EXPECT_EQ(csv.rfind("pose,voxel,epsilon,pass,failure,", 0), 0u);
  EXPECT_EQ(csv.substr(csv.find('\n') + 1).rfind("17,", 0), 0u);
  const physics::MjcfSummary s = physics::inspectMjcf(readFile(dir.file("s.xml")));
  EXPECT_EQ(s.error, "");
  EXPECT_EQ(s.actuators, 15);
  // Deterministic: the same pose again gives the same bytes.
  const auto again = test::runTool(args("--pose 17 -o " + dir.file("r2.csv")));
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(readFile(dir.file("r2.csv")), csv);
}

TEST(PhysicsCli, BadInputIsRefusedAndNothingWritten) {
  test::TempDir dir;
  const std::string out = " -o " + dir.file("r.csv") + " --mjcf " + dir.file("s.xml");
  const std::string s = test::sourceDir();
  expectRefused(test::runTool(args("--pose 9553" + out)), "--pose = 9553: must be a pose index in [0, 9553)", dir);
  expectRefused(test::runTool(args("--poses 1,x" + out)), "--poses", dir);
  expectRefused(test::runTool(args("--pose 1 --density -1" + out)), "physics.density = -1", dir);
  expectRefused(test::runTool(args("--pose 1 --density 0" + out)), "physics.density = 0", dir);
  expectRefused(test::runTool(args("--pose 1 --top 2" + out)), "exactly one of", dir);
  expectRefused(test::runTool(args("--top 2" + out)), "--mjcf", dir);
  expectRefused(
      test::runTool("physics " + dir.file("missing.gmap") + " --object " + s + "/meshes/cylinder_study.obj --hand " +
                    s + "/config/hands/dlr_hit_ii.yaml --pose 1" + out),
      "missing.gmap", dir);
  expectRefused(test::runTool("physics " + s + "/maps/cylinder_study.gmap --object " + dir.file("missing.obj") +
                              " --hand " + s + "/config/hands/dlr_hit_ii.yaml --pose 1" + out),
                "missing.obj", dir);
  expectRefused(test::runTool("physics " + s + "/maps/cylinder_study.gmap --object " + s +
                              "/meshes/025_mug.ply --hand " + s + "/config/hands/dlr_hit_ii.yaml --pose 1" + out),
                "not the object of", dir);
}

}  // namespace
}  // namespace graspmap

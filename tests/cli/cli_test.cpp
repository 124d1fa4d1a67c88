// End-to-end tests of the graspmap tool: exit codes, messages, JSON keys, files written.
#include <gtest/gtest.h>

#include <filesystem>

#include "graspmap/hand/workspace.hpp"
#include "graspmap/io/files.hpp"
#include "test_helpers.hpp"

using graspmap::test::runTool;
using graspmap::test::sourceDir;
using graspmap::test::TempDir;

namespace {
bool has(const std::string& hay, const std::string& needle) { return hay.find(needle) != std::string::npos; }
}  // namespace

TEST(Cli, ObjectInfoJsonOnBundledMug) {
  const auto r = runTool("object info " + sourceDir() + "/meshes/025_mug.ply --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* key : {"\"volume\"", "\"center_of_mass\"", "\"bbox_min\"", "\"bbox_max\"", "\"watertight\": true",
                          "\"samples\"", "\"cylinder\"", "\"radius\"", "\"h_top\"", "\"h_bottom\"", "\"torque_scale\""}) {
    EXPECT_TRUE(has(r.out, key)) << key << "\n" << r.out;
  }
}

TEST(Cli, ObjectInfoQuietSuppressesWarnings) {
  const auto loud = runTool("object info " + sourceDir() + "/meshes/025_mug.ply");
  EXPECT_TRUE(has(loud.err, "warning:"));
  const auto quiet = runTool("--quiet object info " + sourceDir() + "/meshes/025_mug.ply");
  EXPECT_EQ(quiet.exit_code, 0);
  EXPECT_EQ(quiet.err, "");
}

TEST(Cli, ObjectErrorsExitNonZeroWithOneLine) {
  TempDir dir;
  struct Case {
    std::string args, message;
  };
  const std::string mug = sourceDir() + "/meshes/025_mug.ply";
  const Case cases[] = {
      {"object info " + dir.file("nope.obj"), "nope.obj: No such file"},
      {"object info " + dir.write("e.stl", ""), "e.stl: empty file"},
      {"object info " + mug + " --scale 0", "scale = 0: must be"},
      {"object info " + mug + " --gravity 0,0", "--gravity = '0,0': expected three"},
      {"object info " + mug + " --gravity 0,0,nan", "values must be finite"},
      {"object info " + mug + " --spacing -1", "spacing = -1"},
      {"object info " + dir.write("junk.obj", std::string(100, '\x01')), "not a text obj file"},
      {"object primitive cone -o " + dir.file("c.obj"), "must be box, cylinder or sphere"},
      {"object primitive box --size 1,0,1 -o " + dir.file("b.obj"), "every extent must be > 0"},
      {"object primitive box -o " + dir.file("b.xyz"), "cannot write mesh format 'xyz'"},
  };
  for (const auto& c : cases) {
    const auto r = runTool(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args;
    EXPECT_TRUE(has(r.err, "error: ")) << r.err;
    EXPECT_TRUE(has(r.err, c.message)) << c.args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  EXPECT_FALSE(std::filesystem::exists(dir.file("b.xyz")));
}

TEST(Cli, PrimitiveRoundTrip) {
  TempDir dir;
  const auto w = runTool("object primitive cylinder --radius 0.04 --height 0.12 -o " + dir.file("c.ply"));
  ASSERT_EQ(w.exit_code, 0) << w.err;
  const auto r = runTool("object info " + dir.file("c.ply") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(has(r.out, "\"watertight\": true"));
  // assimp reads single precision: h_top = 0.06 to 1e-7.
  const auto pos = r.out.find("\"h_top\": ");
  ASSERT_NE(pos, std::string::npos);
  EXPECT_NEAR(std::stod(r.out.substr(pos + 9)), 0.06, 1e-7);
}

TEST(Cli, HandInfoAndWorkspace) {
  const std::string hand = sourceDir() + "/config/hands/dlr_hit_ii.yaml";
  const auto info = runTool("hand info " + hand + " --json");
  ASSERT_EQ(info.exit_code, 0) << info.err;
  for (const char* key : {"\"fingers\"", "\"thumb\"", "\"little\"", "\"workspace_volume\"", "\"coupled_to\": \"middle\""}) {
    EXPECT_TRUE(has(info.out, key)) << key;
  }
  TempDir dir;
  const auto ws = runTool("hand workspace " + hand + " --resolution 0.005 -o " + dir.file("ws"));
  ASSERT_EQ(ws.exit_code, 0) << ws.err;
  EXPECT_EQ(ws.err, "");  // no library chatter on stderr
  for (const char* f : {"thumb", "index", "middle", "ring", "little"}) {
    const std::string path = dir.file("ws") + "/" + f + ".bt";
    ASSERT_TRUE(std::filesystem::exists(path)) << path;
    EXPECT_GT(graspmap::hand::countOctreeLeaves(graspmap::io::readFile(path)), 100u);
  }
}

TEST(Cli, HandErrors) {
  TempDir dir;
  const auto missing = runTool("hand info " + dir.file("none.yaml"));
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_TRUE(has(missing.err, "none.yaml: No such file"));
  const auto bad = runTool("hand info " + dir.write("bad.yaml", "name: x\nfingertip_radius: 0.01\nfingers: 3\n"));
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_TRUE(has(bad.err, "hand.fingers: must be a non-empty list")) << bad.err;
  const auto res = runTool("hand workspace " + sourceDir() + "/config/hands/dlr_hit_ii.yaml --resolution 5 -o " + dir.file("o"));
  EXPECT_EQ(res.exit_code, 2);
  EXPECT_TRUE(has(res.err, "workspace.resolution = 5"));
  EXPECT_FALSE(std::filesystem::exists(dir.file("o") + "/thumb.bt"));
  const auto usage = runTool("object info");
  EXPECT_NE(usage.exit_code, 0);
}

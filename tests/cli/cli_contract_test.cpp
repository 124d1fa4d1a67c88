// The command line's promises (README, after the command table): one "error:" line for every error, CLI11's usage
// errors and mistyped commands included; --json on every command, its stdout JSON only; text without
// --json; --quiet keeps the stdout summary; the top-level help and --version from the light
// executable alone.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>

#include "graspmap/core/files.hpp"
#include "test_helpers.hpp"

using graspmap::test::has;
using graspmap::test::runCommand;
using graspmap::test::runTool;
using graspmap::test::sourceDir;
using graspmap::test::TempDir;

namespace {

/// graspmap-full beside graspmap.
std::string fullBin() {
  return (std::filesystem::path(GRASPMAP_BIN).parent_path() / "graspmap-full").string();
}

/// `expr` (Python, over the parsed document `d`) evaluated on the JSON text `json` by Python's
/// strict parser: "parse error" when the text is not one JSON document.
std::string pyJson(const TempDir& dir, const std::string& json, const std::string& expr) {
  const std::string file = dir.write("doc.json", json);
  const std::string script = dir.write("expr.py",
                                       "import json, sys\n"
                                       "try:\n"
                                       "    d = json.load(open(sys.argv[1]))\n"
                                       "except ValueError:\n"
                                       "    print('parse error')\n"
                                       "    sys.exit(0)\n"
                                       "print(repr((" +
                                           expr + ")))\n");
  const auto r = runCommand("/usr/bin/python3 " + script + " " + file);
  std::string out = r.out;
  while (!out.empty() && out.back() == '\n') out.pop_back();
  return r.exit_code == 0 ? out : "python failed: " + r.err;
}

/// Exactly one line, "error: ..." (the contract of every failing command).
void expectOneErrorLine(const graspmap::test::RunResult& r, const std::string& args) {
  EXPECT_EQ(r.exit_code, 2) << args;
  EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << args << "\n" << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << "\n" << r.err;
  EXPECT_EQ(r.out, "") << args;
}

std::string smallCylinder(const TempDir& dir) {
  const std::string cyl = dir.file("c.obj");
  EXPECT_EQ(runTool("object primitive cylinder --radius 0.03 --height 0.1 --segments 48 -q -o " + cyl).exit_code, 0);
  return cyl;
}

}  // namespace

TEST(Cli, UsageErrorsAreOneErrorLineNamingTheHelp) {
  const std::string map = sourceDir() + "/maps/box_60mm_coarse.gmap";
  struct Case {
    std::string args, message;
  };
  const Case cases[] = {
      {"", "error: a subcommand is required (see graspmap --help)"},
      {"info", "error: file is required (see graspmap info --help)"},
      {"info " + map + " extra", "error: the following argument was not expected: extra (see graspmap info --help)"},
      {"info " + map + " --bogus", "error: unknown option --bogus (see graspmap info --help)"},
      {"lookup " + map + " --pose x", "--pose"},
      {"object", "error: a subcommand is required (see graspmap object --help)"},
      {"object primitive cylinder", "(see graspmap object primitive --help)"},
      {"--bogus", "error: unknown option --bogus (see graspmap --help)"},
  };
  for (const Case& c : cases) {
    for (const std::string& bin : {std::string(GRASPMAP_BIN), fullBin()}) {
      const auto r = runCommand(bin + " " + c.args);
      expectOneErrorLine(r, bin + " " + c.args);
      EXPECT_TRUE(has(r.err, c.message)) << bin << " " << c.args << "\n" << r.err;
    }
  }
}

TEST(Cli, AMistypedCommandGetsTheClosestOne) {
  const std::string map = sourceDir() + "/maps/box_60mm_coarse.gmap";
  struct Case {
    std::string args, message;
  };
  const Case cases[] = {
      {"infoo " + map, "error: 'infoo' is not a graspmap command (did you mean 'info'?)"},
      {"ifno " + map, "(did you mean 'info'?)"},  // a swap of neighbours is one edit
      {"generat --object x", "(did you mean 'generate'?)"},
      {"-q lokup " + map, "(did you mean 'lookup'?)"},
      {"gen", "(did you mean 'generate'?)"},  // the only command it begins
      {"object primitve cylinder", "error: 'primitve' is not a graspmap object command (did you mean 'primitive'?)"},
      {"arm qurey x.urdf", "(did you mean 'query'?)"},
      {"xyzzy", "error: 'xyzzy' is not a graspmap command (see graspmap --help)"},
  };
  for (const Case& c : cases) {
    for (const std::string& bin : {std::string(GRASPMAP_BIN), fullBin()}) {
      const auto r = runCommand(bin + " " + c.args);
      expectOneErrorLine(r, bin + " " + c.args);
      EXPECT_TRUE(has(r.err, c.message)) << bin << " " << c.args << "\n" << r.err;
    }
  }
}

// The light executable alone (no graspmap-full beside it) answers --help, --version and a typo,
// with graspmap-full's very help text.
TEST(Cli, TopLevelHelpAndVersionNeedNoFullExecutable) {
  TempDir dir;
  const std::string alone = dir.file("graspmap");
  std::filesystem::copy_file(GRASPMAP_BIN, alone);
  std::filesystem::permissions(alone, std::filesystem::perms::owner_exec, std::filesystem::perm_options::add);
  const auto full = runCommand(fullBin() + " --help");
  ASSERT_EQ(full.exit_code, 0) << full.err;
  for (const char* flag : {"--help", "-h", "-q --help"}) {
    const auto help = runCommand(alone + " " + flag);
    EXPECT_EQ(help.exit_code, 0) << flag << "\n" << help.err;
    std::string expected = full.out;
    const std::string usage = "Usage: " + fullBin();
    ASSERT_TRUE(has(expected, usage)) << expected;
    expected.replace(expected.find(usage), usage.size(), "Usage: " + alone);
    EXPECT_EQ(help.out, expected) << flag;
    EXPECT_TRUE(has(help.out, "generate ")) << help.out;  // the heavy commands are listed too
  }
  const auto version = runCommand(alone + " --version");
  EXPECT_EQ(version.exit_code, 0);
  EXPECT_EQ(version.out, runCommand(fullBin() + " --version").out);
  const auto typo = runCommand(alone + " generat");
  EXPECT_TRUE(has(typo.err, "did you mean 'generate'?")) << typo.err;
}

// export, object primitive and merge: --json is one JSON document on stdout with what was written.
TEST(Cli, ExportPrimitiveAndMergeSayWhatTheyWroteAsJson) {
  TempDir dir;
  const std::string obj = dir.file("c.obj");
  const auto p = runTool("object primitive cylinder --radius 0.03 --height 0.1 --segments 48 -o " + obj + " --json");
  ASSERT_EQ(p.exit_code, 0) << p.err;
  EXPECT_EQ(pyJson(dir, p.out, "d['path'], d['shape'], d['vertices'], d['faces'], d['bytes']"),
            "('" + obj + "', 'cylinder', 98, 192, " + std::to_string(std::filesystem::file_size(obj)) + ")");

  const std::string map = sourceDir() + "/maps/box_60mm_coarse.gmap";
  const auto e =
      runTool("export " + map + " --ply " + dir.file("a.ply") + " --voxels-csv " + dir.file("v.csv") + " --json");
  ASSERT_EQ(e.exit_code, 0) << e.err;
  EXPECT_EQ(pyJson(dir, e.out, "[(f['option'], f['path'], f['bytes']) for f in d['files']]"),
            "[('--ply', '" + dir.file("a.ply") + "', " + std::to_string(std::filesystem::file_size(dir.file("a.ply"))) +
                "), ('--voxels-csv', '" + dir.file("v.csv") + "', " +
                std::to_string(std::filesystem::file_size(dir.file("v.csv"))) + ")]");
  const auto info = runTool("info " + map + " --json");
  EXPECT_EQ(pyJson(dir, e.out, "d['map'], d['poses'], d['valid_voxels'], d['voxels']"),
            pyJson(dir, info.out, "'" + map + "', d['poses'], d['valid_voxels'], d['voxels']"));

  const std::string base = "generate --object " + smallCylinder(dir) + " --hand " + sourceDir() +
                           "/config/hands/dlr_hit_ii.yaml --config " + sourceDir() +
                           "/config/generate.yaml --sigma 0.03 --orientations 8";
  for (int i = 0; i < 2; ++i)
    ASSERT_EQ(
        runTool(base + " -q --shard " + std::to_string(i) + "/2 -o " + dir.file(std::to_string(i) + ".gmap")).exit_code,
        0);
  const std::string merged = dir.file("m.gmap");
  const auto m = runTool("merge " + dir.file("1.gmap") + " " + dir.file("0.gmap") + " -o " + merged + " --json");
  ASSERT_EQ(m.exit_code, 0) << m.err;
  EXPECT_EQ(pyJson(dir, m.out, "d['map'], d['shards'], d['bytes']"),
            "('" + merged + "', ['" + dir.file("1.gmap") + "', '" + dir.file("0.gmap") + "'], " +
                std::to_string(std::filesystem::file_size(merged)) + ")");
  const auto mi = runTool("info " + merged + " --json");
  EXPECT_EQ(pyJson(dir, m.out, "d['poses'], d['valid_voxels'], d['voxels']"),
            pyJson(dir, mi.out, "d['poses'], d['valid_voxels'], d['voxels']"));
}

// Without --json, generate prints a line of text, not a JSON blob; --quiet hides stderr's progress,
// notes and warnings but not the summary asked for on stdout.
TEST(Cli, TextWithoutJsonAndQuietKeepsTheSummary) {
  TempDir dir;
  const std::string base = "generate --object " + smallCylinder(dir) + " --hand " + sourceDir() +
                           "/config/hands/dlr_hit_ii.yaml --config " + sourceDir() +
                           "/config/generate.yaml --sigma 0.03 --orientations 8 --shard 0/4";
  const auto g = runTool(base + " -q -o " + dir.file("g.gmap"));
  ASSERT_EQ(g.exit_code, 0) << g.err;
  EXPECT_EQ(g.err, "");
  EXPECT_EQ(g.out.rfind("wrote " + dir.file("g.gmap") + ": ", 0), 0u) << g.out;
  EXPECT_FALSE(has(g.out, "{")) << g.out;
  EXPECT_EQ(std::count(g.out.begin(), g.out.end(), '\n'), 1) << g.out;
  const auto info = runTool("info " + dir.file("g.gmap") + " --json");
  EXPECT_TRUE(has(
      g.out, " " + std::to_string(static_cast<long long>(graspmap::test::jsonNumber(info.out, "poses"))) + " poses;"))
      << g.out;

  const std::string map = sourceDir() + "/maps/box_60mm_coarse.gmap";
  const auto e = runTool("-q export " + map + " --voxels-csv " + dir.file("v.csv"));
  EXPECT_EQ(e.exit_code, 0);
  EXPECT_TRUE(has(e.out, "exported " + map + ": 51 valid voxels, 52 poses, 8000 voxels")) << e.out;
  const auto p = runTool("object primitive sphere --radius 0.02 -o " + dir.file("s.obj") + " --quiet");
  EXPECT_TRUE(has(p.out, "wrote " + dir.file("s.obj"))) << p.out;
}

// Numbers in text: measurements to their places without padding zeros, stored values in their
// shortest form (docs/limits.md). The mug's map stores "0.0040000000000000001" and "0.004000" in its
// provenance (kept: the shipped maps regenerate byte-identically); info's text shows 0.004.
TEST(Cli, TextNumbersHaveNoPaddingZerosOrSeventeenDigits) {
  const auto info = runTool("info " + sourceDir() + "/maps/025_mug.gmap");
  ASSERT_EQ(info.exit_code, 0) << info.err;
  for (const char* text : {"  generate.sdf_resolution = 0.004\n", "  object.sample_spacing = 0.004\n",
                           "gravity (0, 0, -1)", "  generate.mu = 0.5\n", "inscribed cylinder r_c 0.038 m",
                           "  object.xxh3 = 20e3504f450cdf05\n", "  tool.version = 0.1.0\n"})
    EXPECT_TRUE(has(info.out, text)) << text << "\n" << info.out;
  EXPECT_FALSE(has(info.out, "0000")) << info.out;  // no padded or 17-digit number anywhere
  const auto json = runTool("info " + sourceDir() + "/maps/025_mug.gmap --json");
  EXPECT_TRUE(has(json.out, "\"generate.sdf_resolution\": \"0.0040000000000000001\"")) << "stored text kept";

  TempDir dir;
  const auto obj = runTool("object info " + smallCylinder(dir) + " --gravity 0,0,-1 -q");
  ASSERT_EQ(obj.exit_code, 0) << obj.err;
  EXPECT_TRUE(has(obj.out, "(gravity (0, 0, -1))")) << obj.out;
  EXPECT_FALSE(has(obj.out, "000 ")) << obj.out;
  EXPECT_TRUE(has(obj.out, "bounding box    (-0.03, -0.03, -0.05) .. (0.03, 0.03, 0.05) m\n")) << obj.out;
}

// Messages that say what to do: a millimetre mesh is told to use --scale 0.001 (it was told to
// "increase the spacing"), and a quaternion given as x,y,z,w is named in w,x,y,z.
TEST(Cli, MillimetreMeshesAndXyzwQuaternionsGetTheFix) {
  TempDir dir;
  const std::string mm = dir.file("mm.obj");
  ASSERT_EQ(runTool("object primitive cylinder --radius 30 --height 100 -q -o " + mm).exit_code, 0);
  const auto r = runTool("object info " + mm);
  expectOneErrorLine(r, "object info mm.obj");
  EXPECT_TRUE(has(r.err, ": the object is 100 m across: is the file in millimetres? (--scale 0.001)\n")) << r.err;
  EXPECT_FALSE(has(r.err, "increase the spacing")) << r.err;
  const auto scaled = runTool("object info " + mm + " --scale 0.001 --json");
  EXPECT_EQ(scaled.exit_code, 0) << scaled.err;

  const std::string golden = sourceDir() + "/maps/box_60mm_coarse.gmap";
  const auto stored = runTool("lookup " + golden + " --pose 0 --json");
  ASSERT_EQ(stored.exit_code, 0) << stored.err;
  const std::string position = pyJson(dir, stored.out, "','.join(repr(x) for x in d['record']['position'])");
  const std::string xyzw =
      pyJson(dir, stored.out, "','.join(repr(d['record']['orientation'][k]) for k in (1, 2, 3, 0))");
  const std::string base = "pose --object " + sourceDir() + "/meshes/box_60mm.obj --hand " + sourceDir() +
                           "/config/hands/dlr_hit_ii.yaml --config " + sourceDir() +
                           "/config/generate.yaml --sigma 0.03 --orientations 24 --position " +
                           position.substr(1, position.size() - 2);
  // Any pose is evaluated (pose at any pose), so the x,y,z,w order is a one-line warning that says
  // which orientation of the set it names and the order to give, and the pose is evaluated as given.
  const auto wrong = runTool(base + " --orientation " + xyzw.substr(1, xyzw.size() - 2));
  EXPECT_EQ(wrong.exit_code, 0) << wrong.err;
  EXPECT_EQ(wrong.err.rfind("warning: ", 0), 0u) << wrong.err;
  EXPECT_EQ(std::count(wrong.err.begin(), wrong.err.end(), '\n'), 1) << wrong.err;
  EXPECT_TRUE(has(wrong.err,
                  "is not one of the 24 orientations of the configured set (within 1e-4 rad), but as x,y,z,w it is "
                  "orientation "))
      << wrong.err;
  EXPECT_TRUE(has(wrong.err, ": graspmap takes quaternions as w,x,y,z (--orientation ")) << wrong.err;
  EXPECT_TRUE(has(wrong.out, "off the grid")) << wrong.out;
  // The order the message gives is accepted, and it is the stored pose's orientation.
  const std::size_t at = wrong.err.find("(--orientation ") + 15;
  ASSERT_NE(at, std::string::npos + 15);
  const std::string given = wrong.err.substr(at, wrong.err.find(')', at) - at);
  const auto right = runTool(base + " --orientation " + given + " --json");
  EXPECT_EQ(right.exit_code, 0) << right.err;
  const auto again = runTool(base + " --orientation " + given);
  const std::string k = wrong.err.substr(wrong.err.find("it is orientation ") + 18);
  EXPECT_TRUE(has(again.out, "orientation " + k.substr(0, k.find(':')) + " q = ")) << again.out << "\n" << k;
}

// graspmap pose at any pose (issue 30 item 4): the stored pose given by its numbers is the grid's
// pose, evaluated to the stored grasp; moved off the grid it is evaluated with the position as
// given; far outside the grid it is unreachable with no voxel; a NaN, a non-unit quaternion and a
// wrong count are one error line each.
TEST(Cli, PoseEvaluatesAnyPose) {
  TempDir dir;
  const std::string golden = sourceDir() + "/maps/box_60mm_coarse.gmap";
  const auto stored = runTool("lookup " + golden + " --pose 0 --json");
  ASSERT_EQ(stored.exit_code, 0) << stored.err;
  const auto text = [&](const std::string& expr) {
    const std::string v = pyJson(dir, stored.out, expr);
    return v.substr(1, v.size() - 2);  // the repr of a str
  };
  const std::string position = text("','.join(repr(x) for x in d['record']['position'])");
  const std::string wxyz = text("','.join(repr(x) for x in d['record']['orientation'])");
  const std::string contacts = text("','.join(str(c['sample']) for c in d['record']['contacts'])");
  const std::string epsilon = text("repr(d['record']['epsilon'])");
  const std::string base = "pose --object " + sourceDir() + "/meshes/box_60mm.obj --hand " + sourceDir() +
                           "/config/hands/dlr_hit_ii.yaml --config " + sourceDir() +
                           "/config/generate.yaml --sigma 0.03 --orientations 24";
  const auto grid = runTool(base + " --position " + position + " --orientation " + wxyz + " --json");
  ASSERT_EQ(grid.exit_code, 0) << grid.err;
  EXPECT_EQ(pyJson(dir, grid.out, "(d['grid_pose'], d['status'], d['orientation']['index'] is not None)"),
            "(True, 'valid', True)");
  EXPECT_EQ(pyJson(dir, grid.out, "','.join(str(c['sample']) for c in d['prototype']['contacts'])"),
            "'" + contacts + "'");
  EXPECT_EQ(pyJson(dir, grid.out, "abs(d['prototype']['epsilon'] - " + epsilon + ") <= 1e-6 * " + epsilon), "True");
  // Half a millimetre off the voxel centre: evaluated there, through the same stages.
  const std::string moved = pyJson(dir, stored.out,
                                   "','.join(repr(x + (5e-4 if k == 0 else 0)) for k, x in "
                                   "enumerate(d['record']['position']))");
  const auto off =
      runTool(base + " --position " + moved.substr(1, moved.size() - 2) + " --orientation " + wxyz + " --json");
  ASSERT_EQ(off.exit_code, 0) << off.err;
  EXPECT_EQ(pyJson(dir, off.out,
                   "(d['grid_pose'], d['orientation']['index'], d['voxel'] is not None, d['status'] in ('valid', "
                   "'unreachable', 'palm_collision', 'ik_failed', 'link_collision', 'no_force_closure', "
                   "'fingers_collide', 'icr_failed'), ','.join(repr(x) for x in d['position']))"),
            "(False, None, True, True, " + moved + ")");
  const auto far = runTool(base + " --position 5,5,5 --orientation 1,0,0,0 --json");
  ASSERT_EQ(far.exit_code, 0) << far.err;
  EXPECT_EQ(pyJson(dir, far.out, "(d['grid_pose'], d['voxel'], d['status'])"), "(False, None, 'unreachable')");
  const auto far_text = runTool(base + " --position 5,5,5 --orientation 1,0,0,0");
  EXPECT_TRUE(has(far_text.out, "off the grid (outside the grid)")) << far_text.out;
  EXPECT_TRUE(has(far_text.out, "verdict: unreachable")) << far_text.out;
  for (const auto& [args, what] : std::vector<std::pair<std::string, std::string>>{
           {" --position nan,0,0 --orientation 1,0,0,0", "values must be finite"},
           {" --position 0,0,0 --orientation 1,1,0,0", "not a unit quaternion"},
           {" --position 0,0 --orientation 1,0,0,0", "expected three comma-separated numbers"},
           {" --position 0,0,0 --orientation 1,0,0", "expected four numbers"}}) {
    const auto r = runTool(base + args);
    expectOneErrorLine(r, "pose" + args);
    EXPECT_TRUE(has(r.err, what)) << args << "\n" << r.err;
  }
}

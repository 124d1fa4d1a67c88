// End-to-end tests of the graspmap tool: exit codes, messages, JSON keys, files written.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <functional>
#include <map>
#include <sstream>
#include <thread>
#include <vector>

#include "graspmap/core/files.hpp"
#include "graspmap/hand/workspace.hpp"
#include "graspmap/io/object_io.hpp"
#include "graspmap/map/map_file.hpp"
#include "map_fixtures.hpp"
#include "test_helpers.hpp"

using graspmap::test::has;
using graspmap::test::runTool;
using graspmap::test::sourceDir;
using graspmap::test::TempDir;

namespace {
/// Starts the tool with `args` (split at spaces: the tests' paths have none), stdout and stderr to
/// the given files, without a shell (a shell's background job would ignore SIGINT); returns its PID.
pid_t startTool(const std::string& args, const std::string& out, const std::string& err) {
  std::vector<std::string> words;
  std::istringstream in(args);
  for (std::string w; in >> w;) words.push_back(w);
  return graspmap::test::spawnTool(std::move(words), out, err);
}

/// A 48-segment cylinder (r 3 cm, h 10 cm) written by the tool into `dir`: the CLI tests' small object.
std::string smallCylinder(const TempDir& dir) {
  const std::string cyl = dir.file("c.obj");
  EXPECT_EQ(runTool("object primitive cylinder --radius 0.03 --height 0.1 --segments 48 -q -o " + cyl).exit_code, 0);
  return cyl;
}

/// Reaps the child: its exit code, or -1 when a signal killed it.
int waitTool(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/// Polls `ready` until it holds (true) or the child has exited (false; the child is not reaped).
bool waitFor(pid_t pid, const std::function<bool()>& ready) {
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - t0 < std::chrono::minutes(5)) {
    if (ready()) return true;
    siginfo_t info{};
    if (::waitid(P_PID, static_cast<id_t>(pid), &info, WEXITED | WNOHANG | WNOWAIT) == 0 && info.si_pid == pid)
      return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

/// Names in `dir` of temporary files (".tmp-") and probes.
std::vector<std::string> leftovers(const TempDir& dir) {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir.path())) {
    const std::string name = e.path().filename().string();
    if (has(name, ".tmp-") || has(name, "probe")) out.push_back(name);
  }
  return out;
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += x + " ";
  return s;
}
}  // namespace

TEST(Cli, ObjectInfoJsonHasTheModelsMeasures) {
  const auto r = runTool("object info " + sourceDir() + "/meshes/025_mug.ply --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* key :
       {"\"volume\"", "\"center_of_mass\"", "\"bbox_min\"", "\"bbox_max\"", "\"watertight\": true", "\"samples\"",
        "\"cylinder\"", "\"radius\"", "\"h_top\"", "\"h_bottom\"", "\"torque_scale\""}) {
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
      {"object info " + mug + " --scale 1e-30",
       "m across (below the 1 mm limit): are the units right? (--scale 1e-30)"},
      {"object info " + mug + " --scale 1e30", "samples (limit 200000): the object is 1.1"},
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

TEST(Cli, PrimitiveMeshReadsBackWatertightWithItsSize) {
  TempDir dir;
  const auto w = runTool("object primitive cylinder --radius 0.04 --height 0.12 -o " + dir.file("c.ply"));
  ASSERT_EQ(w.exit_code, 0) << w.err;
  const auto r = runTool("object info " + dir.file("c.ply") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(has(r.out, "\"watertight\": true"));
  // assimp reads single precision: h_top = 0.06 to 1e-7.
  EXPECT_NEAR(graspmap::test::jsonNumber(r.out, "h_top"), 0.06, 1e-7);
}

TEST(Cli, HandInfoListsFingersAndWorkspaceWritesOneOctreePerFinger) {
  const std::string hand = sourceDir() + "/config/hands/dlr_hit_ii.yaml";
  const auto info = runTool("hand info " + hand + " --json");
  ASSERT_EQ(info.exit_code, 0) << info.err;
  for (const char* key :
       {"\"fingers\"", "\"thumb\"", "\"little\"", "\"workspace_volume\"", "\"coupled_to\": \"middle\""}) {
    EXPECT_TRUE(has(info.out, key)) << key;
  }
  TempDir dir;
  const auto ws = runTool("hand workspace " + hand + " --resolution 0.005 -o " + dir.file("ws"));
  ASSERT_EQ(ws.exit_code, 0) << ws.err;
  EXPECT_EQ(ws.err, "");  // no library chatter on stderr
  for (const char* f : {"thumb", "index", "middle", "ring", "little"}) {
    const std::string path = dir.file("ws") + "/" + f + ".bt";
    ASSERT_TRUE(std::filesystem::exists(path)) << path;
    EXPECT_GT(graspmap::hand::countOctreeLeaves(graspmap::readFile(path)), 100u);
  }
}

TEST(Cli, HandErrorsNameTheFileOrFieldAndWriteNothing) {
  TempDir dir;
  const auto missing = runTool("hand info " + dir.file("none.yaml"));
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_TRUE(has(missing.err, "none.yaml: No such file"));
  const auto bad = runTool("hand info " + dir.write("bad.yaml", "name: x\nfingertip_radius: 0.01\nfingers: 3\n"));
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_TRUE(has(bad.err, "hand.fingers: must be a non-empty list")) << bad.err;
  const auto res =
      runTool("hand workspace " + sourceDir() + "/config/hands/dlr_hit_ii.yaml --resolution 5 -o " + dir.file("o"));
  EXPECT_EQ(res.exit_code, 2);
  EXPECT_TRUE(has(res.err, "workspace.resolution = 5"));
  EXPECT_FALSE(std::filesystem::exists(dir.file("o") + "/thumb.bt"));
  const auto usage = runTool("object info");
  EXPECT_NE(usage.exit_code, 0);
}

TEST(Cli, GraspQualityMatchesTheClosedFormAndRefusesBadInput) {
  TempDir dir;
  const std::string six =
      dir.write("six.csv",
                "x,y,z,nx,ny,nz\n1,0,0,1,0,0\n-1,0,0,-1,0,0\n0,1,0,0,1,0\n0,-1,0,0,-1,0\n0,0,1,0,0,1\n0,0,-1,0,0,-1\n");
  for (const char* method : {"fast", "hull"}) {
    const auto r = runTool("grasp quality --contacts " + six +
                           " --center 0,0,0 --torque-scale 1 --edges 4 --mu 0.5 --json --method " + method);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (const char* key : {"\"force_closure\": true", "\"epsilon_l1\": 0.28867513459481", "\"wrenches\": 24",
                            "\"mu\": 0.5", "\"edges\": 4", "\"torque_scale\": 1"}) {
      EXPECT_TRUE(has(r.out, key)) << key << "\n" << r.out;
    }
  }
  // With the object: centre and torque scale come from the model.
  const auto obj =
      runTool("grasp quality --contacts " + six + " --object " + sourceDir() + "/meshes/sphere_40mm.obj --json");
  EXPECT_EQ(obj.exit_code, 0) << obj.err;
  // L = farthest surface sample: on the icosphere faces, just inside the 0.04 m vertex radius.
  EXPECT_NEAR(graspmap::test::jsonNumber(obj.out, "torque_scale"), 0.04, 1e-4);
  EXPECT_LE(graspmap::test::jsonNumber(obj.out, "torque_scale"), 0.04 + 1e-7);
  struct Case {
    std::string args, message;
  };
  const Case cases[] = {
      {"grasp quality --contacts " + six + " --center 0,0,0 --torque-scale 1 --mu 0", "mu = 0"},
      {"grasp quality --contacts " + six + " --center 0,0,0 --torque-scale 1 --mu -1", "mu = -1"},
      {"grasp quality --contacts " + six + " --center 0,0,0 --torque-scale 1 --edges 2", "edges = 2"},
      {"grasp quality --contacts " + six + " --center 0,0,0", "give --object OBJ, or --center"},
      {"grasp quality --contacts " + six + " --center 0,0,0 --torque-scale 1 --method qp", "must be 'fast' or 'hull'"},
      {"grasp quality --contacts " + dir.write("bad.csv", "h\n1,2,3\n") + " --center 0,0,0 --torque-scale 1",
       "bad.csv:2: expected 6 values"},
      {"grasp quality --contacts " + dir.write("nan.csv", "h\n1,2,3,nan,0,1\n") + " --center 0,0,0 --torque-scale 1",
       "non-finite"},
      {"grasp quality --contacts " + dir.write("zero.csv", "h\n1,2,3,0,0,0\n") + " --center 0,0,0 --torque-scale 1",
       "zero normal"},
      {"grasp icr --object " + sourceDir() + "/meshes/cylinder_study.obj --contacts " + dir.write("c17.csv", "x,y,z,nx,ny,nz\n0.04,0,0,1,0,0\n0.04,0,0,1,0,0\n0.04,0,0,1,0,0\n0.04,0,0,1,0,0\n0.04,0,0,1,0,0\n0.04,0,0,1,0,0\n0.04,0,0,1,0,0\n0.04,0,0,1,0,0\n0.04,0,0,1,0,0\n0.04,0,0,1,0,0\n0.04,0,0,1,0,0\n0.04,0,0,1,0,0\n0.04,0,0,1,0,0\n0.04,0,0,1,0,0\n0.04,0,0,1,0,0\n0.04,0,0,1,0,0\n0.04,0,0,1,0,0\n"),
       "c17.csv: 17 contacts (limit 16: one per finger)"},
      {"grasp icr --object " + sourceDir() + "/meshes/cylinder_study.obj --contacts " + dir.write("c3.csv", "x,y,z,nx,ny,nz\n0.04,0,0,1,0,0\n-0.04,0,0,-1,0,0\n0,0.04,0,0,1,0\n") +
           " --fingers a,b,c",
       "--fingers names the fingers of --hand"},
  };
  for (const auto& c : cases) {
    const auto r = runTool(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args;
    EXPECT_TRUE(has(r.err, c.message)) << c.args << "\n" << r.err;
  }
}

TEST(Cli, GraspIcrWritesRegionsMatchingItsCountsAndRefusesBadInput) {
  TempDir dir;
  const std::string tri = dir.write(
      "tri.csv", "x,y,z,nx,ny,nz\n0.04,0,0,1,0,0\n-0.02,0.0346,0,-0.5,0.866,0\n-0.02,-0.0346,0,-0.5,-0.866,0\n");
  const std::string cyl = sourceDir() + "/meshes/cylinder_study.obj";
  const auto r =
      runTool("grasp icr --object " + cyl + " --contacts " + tri + " --quality-fraction 0.3 --json --regions-csv " +
              dir.file("r.csv") + " --ply " + dir.file("r.ply"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* key :
       {"\"epsilon_prototype\"", "\"rho\"", "\"regions\"", "\"finger\": \"finger0\"", "\"samples\"", "\"area\""}) {
    EXPECT_TRUE(has(r.out, key)) << key;
  }
  EXPECT_NEAR(graspmap::test::jsonNumber(r.out, "rho"), 0.3 * graspmap::test::jsonNumber(r.out, "epsilon_prototype"),
              1e-12);
  // CSV rows = the regions' sample counts.
  const std::string csv = graspmap::readFile(dir.file("r.csv"));
  EXPECT_EQ(csv.rfind("finger,x,y,z,nx,ny,nz\n", 0), 0u);
  std::size_t total = 0, pos = 0;
  while ((pos = r.out.find("\"samples\": ", pos)) != std::string::npos) {
    pos += 11;
    total += std::stoul(r.out.substr(pos));
  }
  const auto object_samples = static_cast<std::size_t>(graspmap::test::jsonNumber(r.out, "samples"));
  EXPECT_EQ(static_cast<std::size_t>(std::count(csv.begin(), csv.end(), '\n')) - 1, total - object_samples);
  const std::string ply = graspmap::readFile(dir.file("r.ply"));
  EXPECT_EQ(ply.rfind("ply\nformat binary_little_endian 1.0\n", 0), 0u);
  EXPECT_TRUE(has(ply, "property int scalar_region"));

  const auto unreachable = runTool("grasp icr --object " + cyl + " --contacts " + tri + " --hand " + sourceDir() +
                                   "/config/hands/dlr_hit_ii.yaml --pose 0,0,0.3,1,0,0,0");
  EXPECT_EQ(unreachable.exit_code, 2);
  EXPECT_TRUE(has(unreachable.err, "not reachable")) << unreachable.err;
  const auto badq = runTool("grasp icr --object " + cyl + " --contacts " + tri + " --quality-fraction 0");
  EXPECT_EQ(badq.exit_code, 2);
  EXPECT_TRUE(has(badq.err, "quality_fraction = 0"));
  const auto badpose = runTool("grasp icr --object " + cyl + " --contacts " + tri + " --hand " + sourceDir() +
                               "/config/hands/dlr_hit_ii.yaml --pose 0,0,0,0,0,0,0");
  EXPECT_EQ(badpose.exit_code, 2);
  EXPECT_TRUE(has(badpose.err, "quaternion is zero"));
  const auto nohand = runTool("grasp icr --object " + cyl + " --contacts " + tri + " --pose 0,0,0,1,0,0,0");
  EXPECT_EQ(nohand.exit_code, 2);
  EXPECT_TRUE(has(nohand.err, "--hand and --pose go together"));
  EXPECT_FALSE(std::filesystem::exists(dir.file("none.ply")));
}

TEST(Cli, GenerateSummaryAgreesWithInfoAndOneThreadGivesTheSameMap) {
  TempDir dir;
  const std::string cyl = smallCylinder(dir);
  const std::string hand = sourceDir() + "/config/hands/dlr_hit_ii.yaml";
  const std::string cfg = sourceDir() + "/config/generate.yaml";
  const auto g = runTool("generate --object " + cyl + " --hand " + hand + " --config " + cfg +
                         " --sigma 0.03 --orientations 16 --threads 2 -o " + dir.file("c.gmap") + " --json");
  ASSERT_EQ(g.exit_code, 0) << g.err;
  for (const char* key : {"\"voxels\"", "\"valid_voxels\"", "\"poses_evaluated\"", "\"poses_valid\"", "\"seconds\"",
                          "\"poses_evaluated_per_second\""}) {
    EXPECT_TRUE(has(g.out, key)) << key;
  }
  const auto info = runTool("info " + dir.file("c.gmap") + " --json");
  ASSERT_EQ(info.exit_code, 0) << info.err;
  for (const char* key : {"\"sigma\": 0.03", "\"grid\"", "\"voxels\"", "\"valid_voxels\"", "\"poses\"", "\"epsilon\"",
                          "\"zone_inscribed_radius\"", "\"provenance\"", "\"object.xxh3\"", "\"tool.version\""}) {
    EXPECT_TRUE(has(info.out, key)) << key;
  }
  // info's counts agree with generate's summary.
  EXPECT_EQ(graspmap::test::jsonNumber(info.out, "valid_voxels"), graspmap::test::jsonNumber(g.out, "valid_voxels"));
  EXPECT_EQ(graspmap::test::jsonNumber(info.out, "poses"), graspmap::test::jsonNumber(g.out, "poses_valid"));
  EXPECT_EQ(graspmap::test::jsonNumber(info.out, "voxels"), graspmap::test::jsonNumber(g.out, "voxels"));
  // Same arguments, one thread: byte-identical map.
  const auto g1 = runTool("generate --object " + cyl + " --hand " + hand + " --config " + cfg +
                          " --sigma 0.03 --orientations 16 --threads 1 -q -o " + dir.file("c1.gmap"));
  ASSERT_EQ(g1.exit_code, 0) << g1.err;
  EXPECT_TRUE(graspmap::readFile(dir.file("c.gmap")) == graspmap::readFile(dir.file("c1.gmap")));
  // A damaged map is refused by info.
  std::string bytes = graspmap::readFile(dir.file("c.gmap"));
  bytes[bytes.size() / 3] = static_cast<char>(bytes[bytes.size() / 3] ^ 4);
  const auto bad = runTool("info " + dir.write("bad.gmap", bytes));
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_TRUE(has(bad.err, "corrupted")) << bad.err;
  const auto trunc = runTool("info " + dir.write("t.gmap", bytes.substr(0, 100)));
  EXPECT_EQ(trunc.exit_code, 2);
  EXPECT_TRUE(has(trunc.err, "truncated")) << trunc.err;
}

// Issue 29: the DLR-HIT II as URDF + extra YAML gives the YAML hand's map. The provenance names the
// hand file and hashes its bytes (for a URDF, followed by the extra file's), so those two entries
// differ; with them set to the YAML map's, the serialised map is the YAML map's bytes.
TEST(Cli, GenerateWithTheUrdfHandGivesTheYamlHandsMapBarTheHandFileEntries) {
  TempDir dir;
  const std::string cyl = smallCylinder(dir);
  const std::string hands = sourceDir() + "/config/hands/dlr_hit_ii";
  const std::string args = " --config " + sourceDir() + "/config/generate.yaml --sigma 0.03 --orientations 16 -q -o ";
  const auto y = runTool("generate --object " + cyl + " --hand " + hands + ".yaml" + args + dir.file("y.gmap"));
  ASSERT_EQ(y.exit_code, 0) << y.err;
  const auto u = runTool("generate --object " + cyl + " --hand " + hands + ".urdf" + args + dir.file("u.gmap"));
  ASSERT_EQ(u.exit_code, 0) << u.err;
  const graspmap::map::GraspMap ym = graspmap::map::loadMap(dir.file("y.gmap"));
  graspmap::map::GraspMap um = graspmap::map::loadMap(dir.file("u.gmap"));
  ASSERT_GT(ym.poses.size(), 0u);
  ASSERT_EQ(um.provenance.size(), ym.provenance.size());
  std::size_t differing = 0;
  for (std::size_t i = 0; i < ym.provenance.size(); ++i) {
    ASSERT_EQ(um.provenance[i].first, ym.provenance[i].first);
    if (um.provenance[i].second == ym.provenance[i].second) continue;
    ++differing;
    EXPECT_TRUE(ym.provenance[i].first == "hand.file" || ym.provenance[i].first == "hand.xxh3")
        << ym.provenance[i].first;
    um.provenance[i].second = ym.provenance[i].second;
  }
  EXPECT_EQ(differing, 2u);
  EXPECT_TRUE(graspmap::map::serializeMap(um) == graspmap::readFile(dir.file("y.gmap")));
  // physics and the other readers take the same --hand/--hand-extra; a missing extra file is named.
  const auto noextra = runTool("generate --object " + cyl + " --hand " +
                               dir.write("h.urdf", graspmap::readFile(hands + ".urdf")) + args + dir.file("n.gmap"));
  EXPECT_EQ(noextra.exit_code, 2);
  EXPECT_TRUE(has(noextra.err, dir.file("h.hand.yaml") +
                                   " (the default beside the URDF) does not exist; give one with --hand-extra"))
      << noextra.err;
  const auto extra = runTool("generate --object " + cyl + " --hand " + dir.file("h.urdf") + " --hand-extra " + hands +
                             ".hand.yaml" + args + dir.file("e.gmap"));
  ASSERT_EQ(extra.exit_code, 0) << extra.err;
  // The same files' bytes under another name: the same hash.
  const auto hash = [](const graspmap::map::GraspMap& m) {
    for (const auto& [k, v] : m.provenance)
      if (k == "hand.xxh3") return v;
    return std::string();
  };
  EXPECT_EQ(hash(graspmap::map::loadMap(dir.file("e.gmap"))), hash(graspmap::map::loadMap(dir.file("u.gmap"))));
  EXPECT_NE(hash(graspmap::map::loadMap(dir.file("u.gmap"))), hash(ym));
}

TEST(Cli, HandInfoOfTheUrdfHandIsTheYamlsPlusTheFits) {
  const std::string hands = sourceDir() + "/config/hands/dlr_hit_ii";
  const auto y = runTool("hand info " + hands + ".yaml");
  ASSERT_EQ(y.exit_code, 0) << y.err;
  const auto u = runTool("hand info " + hands + ".urdf");
  ASSERT_EQ(u.exit_code, 0) << u.err;
  ASSERT_EQ(u.out.compare(0, y.out.size(), y.out), 0) << u.out;
  const std::string fits = u.out.substr(y.out.size());
  EXPECT_EQ(std::count(fits.begin(), fits.end(), '\n'), 20);  // 4 cylinders per finger
  EXPECT_TRUE(
      has(fits, "fit    thumb_base       <collision> 0: cylinder -> capsule, volume x1.252, largest gap 9.00 mm"))
      << fits;
  const auto j = runTool("hand info " + hands + ".urdf --json");
  ASSERT_EQ(j.exit_code, 0) << j.err;
  EXPECT_TRUE(has(j.out, "\"format\": \"urdf\"")) << j.out;
  EXPECT_TRUE(has(j.out, "\"max_gap\": 0.0085")) << j.out;
}

TEST(Cli, GenerateErrorsWriteNothing) {
  TempDir dir;
  const std::string hand = sourceDir() + "/config/hands/dlr_hit_ii.yaml";
  const std::string obj = sourceDir() + "/meshes/box_60mm.obj";
  struct Case {
    std::string args, message;
  };
  const Case cases[] = {
      {"--sigma 0", "generate.sigma = 0"},
      {"--orientations 0", "generate.orientations = 0"},
      {"--mu -1", "generate.mu"},
      {"--fingers thumb,pinky", "has no finger 'pinky'"},
      {"--fingers thumb", "at least two fingers"},
      {"--checkpoint-interval -1", "checkpoint interval must be >= 0"},
      {"--config " + dir.write("bad.yaml", "sigma: [1\n"), "malformed YAML"},
      {"--config " + dir.write("key.yaml", "sigma: 0.02\ncolour: red\n"), "key.yaml:2: generate.colour: unknown key"},
      {"--config " + dir.write("val.yaml", "orientations: many\n"), "'many' is not a valid value"},
      // Removed with the complete search: an old configuration is refused, not silently ignored.
      {"--config " + dir.write("old.yaml", "prototype_attempts: 6\n"),
       "old.yaml:1: generate.prototype_attempts: unknown key"},
      {"--config " + dir.write("tries.yaml", "prototype_tries: -1\n"),
       "generate.prototype_tries = -1: must be in [0, 10000]"},
      {"--config " + dir.write("dup.yaml", "sigma: 0.02\nsigma: 0.03\n"), "dup.yaml:2: generate.sigma: duplicate key"},
      {"--config " + dir.write("keyseq.yaml", "[a]: 1\n"), "a key must be a plain name"},
      {"--sigma 1e-9", "generate.sigma = 1e-09: must be in [0.002, 0.5] m"},
      {"--sigma 0.003 --orientations 100000", "orientations = 431879700000 poses for this process (limit 1e10)"},
  };
  for (const auto& c : cases) {
    const auto r = runTool("generate --object " + obj + " --hand " + hand + " " + c.args + " -o " + dir.file("m.gmap"));
    EXPECT_EQ(r.exit_code, 2) << c.args;
    EXPECT_TRUE(has(r.err, c.message)) << c.args << "\n" << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir.file("m.gmap"))) << c.args;
  }
  const auto nodir = runTool("generate --object " + obj + " --hand " + hand + " -o " + dir.file("no/such/m.gmap"));
  EXPECT_EQ(nodir.exit_code, 2);
  EXPECT_TRUE(
      has(nodir.err, "no/such/m.gmap: cannot create files in " + dir.file("no/such") + ": No such file or directory"))
      << nodir.err;
  const auto missing =
      runTool("generate --object " + dir.file("none.ply") + " --hand " + hand + " -o " + dir.file("m.gmap"));
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_TRUE(has(missing.err, "none.ply: No such file"));
}

TEST(Cli, GoldenMapsRegenerateIdentically) {
  TempDir dir;
  for (const std::string name : {"cylinder_study", "box_60mm"}) {
    const std::string golden = sourceDir() + "/maps/" + name + "_coarse.gmap";
    const std::string fresh = dir.file(name + ".gmap");
    const auto g = runTool("generate --object " + sourceDir() + "/meshes/" + name + ".obj --hand " + sourceDir() +
                           "/config/hands/dlr_hit_ii.yaml --config " + sourceDir() +
                           "/config/generate.yaml --sigma 0.03 --orientations 24 -q -o " + fresh);
    ASSERT_EQ(g.exit_code, 0) << g.err;
    const auto d = runTool("diff " + golden + " " + fresh + " --json");
    EXPECT_EQ(d.exit_code, 0) << d.out;
    EXPECT_TRUE(has(d.out, "\"equal\": true"));
    EXPECT_TRUE(graspmap::readFile(golden) == graspmap::readFile(fresh)) << name;
  }
}

// graspmap pose re-evaluates a stored pose with the generator's own function and finds the record
// equal; it explains a rejected pose by stage; bad pose arguments are refused.
TEST(Cli, PoseExplainsStoredAndRejectedPoses) {
  const std::string base = "pose --object " + sourceDir() + "/meshes/box_60mm.obj --hand " + sourceDir() +
                           "/config/hands/dlr_hit_ii.yaml --config " + sourceDir() +
                           "/config/generate.yaml --sigma 0.03 --orientations 24";
  const std::string golden = sourceDir() + "/maps/box_60mm_coarse.gmap";
  const auto ok = runTool(base + " --map " + golden + " --pose 0 --json");
  ASSERT_EQ(ok.exit_code, 0) << ok.err << ok.out;
  EXPECT_TRUE(has(ok.out, "\"status\": \"valid\""));
  EXPECT_TRUE(has(ok.out, "\"agrees_with_map\": true"));
  EXPECT_TRUE(has(ok.out, "\"verdict\": \"clear\""));
  EXPECT_TRUE(has(ok.out, "\"part\": \"index.link[3]\""));  // every part's clearance is listed
  // The grid's first near voxel, orientation 0: some stage rejects it, and the text says which.
  const auto text = runTool(base + " --map " + golden + " --voxel 0,0,0");
  EXPECT_EQ(text.exit_code, 2);
  EXPECT_TRUE(has(text.err, "voxel 0,0,0 holds 0 poses")) << text.err;
  // A pose off the grid is evaluated too (docs/map-generation.md, "graspmap pose").
  const auto off = runTool(base + " --position 0.001,0.002,0.003 --orientation 1,0,0,0");
  EXPECT_EQ(off.exit_code, 0) << off.err;
  EXPECT_TRUE(has(off.out, "off the grid")) << off.out;
  const auto badq = runTool(base + " --position 0,0,0 --orientation 1,0,0");
  EXPECT_EQ(badq.exit_code, 2);
  EXPECT_TRUE(has(badq.err, "expected four numbers")) << badq.err;
  const auto both = runTool(base + " --position 0,0,0 --orientation 1,0,0,0 --map " + golden + " --pose 0");
  EXPECT_EQ(both.exit_code, 2);
  const auto range = runTool(base + " --map " + golden + " --pose 99999");
  EXPECT_EQ(range.exit_code, 2);
  EXPECT_TRUE(has(range.err, "the map has")) << range.err;
  // Another object's map is refused.
  const auto foreign = runTool(base + " --map " + sourceDir() + "/maps/cylinder_study_coarse.gmap --pose 0");
  EXPECT_EQ(foreign.exit_code, 2);
  EXPECT_TRUE(has(foreign.err, "generated with another object")) << foreign.err;
}

// Issue 10's example of a grasp "missing" from the mug map (voxel (14, 8, 22), orientation 1301,
// contacts on samples 431, 1466, 1091): checked as given, the thumb's distal phalanx is 9 mm inside
// the mug at the thumb's only IK solution, so the map is right to hold nothing there.
TEST(Cli, PoseContactsExplainsWhyTheIssuesExampleGraspIsRefused) {
  const std::string base = "pose --object " + sourceDir() + "/meshes/025_mug.ply --hand " + sourceDir() +
                           "/config/hands/dlr_hit_ii.yaml --config " + sourceDir() +
                           "/config/generate.yaml --position -0.036395,-0.118272,0.190422 --orientation "
                           "0.408645,-0.847368,0.272244,0.202140";
  const auto r = runTool(base + " --contacts 431,1466,1091 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(has(r.out, "\"status\": \"link_collision\"")) << r.out;
  EXPECT_TRUE(has(r.out, "thumb sample 431: thumb.link[3] link_hits_object")) << r.out;
  const auto at = r.out.find("\"part\": \"thumb.link[3]\"");
  ASSERT_NE(at, std::string::npos);
  const double clearance = graspmap::test::jsonNumber(r.out.substr(at), "clearance");
  EXPECT_LT(clearance, -0.008);  // 9.1 mm deep (the exact test), not a graze
  EXPECT_GT(clearance, -0.010);
  const auto count = runTool(base + " --contacts 431,1466");
  EXPECT_EQ(count.exit_code, 2);
  EXPECT_TRUE(has(count.err, "expected 3 comma-separated sample indices")) << count.err;
  const auto range = runTool(base + " --contacts 431,1466,99999");
  EXPECT_EQ(range.exit_code, 2);
  EXPECT_TRUE(has(range.err, "sample indices are integers in [0, 1515)")) << range.err;
}

TEST(Cli, ExportRowsMatchInfoCounts) {
  TempDir dir;
  const std::string golden = sourceDir() + "/maps/cylinder_study_coarse.gmap";
  const auto e = runTool("export " + golden + " --ply " + dir.file("m.ply") + " --color epsilon --poses-csv " +
                         dir.file("p.csv") + " --voxels-csv " + dir.file("v.csv"));
  ASSERT_EQ(e.exit_code, 0) << e.err;
  const auto info = runTool("info " + golden + " --json");
  ASSERT_EQ(info.exit_code, 0);
  auto lines = [](const std::string& s) { return static_cast<double>(std::count(s.begin(), s.end(), '\n')); };
  EXPECT_EQ(lines(graspmap::readFile(dir.file("p.csv"))) - 1, graspmap::test::jsonNumber(info.out, "poses"));
  EXPECT_EQ(lines(graspmap::readFile(dir.file("v.csv"))) - 1, graspmap::test::jsonNumber(info.out, "voxels"));
  const std::string ply = graspmap::readFile(dir.file("m.ply"));
  EXPECT_TRUE(has(
      ply, "element vertex " +
               std::to_string(static_cast<long long>(graspmap::test::jsonNumber(info.out, "valid_voxels"))) + "\n"));
  EXPECT_TRUE(has(ply, "property float quality"));
  // Different maps: exit 1 with what differs; errors: exit 2.
  const auto d = runTool("diff " + golden + " " + sourceDir() + "/maps/box_60mm_coarse.gmap --json");
  EXPECT_EQ(d.exit_code, 1);
  EXPECT_TRUE(has(d.out, "\"equal\": false"));
  const auto missing = runTool("diff " + golden + " " + dir.file("none.gmap"));
  EXPECT_EQ(missing.exit_code, 2);
  const auto nothing = runTool("export " + golden);
  EXPECT_EQ(nothing.exit_code, 2);
  EXPECT_TRUE(has(nothing.err, "nothing to export"));
  const auto color = runTool("export " + golden + " --ply " + dir.file("x.ply") + " --color blue");
  EXPECT_EQ(color.exit_code, 2);
  EXPECT_FALSE(std::filesystem::exists(dir.file("x.ply")));
}

// diff compares every stored field: a map that differs from the golden one only in a field the
// old diff skipped (the hand's TCP, a pose's contacts) is "different" (exit 1). A file whose
// checksums are valid but whose content is impossible (NaN epsilon) is an error (exit 2) for
// diff and info, never "equal".
TEST(Cli, DiffSeesEveryFieldAndImpossibleMapsAreErrors) {
  TempDir dir;
  const std::string golden = sourceDir() + "/maps/cylinder_study_coarse.gmap";
  const graspmap::map::GraspMap m = graspmap::map::loadMap(golden);
  ASSERT_GT(m.poses.size(), 0u);
  graspmap::map::GraspMap tcp = m;
  tcp.hand.tcp.x() += 1e-9;
  graspmap::map::writeMap(tcp, dir.file("tcp.gmap"));
  const auto d = runTool("diff " + golden + " " + dir.file("tcp.gmap") + " --json --tolerance-value 1e-10");
  EXPECT_EQ(d.exit_code, 1) << d.out << d.err;
  EXPECT_TRUE(has(d.out, "\"equal\": false"));
  EXPECT_TRUE(has(d.out, "\"what\": \"hand\"")) << d.out;
  graspmap::map::GraspMap contact = m;
  contact.poses[0].contacts[0] =
      (contact.poses[0].contacts[0] + 1) % static_cast<std::uint32_t>(m.object.sample_points.size());
  {  // the thumb's region holds its contact (format 3): that sample alone
    auto& p = contact.poses[0];
    p.region.erase(p.region.begin(), p.region.begin() + p.ricr_samples[0]);
    p.region.insert(p.region.begin(), p.contacts[0]);
    p.ricr_samples[0] = 1;
  }
  graspmap::map::writeMap(contact, dir.file("contact.gmap"));
  const auto c = runTool("diff " + golden + " " + dir.file("contact.gmap"));
  EXPECT_EQ(c.exit_code, 1) << c.out << c.err;
  EXPECT_TRUE(has(c.out, "\"what\": \"contacts\"")) << c.out;
  const std::string bad =
      dir.write("nan.gmap", graspmap::test::gmap::patched<float>(m, graspmap::test::gmap::kPoses, 28, std::nanf("")));
  const auto info = runTool("info " + bad);
  EXPECT_EQ(info.exit_code, 2);
  EXPECT_TRUE(has(info.err, "nan.gmap: inconsistent map: pose 0 (voxel ")) << info.err;
  EXPECT_TRUE(has(info.err, "epsilon = nan")) << info.err;
  const auto nd = runTool("diff " + golden + " " + bad + " --json");
  EXPECT_EQ(nd.exit_code, 2);
  EXPECT_FALSE(has(nd.out, "\"equal\": true"));
  EXPECT_TRUE(has(nd.err, "epsilon = nan")) << nd.err;
}

TEST(Cli, KilledGenerateResumesToTheSameMap) {
  TempDir dir;
  const std::string cyl = smallCylinder(dir);
  const std::string args = "generate --object " + cyl + " --hand " + sourceDir() +
                           "/config/hands/dlr_hit_ii.yaml --sigma 0.02 --orientations 24 --checkpoint-interval 0 -q";
  const auto full = runTool(args + " -o " + dir.file("full.gmap") + " --json");
  ASSERT_EQ(full.exit_code, 0) << full.err;
  // Start a run, kill it (SIGKILL) as soon as its first checkpoint exists, then rerun it.
  const std::string out = dir.file("run.gmap");
  const std::string script =
      std::string(GRASPMAP_BIN) + " " + args + " -o " + out + " & pid=$!; while [ ! -f " + out +
      ".ckpt ] && kill -0 $pid 2>/dev/null; do sleep 0.01; done; kill -9 $pid 2>/dev/null; wait $pid";
  std::system(("sh -c '" + script + "' >/dev/null 2>&1").c_str());
  ASSERT_TRUE(std::filesystem::exists(out + ".ckpt")) << "the run finished before a checkpoint was seen";
  EXPECT_FALSE(std::filesystem::exists(out));  // nothing half-written
  const auto resumed = runTool(args + " -o " + out + " --json");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  // The rerun evaluated only what the checkpoint did not hold.
  EXPECT_LT(graspmap::test::jsonNumber(resumed.out, "poses_evaluated"),
            graspmap::test::jsonNumber(full.out, "poses_evaluated"));
  EXPECT_TRUE(graspmap::readFile(out) == graspmap::readFile(dir.file("full.gmap")));
  EXPECT_FALSE(std::filesystem::exists(out + ".ckpt"));  // removed on completion
}

TEST(Cli, MergedShardsEqualTheSingleRunMapAndMissingShardsAreRefused) {
  TempDir dir;
  const std::string base = "generate --object " + sourceDir() + "/meshes/box_60mm.obj --hand " + sourceDir() +
                           "/config/hands/dlr_hit_ii.yaml --config " + sourceDir() +
                           "/config/generate.yaml --sigma 0.03 --orientations 24 -q";
  for (int i = 0; i < 2; ++i) {
    const auto r =
        runTool(base + " --shard " + std::to_string(i) + "/2 -o " + dir.file("s" + std::to_string(i) + ".gmap"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  const auto m = runTool("merge " + dir.file("s1.gmap") + " " + dir.file("s0.gmap") + " -o " + dir.file("m.gmap"));
  ASSERT_EQ(m.exit_code, 0) << m.err;
  EXPECT_TRUE(graspmap::readFile(dir.file("m.gmap")) == graspmap::readFile(sourceDir() + "/maps/box_60mm_coarse.gmap"));
  const auto missing = runTool("merge " + dir.file("s0.gmap") + " -o " + dir.file("x.gmap"));
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_TRUE(has(missing.err, "shard 1/2 is missing"));
  EXPECT_FALSE(std::filesystem::exists(dir.file("x.gmap")));
  for (const char* bad : {"2/2", "a/b", "1", "-1/2"}) {
    const auto r = runTool(base + " --shard " + std::string(bad) + " -o " + dir.file("y.gmap"));
    EXPECT_EQ(r.exit_code, 2) << bad;
  }
}

TEST(Cli, BatchDoesSkipsAndSurvivesFailures) {
  TempDir dir;
  // Two good objects (one with a per-object option), one missing file (bad options are refused before
  // the first map: BatchRefusesBadEntriesBeforeTheFirstMap).
  std::filesystem::copy_file(sourceDir() + "/meshes/box_60mm.obj", dir.file("box_60mm.obj"));
  std::filesystem::copy_file(sourceDir() + "/meshes/cylinder_study.obj", dir.file("cyl.obj"));
  const std::string manifest = dir.write("objects.txt",
                                         "# objects\nbox_60mm.obj --sigma 0.03 --orientations 24\nmissing.obj\n"
                                         "cyl.obj --sigma 0.03 --orientations 16   # comment\n");
  const std::string common = "batch --manifest " + manifest + " --hand " + sourceDir() +
                             "/config/hands/dlr_hit_ii.yaml --config " + sourceDir() + "/config/generate.yaml -o " +
                             dir.file("maps") + " --json";
  const auto first = runTool(common);
  EXPECT_EQ(first.exit_code, 2);  // some objects failed
  EXPECT_TRUE(has(first.out, "missing.obj: No such file")) << first.out;
  EXPECT_TRUE(std::filesystem::exists(dir.file("maps/box_60mm.gmap")));
  EXPECT_TRUE(std::filesystem::exists(dir.file("maps/cyl.gmap")));
  EXPECT_TRUE(std::filesystem::exists(dir.file("maps/batch-summary.json")));
  // The box map equals the golden one made by a single generate.
  EXPECT_TRUE(graspmap::readFile(dir.file("maps/box_60mm.gmap")) ==
              graspmap::readFile(sourceDir() + "/maps/box_60mm_coarse.gmap"));
  // Second run: complete maps are skipped.
  const auto second = runTool(common);
  const auto skipped_pos = second.out.find("\"skipped\": [");
  ASSERT_NE(skipped_pos, std::string::npos);
  EXPECT_TRUE(has(second.out.substr(skipped_pos), "box_60mm.gmap"));
  EXPECT_TRUE(has(second.out, "\"done\": []")) << second.out;
  // Sharded over manifest entries: shard 1/2 takes entry 1.
  const auto shard = runTool(common + " --shard 1/2");
  EXPECT_TRUE(has(shard.out, "missing.obj"));
  EXPECT_FALSE(has(shard.out, "box_60mm.obj"));
  EXPECT_TRUE(std::filesystem::exists(dir.file("maps/batch-summary-1-of-2.json")));
}

TEST(Cli, NearestBruteMatchesEdtDistances) {
  TempDir dir;
  const std::string base = "generate --object " + sourceDir() + "/meshes/box_60mm.obj --hand " + sourceDir() +
                           "/config/hands/dlr_hit_ii.yaml --config " + sourceDir() +
                           "/config/generate.yaml --sigma 0.03 --orientations 24 -q";
  ASSERT_EQ(runTool(base + " --nearest brute -o " + dir.file("b.gmap")).exit_code, 0);
  ASSERT_EQ(runTool("export " + dir.file("b.gmap") + " -q --voxels-csv " + dir.file("b.csv")).exit_code, 0);
  ASSERT_EQ(
      runTool("export " + sourceDir() + "/maps/box_60mm_coarse.gmap -q --voxels-csv " + dir.file("e.csv")).exit_code,
      0);
  // Same distance column (the last) on every line.
  std::istringstream b(graspmap::readFile(dir.file("b.csv"))), e(graspmap::readFile(dir.file("e.csv")));
  std::string lb, le;
  std::size_t lines = 0;
  while (std::getline(b, lb) && std::getline(e, le)) {
    EXPECT_EQ(lb.substr(lb.rfind(',')), le.substr(le.rfind(','))) << lines;
    ++lines;
  }
  EXPECT_GT(lines, 1000u);
  const auto bad = runTool(base + " --nearest fast -o " + dir.file("x.gmap"));
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_TRUE(has(bad.err, "must be edt or brute"));
}

TEST(Cli, GenerateFromAPointCloud) {
  // The study cylinder as a PCD cloud without normals: estimated normals, sample-based distance
  // field for the collision checks; the run completes and writes a valid map.
  TempDir dir;
  graspmap::object::ObjectOptions opt;
  opt.sampling.spacing = 0.004;
  const auto m = graspmap::io::loadObject(sourceDir() + "/meshes/cylinder_study.obj", opt);
  std::string pcd = "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " +
                    std::to_string(m.samples.size()) + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " +
                    std::to_string(m.samples.size()) + "\nDATA ascii\n";
  for (const auto& p : m.samples.points) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "%.7g %.7g %.7g\n", p.x(), p.y(), p.z());
    pcd += buf;
  }
  const std::string cloud = dir.write("cyl.pcd", pcd);
  const auto g =
      runTool("generate --object " + cloud + " --hand " + sourceDir() + "/config/hands/dlr_hit_ii.yaml --config " +
              sourceDir() + "/config/generate.yaml --sigma 0.03 --orientations 24 -q --json -o " + dir.file("c.gmap"));
  ASSERT_EQ(g.exit_code, 0) << g.err;
  EXPECT_GT(graspmap::test::jsonNumber(g.out, "poses_evaluated"), 0.0);
  const auto info = runTool("info " + dir.file("c.gmap") + " --json");
  EXPECT_EQ(info.exit_code, 0) << info.err;
}

TEST(Cli, ReplayWritesTrajectoryMetricsAndPlot) {
  TempDir dir;
  const std::string m = sourceDir() + "/maps/cylinder_study.gmap";
  const auto r = runTool("replay --map " + m + " --script " + sourceDir() + "/config/replay/side_approach.yaml -o " +
                         dir.file("out") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* key : {"\"success\"", "\"time_to_complete\"", "\"path_length\"", "\"triggered_at\": 4",
                          "\"epsilon\"", "\"collisions\"", "\"first_contact_time\""}) {
    EXPECT_TRUE(has(r.out, key)) << key;
  }
  const std::string csv = graspmap::readFile(dir.file("out/trajectory.csv"));
  EXPECT_EQ(csv.rfind("t,x,y,z,qw,qx,qy,qz,zone,alpha,vux,vuy,vuz,vrx,vry,vrz,target,lambda,wx,wy,wz,blocked\n", 0),
            0u);
  EXPECT_GT(std::count(csv.begin(), csv.end(), '\n'), 1000);
  for (const char* zone : {",outer,", ",interpolation,", ",grasp,"}) EXPECT_TRUE(has(csv, zone)) << zone;
  EXPECT_TRUE(has(graspmap::readFile(dir.file("out/trajectory.svg")), "<svg"));
  EXPECT_TRUE(has(graspmap::readFile(dir.file("out/metrics.json")), "\"time_to_complete\""));
  // Bad scripts and maps: exit 2 with the reason.
  struct Case {
    std::string script, message;
  };
  const Case cases[] = {
      {"start: {position: [0.3, 0, 0]}\ncommands: [{t: 0, v: [0, 0, 0]}]\ncolour: red\n", "script.colour: unknown key"},
      {"start: {position: [0.3, 0, 0]}\n", "give either commands (with trigger) or operator"},
      {"start: {position: [0.3, 0, 0]}\ncondition: auto\ncommands: [{t: 0, v: [0, 0, 0]}]\n",
       "must be manual, trigger-when-near"},
      {"start: {position: [0.3, 0, 0]}\ncommands: [{t: 1, v: [0, 0, 0]}, {t: 0.5, v: [0, 0, 0]}]\n", "increasing"},
      {"start: {position: [0.3, 0, 0]}\ncommands: [{t: 0, v: [50, 0, 0]}]\n", "are the units m/s"},
      {"commands: [{t: 0, v: [0, 0, 0]}]\n", "script.start: missing"},
      {"start: {position: [0.3, 0]}\ncommands: [{t: 0, v: [0, 0, 0]}]\n", "list of 3 numbers"},
      {"start: [1\n", "malformed YAML"},
      // Every operator field is required; a duplicate key is refused, not resolved silently.
      {"start: {position: [0.3, 0, 0]}\noperator: {v_max: 0.05}\n", "script.operator.slow_radius: missing (required)"},
      {"start: {position: [0.3, 0, 0]}\noperator: {v_max: 0.05, slow_radius: 0.08, delay: 0.3, noise: 0.3, seed: -1}\n",
       "script.operator.seed: '-1' is not an integer"},
      {"start: {position: [0.3, 0, 0]}\nstart: {position: [0.2, 0, 0]}\ncommands: [{t: 0, v: [0, 0, 0]}]\n",
       "script.start: duplicate key"},
  };
  int i = 0;
  for (const auto& c : cases) {
    const std::string path = dir.write("bad" + std::to_string(i++) + ".yaml", c.script);
    const auto b = runTool("replay --map " + m + " --script " + path + " -o " + dir.file("o"));
    EXPECT_EQ(b.exit_code, 2) << c.script;
    EXPECT_TRUE(has(b.err, c.message)) << c.script << "\n" << b.err;
  }
  const auto badmap = runTool("replay --map " + dir.write("x.gmap", "GRASPMAP but not really") + " --script " +
                              sourceDir() + "/config/replay/side_approach.yaml -o " + dir.file("o2"));
  EXPECT_EQ(badmap.exit_code, 2);
}

TEST(Cli, StudyIsDeterministicForASeed) {
  TempDir dir;
  const std::string m = sourceDir() + "/maps/cylinder_study.gmap";
  const auto a =
      runTool("study --map " + m + " --participants 3 --repetitions 1 --seed 5 -o " + dir.file("a") + " --json");
  const auto b =
      runTool("study --map " + m + " --participants 3 --repetitions 1 --seed 5 -o " + dir.file("b") + " --json");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_EQ(a.out, b.out);
  EXPECT_TRUE(has(a.out, "Time to Complete"));
  EXPECT_TRUE(graspmap::readFile(dir.file("a/study.csv")) == graspmap::readFile(dir.file("b/study.csv")));
  const auto c = runTool("study --map " + m + " --participants 3 --repetitions 1 --seed 6 --json");
  EXPECT_NE(a.out.substr(a.out.find("\"rows\"")), c.out.substr(c.out.find("\"rows\"")));
  const auto p0 = runTool("study --map " + m + " --participants 0");
  EXPECT_EQ(p0.exit_code, 2);
  EXPECT_TRUE(has(p0.err, "--participants = 0"));
  const auto r0 = runTool("study --map " + m + " --repetitions 0");
  EXPECT_EQ(r0.exit_code, 2);
  EXPECT_TRUE(has(r0.err, "--repetitions = 0"));
  const auto bad_operator = runTool("study --map " + m + " --operator robot -o " + dir.file("op"));
  EXPECT_EQ(bad_operator.exit_code, 2);
  EXPECT_TRUE(has(bad_operator.err, "--operator = 'robot': must be simple or human")) << bad_operator.err;
  const auto bad_reading = runTool("study --map " + m + " --distortion none -o " + dir.file("op"));
  EXPECT_EQ(bad_reading.exit_code, 2);
  EXPECT_TRUE(has(bad_reading.err, "--distortion = 'none': must be per-command or fixed")) << bad_reading.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("op")));  // refused before anything is written
  const auto nomap = runTool("study --map " + dir.file("none.gmap"));
  EXPECT_EQ(nomap.exit_code, 2);
  EXPECT_TRUE(has(nomap.err, "none.gmap: No such file"));
}

// Issue 15: data lost without an error.

// Two entries whose files share a stem would write one map (one lost, both regenerated on every
// rerun): refused before any work, naming both entries; --name gives each its own map.
TEST(Cli, BatchRefusesTwoEntriesWritingOneMap) {
  TempDir dir;
  for (const char* sub : {"a", "b"}) {
    std::filesystem::create_directory(dir.file(sub));
    std::filesystem::copy_file(sourceDir() + "/meshes/box_60mm.obj", dir.file(std::string(sub) + "/box.obj"));
  }
  const std::string hand = sourceDir() + "/config/hands/dlr_hit_ii.yaml";
  const std::string manifest = dir.write("m.txt",
                                         "# one stem twice\na/box.obj --sigma 0.05 --orientations 2\n"
                                         "b/box.obj --sigma 0.05 --orientations 2\n");
  for (const std::string shard : {"", " --shard 1/2"}) {  // also when this shard holds only one of them
    const auto r = runTool("batch --manifest " + manifest + " --hand " + hand + " -o " + dir.file("maps") + shard);
    EXPECT_EQ(r.exit_code, 2) << shard;
    EXPECT_EQ(r.err, "error: " + manifest + ":3: b/box.obj writes " + dir.file("maps/box.gmap") + ", as does " +
                         manifest + ":2 (a/box.obj); give one of them --name NAME\n");
    EXPECT_FALSE(std::filesystem::exists(dir.file("maps"))) << "refused before anything was written";
  }
  const std::string two =
      "a/box.obj --sigma 0.05 --orientations 2 --name box_a\n"
      "b/box.obj --name box_b --sigma 0.05 --orientations 2\n";
  const std::string named = dir.write("n.txt", two + "a/box.obj --name ../x\n");
  const auto bad = runTool("batch --manifest " + named + " --hand " + hand + " -q -o " + dir.file("maps"));
  EXPECT_EQ(bad.exit_code, 2);  // the third entry's bad name, refused before the first map
  EXPECT_TRUE(has(bad.err, named + ":3: --name = '../x': must be a file name without '/'")) << bad.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("maps")));
  const auto r = runTool("batch --manifest " + dir.write("n.txt", two) + " --hand " + hand + " -q -o " +
                         dir.file("maps") + " --json");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  ASSERT_TRUE(std::filesystem::exists(dir.file("maps/box_a.gmap")));
  ASSERT_TRUE(std::filesystem::exists(dir.file("maps/box_b.gmap")));
  // Same object bytes, file name and parameters: the same map.
  EXPECT_TRUE(graspmap::readFile(dir.file("maps/box_a.gmap")) == graspmap::readFile(dir.file("maps/box_b.gmap")));
}

// Manifest values are whole tokens, integers are not truncated, and every failure names its
// manifest line on stderr, including errors found only when the entry's options are validated.
TEST(Cli, BatchManifestValuesAreCheckedAndEveryFailureNamesItsLine) {
  TempDir dir;
  std::filesystem::copy_file(sourceDir() + "/meshes/box_60mm.obj", dir.file("box.obj"));
  const std::string manifest = dir.write("m.txt",
                                         "box.obj --orientations 1e20\n"
                                         "box.obj --name b2 --sigma 0.3x\n"
                                         "box.obj --name b3 --sigma 1e-9\n");
  const auto r = runTool("batch --manifest " + manifest + " --hand " + sourceDir() + "/config/hands/dlr_hit_ii.yaml -o " +
                         dir.file("maps"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(has(r.err, manifest + ":1: --orientations = '1e20': must be an integer in [1, 100000]")) << r.err;
  EXPECT_TRUE(has(r.err, manifest + ":2: --sigma = '0.3x' is not a finite number")) << r.err;
  EXPECT_TRUE(has(r.err, manifest + ":3: generate.sigma = 1e-09: must be in [0.002, 0.5] m")) << r.err;
}

// Output problems surface before the work: each case exits 2 at once (a run of these arguments takes
// about 35 s on 2 cores; the refusals take milliseconds) with one line naming the path and the
// reason, and writes nothing.
TEST(Cli, OutputProblemsAreRefusedBeforeTheWork) {
  TempDir dir;
  const std::string cyl = smallCylinder(dir);
  const std::string gen = "generate --object " + cyl + " --hand " + sourceDir() +
                          "/config/hands/dlr_hit_ii.yaml --sigma 0.02 --orientations 100 --checkpoint-interval 0";
  const std::string sub = dir.file("sub");
  std::filesystem::create_directory(sub);
  const std::string kept = dir.write("k.gmap", "previous map");
  std::filesystem::create_directory(dir.file("k.gmap.ckpt"));
  const std::string golden = sourceDir() + "/maps/box_60mm_coarse.gmap";
  struct Case {
    std::string args, message;
  };
  const Case cases[] = {
      {gen + " -o ''", "'': empty output path"},
      {gen + " -o " + sub, sub + ": Is a directory"},
      {gen + " -o " + dir.file("none/m.gmap"),
       dir.file("none/m.gmap") + ": cannot create files in " + dir.file("none") + ": No such file or directory"},
      {gen + " -o " + kept, kept + ".ckpt: Is a directory"},
      {"batch --manifest " + dir.write("m.txt", "c.obj\n") + " --hand " + sourceDir() +
           "/config/hands/dlr_hit_ii.yaml -o " + kept,
       kept + ": cannot create the directory"},
      {"batch --manifest " + dir.write("s.txt", "sub.obj\n") + " --hand " + sourceDir() +
           "/config/hands/dlr_hit_ii.yaml -o " + dir.path().string(),
       dir.file("s.txt") + ":1: " + dir.file("sub.gmap") + ": Is a directory"},
      {"export " + golden + " --ply " + dir.file("none/x.ply"), dir.file("none/x.ply") + ": cannot create files in"},
      {"export " + golden + " --voxels-csv ''", "'': empty output path"},
      {"merge " + golden + " -o " + sub, sub + ": Is a directory"},
      {"object primitive box -o " + sub, sub + ": Is a directory"},
      {"replay --map " + golden + " --script " + sourceDir() + "/config/replay/side_approach.yaml -o " + kept,
       kept + ": cannot create the directory"},
      {"hand workspace " + sourceDir() + "/config/hands/dlr_hit_ii.yaml -o ''", "'': empty output directory"},
  };
  std::filesystem::create_directory(dir.file("sub.gmap"));
  (void)dir.write("sub.obj", "");
  for (const auto& c : cases) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = runTool(c.args);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_EQ(r.exit_code, 2) << c.args;
    EXPECT_TRUE(has(r.err, "error: " + c.message)) << c.args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;  // no progress, no work
    EXPECT_LT(seconds, 5.0) << c.args;
  }
  EXPECT_EQ(graspmap::readFile(kept), "previous map");
  EXPECT_TRUE(std::filesystem::is_empty(sub));
  EXPECT_TRUE(leftovers(dir).empty()) << joined(leftovers(dir));
  for (const char* never : {"none", "m.gmap.ckpt", "x.ply", "c.gmap", "batch-summary.json"}) {
    EXPECT_FALSE(std::filesystem::exists(dir.file(never))) << never;
  }
}

TEST(Cli, OutputInAReadOnlyDirectoryIsRefusedBeforeTheWork) {
  if (::geteuid() == 0) GTEST_SKIP() << "root ignores directory permissions";
  TempDir dir;
  const std::string ro = dir.file("ro");
  std::filesystem::create_directory(ro);
  const std::string kept = dir.write("ro/m.gmap", "previous map");
  ::chmod(ro.c_str(), 0555);
  const std::string hand = sourceDir() + "/config/hands/dlr_hit_ii.yaml";
  const std::string golden = sourceDir() + "/maps/box_60mm_coarse.gmap";
  struct Case {
    std::string args, message;
  };
  const Case cases[] = {
      {"generate --object " + sourceDir() + "/meshes/cylinder_study.obj --hand " + hand +
           " --sigma 0.02 --orientations 100 -o " + kept,
       kept + ": cannot create files in " + ro + ": Permission denied"},
      {"batch --manifest " + dir.write("m.txt", "x.obj\n") + " --hand " + hand + " -o " + ro,
       ro + ": cannot create files in it: Permission denied"},
      {"export " + golden + " --voxels-csv " + ro + "/v.csv",
       ro + "/v.csv: cannot create files in " + ro + ": Permission denied"},
  };
  for (const auto& c : cases) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = runTool(c.args);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_EQ(r.exit_code, 2) << c.args;
    EXPECT_EQ(r.err, "error: " + c.message + "\n") << c.args;
    EXPECT_LT(seconds, 5.0) << c.args;
  }
  EXPECT_EQ(graspmap::readFile(kept), "previous map");
  ::chmod(ro.c_str(), 0755);
}

// A second run writing the same output fails at once, naming the run that holds it (here the test
// itself holds the lock, as a running generate does), and touches nothing.
TEST(Cli, GenerateRefusesAnOutputInUse) {
  TempDir dir;
  const std::string out = dir.write("m.gmap", "previous map");
  const std::string lock = out + ".lock", me = std::to_string(::getpid());
  const int fd = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  ASSERT_EQ(::write(fd, (me + "\n").data(), me.size() + 1), static_cast<ssize_t>(me.size() + 1));
  const std::string hand = sourceDir() + "/config/hands/dlr_hit_ii.yaml";
  const auto r = runTool("generate --object " + sourceDir() + "/meshes/box_60mm.obj --hand " + hand + " --config " +
                         sourceDir() + "/config/generate.yaml --sigma 0.03 --orientations 24 -o " + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "error: " + out + ": in use by another run (pid " + me + ", lock " + lock + ")\n");
  EXPECT_EQ(graspmap::readFile(out), "previous map");
  EXPECT_EQ(graspmap::readFile(lock), me + "\n");  // not removed by a run that does not own it
  EXPECT_FALSE(std::filesystem::exists(out + ".ckpt"));
  // In a batch, the entry whose map is in use fails and says why.
  std::filesystem::copy_file(sourceDir() + "/meshes/box_60mm.obj", dir.file("m.obj"));
  const auto b = runTool("batch --manifest " + dir.write("list.txt", "m.obj\n") + " --hand " + hand + " -o " +
                         dir.path().string() + " --json");
  EXPECT_EQ(b.exit_code, 2);
  EXPECT_TRUE(has(b.out, out + ": in use by another run (pid " + me)) << b.out;
  EXPECT_EQ(graspmap::readFile(out), "previous map");
  ::close(fd);
}

// export writes all its files or none: nothing is replaced when a later output cannot be written
// (here refused up front; a failure while writing, such as a full disk, goes through the same
// AtomicFileSet, tested in core_test), and one file named twice is refused.
TEST(Cli, ExportIsAllOrNothing) {
  TempDir dir;
  const std::string golden = sourceDir() + "/maps/cylinder_study_coarse.gmap";
  const std::string ply = dir.write("m.ply", "previous ply");
  std::filesystem::create_directory(dir.file("p.csv"));
  const auto r = runTool("export " + golden + " --ply " + ply + " --poses-csv " + dir.file("p.csv") + " --voxels-csv " +
                         dir.file("v.csv"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "error: " + dir.file("p.csv") + ": Is a directory\n");
  EXPECT_EQ(graspmap::readFile(ply), "previous ply");
  EXPECT_FALSE(std::filesystem::exists(dir.file("v.csv")));
  const auto fresh =
      runTool("export " + golden + " --ply " + dir.file("new.ply") + " --poses-csv " + dir.file("p.csv"));
  EXPECT_EQ(fresh.exit_code, 2);
  EXPECT_FALSE(std::filesystem::exists(dir.file("new.ply")));
  const auto twice =
      runTool("export " + golden + " --ply " + dir.file("x.csv") + " --voxels-csv " + dir.path().string() + "/./x.csv");
  EXPECT_EQ(twice.exit_code, 2);
  EXPECT_TRUE(has(twice.err, "x.csv: given to both --ply and --voxels-csv")) << twice.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("x.csv")));
  EXPECT_TRUE(leftovers(dir).empty()) << joined(leftovers(dir));
  const auto ok = runTool("export " + golden + " -q --ply " + ply + " --voxels-csv " + dir.file("v.csv"));
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_NE(graspmap::readFile(ply), "previous ply");
  EXPECT_TRUE(std::filesystem::exists(dir.file("v.csv")));
}

// OUT.tmp-<pid> left by a killed run is removed by the next write of OUT, and only that.
TEST(Cli, StaleTempFilesOfKilledRunsAreRemoved) {
  TempDir dir;
  const std::string out = dir.file("v.csv"), dead = std::to_string(graspmap::test::deadPid()), alive = std::to_string(::getpid());
  for (const std::string& name :
       {"v.csv.tmp-" + dead, "v.csv.tmp-" + alive, "v.csv.tmp-" + dead + "x", "w.csv.tmp-" + dead}) {
    (void)dir.write(name, "partial");
  }
  const auto r = runTool("export " + sourceDir() + "/maps/box_60mm_coarse.gmap -q --voxels-csv " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out + ".tmp-" + dead));
  for (const std::string& name : {"v.csv.tmp-" + alive, "v.csv.tmp-" + dead + "x", "w.csv.tmp-" + dead}) {
    EXPECT_TRUE(std::filesystem::exists(dir.file(name))) << name;
  }
}

// SIGINT and SIGTERM: the run saves its checkpoint, says so, exits 130 / 143 and leaves no temporary
// file, lock or changed output; the rerun resumes and writes the uninterrupted map (the golden map of
// these arguments), byte for byte.
TEST(Cli, SignalsSaveTheCheckpointAndTheRerunResumes) {
  TempDir dir;
  const std::string out = dir.write("run.gmap", "previous map"), ckpt = out + ".ckpt";
  const std::string dead = std::to_string(graspmap::test::deadPid());
  (void)dir.write("run.gmap.tmp-" + dead, "partial");  // left by killed runs
  (void)dir.write("run.gmap.ckpt.tmp-" + dead, "partial");
  const std::string args = "generate --object " + sourceDir() + "/meshes/box_60mm.obj --hand " + sourceDir() +
                           "/config/hands/dlr_hit_ii.yaml --config " + sourceDir() +
                           "/config/generate.yaml --sigma 0.03 --orientations 24 --checkpoint-interval 0 -q -o " + out;
  struct Step {
    int signal, exit_code;
    std::string name;
  };
  ino_t previous = 0;
  std::size_t done_before = 0;
  for (const Step& step : {Step{SIGINT, 130, "SIGINT"}, Step{SIGTERM, 143, "SIGTERM"}}) {
    const pid_t pid = startTool(args, dir.file("stdout"), dir.file("stderr"));
    // Signal once this run has written a checkpoint (each write renames a new file into place).
    const bool ready = waitFor(pid, [&] {
      struct stat st {};
      return ::stat(ckpt.c_str(), &st) == 0 && st.st_ino != previous;
    });
    if (!ready) {
      waitTool(pid);
      FAIL() << "the run ended before writing a checkpoint: " << graspmap::readFile(dir.file("stderr"));
    }
    ::kill(pid, step.signal);
    EXPECT_EQ(waitTool(pid), step.exit_code) << step.name;
    const std::string err = graspmap::readFile(dir.file("stderr"));
    const std::string head = "error: " + out + ": interrupted by " + step.name + " after ";
    ASSERT_EQ(err.rfind(head, 0), 0u) << err;
    EXPECT_TRUE(has(err, " of 4311 voxels near the object; checkpoint " + ckpt +
                             " holds them: run the same command again to resume\n"))
        << err;
    const std::size_t done = std::stoul(err.substr(head.size()));
    EXPECT_GT(done, done_before) << "the second run resumed from the first one's checkpoint";
    const auto info = runTool("info " + ckpt + " --json");
    EXPECT_TRUE(has(info.out, "\"checkpoint.done_near\": \"" + std::to_string(done) + "\"")) << step.name;
    EXPECT_EQ(graspmap::readFile(out), "previous map");
    EXPECT_FALSE(std::filesystem::exists(out + ".lock"));
    EXPECT_TRUE(leftovers(dir).empty()) << joined(leftovers(dir));
    struct stat st {};
    ASSERT_EQ(::stat(ckpt.c_str(), &st), 0);
    previous = st.st_ino;
    done_before = done;
  }
  const auto resumed = runTool(args + " --json");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(graspmap::test::jsonNumber(resumed.out, "poses_evaluated"), static_cast<double>((4311 - done_before) * 24));
  EXPECT_TRUE(graspmap::readFile(out) == graspmap::readFile(sourceDir() + "/maps/box_60mm_coarse.gmap"));
  EXPECT_FALSE(std::filesystem::exists(ckpt));
}

// --json: stdout is the JSON document alone (the study printed its table there first); the human
// table goes to stderr.
TEST(Cli, StudyJsonStdoutIsOnlyJson) {
  TempDir dir;
  const auto r = runTool("study --map " + sourceDir() + "/maps/cylinder_study_coarse.gmap --participants 2 --repetitions 1 --json -o " +
                         dir.file("st"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_FALSE(r.out.empty());
  EXPECT_EQ(r.out.front(), '{') << r.out.substr(0, 200);
  EXPECT_EQ(r.out.substr(r.out.size() - 2), "}\n");
  EXPECT_FALSE(has(r.out, "| Undistorted")) << "the table is not on stdout";
  EXPECT_TRUE(has(r.err, "| Undistorted")) << r.err;
  EXPECT_TRUE(graspmap::readFile(dir.file("st/study.json")) == r.out);
}

// info shows the object record the runtime depends on, in text and JSON.
TEST(Cli, InfoShowsTheObjectRecord) {
  const std::string m = sourceDir() + "/maps/cylinder_study_coarse.gmap";
  const auto map = graspmap::map::loadMap(m);
  const auto j = runTool("info " + m + " --json");
  ASSERT_EQ(j.exit_code, 0) << j.err;
  EXPECT_TRUE(has(j.out, "\"object\": {")) << j.out;
  EXPECT_TRUE(has(j.out, "\"samples\": " + std::to_string(map.object.sample_points.size()))) << j.out;
  EXPECT_TRUE(has(j.out, "\"bbox_max\": [0.04, 0.04, 0.06]")) << j.out;
  EXPECT_TRUE(has(j.out, "\"inscribed_cylinder\"")) << j.out;
  const auto t = runTool("info " + m);
  EXPECT_TRUE(has(t.out, "torque scale 0.0721 m")) << t.out;
  EXPECT_TRUE(has(t.out, std::to_string(map.object.sample_points.size()) + " samples")) << t.out;
}

// Range and choice options are refused while parsing (CLI11 checks), as every input error: one
// line naming the option, the value as given and the rule, exit 2, nothing written.
TEST(Cli, RangeAndChoiceOptionsAreRefusedWithOneLineNamingOptionValueAndRule) {
  TempDir dir;
  const std::string golden = sourceDir() + "/maps/box_60mm_coarse.gmap";
  struct Case {
    std::string args, message;
  };
  const Case cases[] = {
      {"study --map " + golden + " --participants 1001", "error: --participants = 1001: must be in [1, 1000]"},
      {"study --map " + golden + " --repetitions 0x65", "error: --repetitions = 0x65: must be in [1, 100]"},
      {"object primitive box --segments 2 -o " + dir.file("b.obj"), "error: --segments = 2: must be in [3, 4096]"},
      {"object primitive sphere --subdivisions 8 -o " + dir.file("s.obj"), "error: --subdivisions = 8: must be in [0, 7]"},
      {"object primitive cone -o " + dir.file("c.obj"), "error: shape = 'cone': must be box, cylinder or sphere"},
      {"export " + golden + " --color red --ply " + dir.file("x.ply"), "error: --color = 'red': must be ricr or epsilon"},
      {"grasp quality --contacts " + dir.file("none.csv") + " --metric l2", "error: --metric = 'l2': must be l1 or linf"},
  };
  for (const auto& c : cases) {
    const auto r = runTool(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args;
    EXPECT_EQ(r.err, c.message + "\n") << c.args;
  }
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

// graspmap view: every bad input is one line on stderr with exit 2, and the previous page stays as
// it was (all files or none). The page itself is tested in Chromium (tests/python/test_viewer.py).
TEST(Cli, ViewRefusesBadInputAndKeepsThePreviousPage) {
  TempDir dir;
  const std::string golden = sourceDir() + "/maps/cylinder_study_coarse.gmap";
  const std::string mesh = sourceDir() + "/meshes/cylinder_study.obj";
  const std::string page = dir.file("page");
  const auto ok = runTool("view " + golden + " --object " + mesh + " -o " + page + " --json");
  if (ok.exit_code == 2 && has(ok.err, "libjs-three")) GTEST_SKIP() << ok.err;
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_TRUE(has(ok.out, "\"valid_voxels\": ")) << ok.out;
  const std::string data = graspmap::readFile(page + "/data.js");
  const std::string index = graspmap::readFile(page + "/index.html");

  std::string newer = graspmap::readFile(golden);
  graspmap::test::gmap::writeAt<std::uint32_t>(newer, 8, 7);
  graspmap::test::gmap::rehash(newer);
  std::string truncated = graspmap::readFile(golden);
  truncated.resize(truncated.size() / 2);
  const std::string bad_csv = dir.write("t.csv", "t,x,y,z,zone,target\n0,0.1,0.2,0.3,outer,-1\n0.1,0.1,0.2,0.3x,outer,-1\n");
  const std::string cloud = dir.write("cloud.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                                                   "property float y\nproperty float z\nend_header\n0 0 0\n1 0 0\n0 1 0\n");
  const std::string a_file = dir.write("file.txt", "x");
  struct Case {
    std::string args, message;
  };
  const Case cases[] = {
      {"view " + dir.file("missing.gmap") + " -o " + page, dir.file("missing.gmap") + ": No such file or directory"},
      {"view " + dir.write("newer.gmap", newer) + " -o " + page, "format version 7 is newer than this tool's 3"},
      {"view " + dir.write("half.gmap", truncated) + " -o " + page, "truncated"},
      {"view " + golden + " --trajectory " + bad_csv + " -o " + page,
       bad_csv + ": line 3, column z: '0.3x' is not a number"},
      {"view " + golden + " --trajectory " + dir.file("nowhere") + " -o " + page, dir.file("nowhere")},
      {"view " + golden + " --three-js " + dir.file("no-three") + " -o " + page,
       dir.file("no-three") + "/build/three.min.js: three.js file not found (install Debian's libjs-three"},
      {"view " + golden + " --object " + cloud + " -o " + page, cloud + ": a point cloud, not a mesh"},
      {"view " + golden + " --object " + mesh + " --scale -1 -o " + page, "--scale: -1 (must be a finite number > 0)"},
      {"view " + golden + " -o " + a_file, a_file},
      {"view " + golden + " -o ''", "error: "},
  };
  for (const auto& c : cases) {
    const auto r = runTool(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.err;
    EXPECT_TRUE(has(r.err, c.message)) << c.args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(graspmap::readFile(page + "/data.js"), data) << c.args;
    EXPECT_EQ(graspmap::readFile(page + "/index.html"), index) << c.args;
  }
  EXPECT_TRUE(leftovers(dir).empty()) << joined(leftovers(dir));
  // A different mesh is drawn, with a warning that it is not the map's object.
  const std::string other = sourceDir() + "/meshes/box_60mm.obj";
  const auto warned = runTool("view " + golden + " --object " + other + " -o " + dir.file("other"));
  EXPECT_EQ(warned.exit_code, 0) << warned.err;
  EXPECT_TRUE(has(warned.err, "warning: " + other + ": not the file the map was generated from")) << warned.err;
}

// graspmap lookup against the poses and voxels CSV of export (another path through the map).
TEST(Cli, LookupGivesTheStoredPosesOfAVoxelAPoseAndAPoint) {
  TempDir dir;
  const std::string golden = sourceDir() + "/maps/cylinder_study_coarse.gmap";
  ASSERT_EQ(runTool("export " + golden + " -q --poses-csv " + dir.file("p.csv") + " --voxels-csv " + dir.file("v.csv"))
                .exit_code,
            0);
  std::istringstream poses(graspmap::readFile(dir.file("p.csv")));
  std::string line;
  std::getline(poses, line);                                                 // header
  std::map<std::string, std::vector<std::pair<int, std::string>>> by_voxel;  // "i, j, k" -> (pose, epsilon)
  for (int n = 0; std::getline(poses, line); ++n) {
    std::vector<std::string> c;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) c.push_back(cell);
    by_voxel[c[0] + ", " + c[1] + ", " + c[2]].emplace_back(n, c[10]);
  }
  ASSERT_FALSE(by_voxel.empty());
  const auto& [key, list] = *by_voxel.rbegin();
  std::string ijk = key;
  ijk.erase(std::remove(ijk.begin(), ijk.end(), ' '), ijk.end());
  const auto r = runTool("lookup " + golden + " --voxel " + ijk + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(has(r.out, "\"voxel\": [" + key + "]")) << r.out;
  for (const auto& [n, eps] : list) {
    EXPECT_TRUE(has(r.out, "\"pose\": " + std::to_string(n) + ",")) << n;
    EXPECT_NEAR(
        std::stod(r.out.substr(r.out.find("\"epsilon\": ", r.out.find("\"pose\": " + std::to_string(n) + ",")) + 11)),
        std::stod(eps), 1e-8 * std::stod(eps));
  }
  const int n = list.back().first;
  const auto one = runTool("lookup " + golden + " --pose " + std::to_string(n));
  ASSERT_EQ(one.exit_code, 0) << one.err;
  EXPECT_TRUE(has(one.out, "voxel (" + key + ")\n  pose " + std::to_string(n) + ": epsilon")) << one.out;
  // --regions: one line per region sample, as many as the pose's region sizes (the CSV's ricr columns).
  {
    const auto rg = runTool("lookup " + golden + " --pose " + std::to_string(n) + " --regions");
    ASSERT_EQ(rg.exit_code, 0) << rg.err;
    std::istringstream again(graspmap::readFile(dir.file("p.csv")));
    std::getline(again, line);
    for (int k = 0; k <= n; ++k) std::getline(again, line);
    std::vector<std::string> c;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) c.push_back(cell);
    const std::size_t expected = std::stoul(c[11]) + std::stoul(c[12]) + std::stoul(c[13]);  // ricr_thumb ..
    std::size_t lines = 0;
    for (std::size_t at = rg.out.find("region sample "); at != std::string::npos;
         at = rg.out.find("region sample ", at + 1))
      ++lines;
    EXPECT_EQ(lines, expected) << rg.out;
    EXPECT_GE(expected, 3u);  // every region holds its contact
  }
  // An empty voxel names its nearest valid voxel as the voxels CSV does.
  std::istringstream voxels(graspmap::readFile(dir.file("v.csv")));
  std::getline(voxels, line);
  std::string empty_row;
  while (std::getline(voxels, line))
    if (line.find(",0,") != std::string::npos &&
        line.find(",0,") == line.find(',', line.find(',', line.find(',') + 1) + 1)) {
      empty_row = line;
      break;
    }
  ASSERT_FALSE(empty_row.empty());
  std::vector<std::string> c;
  std::stringstream ss(empty_row);
  for (std::string cell; std::getline(ss, cell, ',');) c.push_back(cell);
  const auto e = runTool("lookup " + golden + " --voxel " + c[0] + "," + c[1] + "," + c[2]);
  ASSERT_EQ(e.exit_code, 0) << e.err;
  EXPECT_TRUE(has(e.out, ": 0 poses\n  nearest valid voxel (" + c[4] + ", " + c[5] + ", " + c[6] + ") at")) << e.out;
  const auto bad = [&](const std::string& args, const std::string& message) {
    const auto b = runTool("lookup " + golden + " " + args);
    EXPECT_EQ(b.exit_code, 2) << args;
    EXPECT_TRUE(has(b.err, message)) << args << "\n" << b.err;
  };
  bad("--voxel 1,2", "--voxel = '1,2': expected three integers i,j,k");
  bad("--voxel 1,2,3x", "'3x' is not a number");
  bad("--voxel 1.5,2,3", "i must be an integer in [0, ");
  bad("--voxel 0,0,999", "k must be an integer in [0, ");
  bad("--pose -1", "--pose = -1: not a pose index of the map");
  bad("--pose 99999999", "--pose = 99999999: not a pose index of the map");
  bad("--point 9,9,9", "--point = '9,9,9': outside the map's grid");
  bad("", "give exactly one of --voxel i,j,k, --pose N and --point x,y,z");
  bad("--pose 1 --voxel 0,0,0", "give exactly one of");
  const auto missing = runTool("lookup " + dir.file("none.gmap") + " --pose 0");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_TRUE(has(missing.err, dir.file("none.gmap") + ": No such file or directory")) << missing.err;
}

// The light commands run in the light executable itself: copied alone to a directory without
// graspmap-full, they still work, and a heavy command says what it cannot find.
TEST(Cli, LightCommandsRunWithoutTheFullExecutable) {
  TempDir dir;
  const std::string alone = dir.file("graspmap");
  std::filesystem::copy_file(GRASPMAP_BIN, alone);
  std::filesystem::permissions(alone, std::filesystem::perms::owner_exec, std::filesystem::perm_options::add);
  const std::string golden = sourceDir() + "/maps/cylinder_study_coarse.gmap";
  auto run = [&](const std::string& args) { return graspmap::test::runCommand(alone + " " + args); };
  for (const std::string& args : {"info " + golden, "lookup " + golden + " --pose 0", "diff " + golden + " " + golden,
                                  "export " + golden + " -q --voxels-csv " + dir.file("v.csv")}) {
    const auto r = run(args);
    EXPECT_EQ(r.exit_code, 0) << args << "\n" << r.err;
  }
  const auto heavy = run("object info " + sourceDir() + "/meshes/cylinder_study.obj");
  EXPECT_EQ(heavy.exit_code, 2);
  EXPECT_TRUE(
      has(heavy.err, "error: 'object' needs graspmap-full, which is not installed beside this graspmap (looked for " +
                         dir.file("graspmap-full") + ")"))
      << heavy.err;
  EXPECT_EQ(std::count(heavy.err.begin(), heavy.err.end(), '\n'), 1) << heavy.err;
}

// graspmap arm: FK of the issue's joint values, the IK of that pose maps back to it (FK again),
// and the refusals.
TEST(Cli, ArmQueryForwardThenInverseKinematicsRoundTrips) {
  const std::string urdf = sourceDir() + "/config/arms/kinova_gen3.urdf";
  const auto info = runTool("arm info " + urdf + " --json");
  ASSERT_EQ(info.exit_code, 0) << info.err;
  EXPECT_EQ(graspmap::test::jsonNumber(info.out, "dofs"), 7);
  const auto fk = runTool("arm query " + urdf + " --q 0,0.26,3.14,-2.27,0,0.96,1.57 --json");
  ASSERT_EQ(fk.exit_code, 0) << fk.err;
  const std::size_t at = fk.out.find("\"position\": [");
  ASSERT_NE(at, std::string::npos) << fk.out;
  double x = 0, y = 0, z = 0, qw = 0, qx = 0, qy = 0, qz = 0;
  ASSERT_EQ(std::sscanf(fk.out.c_str() + at, "\"position\": [%lf, %lf, %lf]", &x, &y, &z), 3);
  const std::size_t ot = fk.out.find("\"orientation\": [");
  ASSERT_EQ(std::sscanf(fk.out.c_str() + ot, "\"orientation\": [%lf, %lf, %lf, %lf]", &qw, &qx, &qy, &qz), 4);
  EXPECT_NEAR(x, 0.456, 1.5e-3);
  EXPECT_NEAR(y, 0.002, 1.5e-3);
  EXPECT_NEAR(z, 0.434, 1.5e-3);
  char pose[256];
  std::snprintf(pose, sizeof pose, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g", x, y, z, qw, qx, qy, qz);
  const auto ik = runTool("arm query " + urdf + " --pose " + pose + " --json");
  ASSERT_EQ(ik.exit_code, 0) << ik.err;
  EXPECT_TRUE(has(ik.out, "\"reachable\": true")) << ik.out;
  const std::size_t qt = ik.out.find("\"q\": [");
  std::string q = ik.out.substr(qt + 6, ik.out.find(']', qt) - qt - 6);
  q.erase(std::remove(q.begin(), q.end(), ' '), q.end());
  q.erase(std::remove(q.begin(), q.end(), '\n'), q.end());
  const auto back = runTool("arm query " + urdf + " --q " + q + " --json");
  ASSERT_EQ(back.exit_code, 0) << back.err;
  double bx = 0, by = 0, bz = 0;
  ASSERT_EQ(std::sscanf(back.out.c_str() + back.out.find("\"position\": ["), "\"position\": [%lf, %lf, %lf]", &bx, &by,
                        &bz),
            3);
  EXPECT_NEAR(bx, x, 1e-6);
  EXPECT_NEAR(by, y, 1e-6);
  EXPECT_NEAR(bz, z, 1e-6);
  const auto far = runTool("arm query " + urdf + " --pose 2,0,0.4,1,0,0,0 --restarts 3");
  EXPECT_EQ(far.exit_code, 1) << far.err;
  EXPECT_TRUE(has(far.out, "not reachable")) << far.out;
  TempDir dir;
  struct Case {
    std::string args, message;
  };
  const Case cases[] = {
      {"arm info " + dir.file("none.urdf"), dir.file("none.urdf") + ": No such file or directory"},
      {"arm info " + dir.write("bad.urdf", "<robot"), dir.file("bad.urdf") + ": not a valid URDF"},
      {"arm info " + urdf + " --flange nowhere", "no link 'nowhere' (flange_link)"},
      {"arm query " + urdf, "give exactly one of --pose (IK) and --q (FK)"},
      {"arm query " + urdf + " --q 0,0,0", "--q = '0,0,0': expected 7 joint values (rad)"},
      {"arm query " + urdf + " --pose 0.4,0,0.4,2,0,0,0", "the quaternion's norm is 2"},
      {"arm query " + urdf + " --pose 0.4,0,0.4,1,0,0,0 --restarts -1", "--restarts = -1: must be in [0, 10000]"},
      {"arm query " + urdf + " --q 0,0,0,0,0,0,x", "'x' is not a number"},
  };
  for (const auto& c : cases) {
    const auto r = runTool(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.err;
    EXPECT_TRUE(has(r.err, c.message)) << c.args << "\n" << r.err;
  }
}

// graspmap arm reach writes a map that arm info and arm query read, and the study takes it with a
// scene; the refusals name the option.
TEST(Cli, ArmReachMapFeedsInfoQueryAndTheStudy) {
  TempDir dir;
  const std::string urdf = sourceDir() + "/config/arms/kinova_gen3.urdf";
  const std::string reach = dir.file("gen3.reach");
  const auto built = runTool("arm reach " + urdf + " -o " + reach +
                             " --samples 20000 --resolution 0.2 --orientations 16 --checks 1 --json");
  ASSERT_EQ(built.exit_code, 0) << built.err;
  EXPECT_GT(graspmap::test::jsonNumber(built.out, "reached_cells"), 0);
  const auto info = runTool("arm info " + reach + " --json");
  ASSERT_EQ(info.exit_code, 0) << info.err;
  EXPECT_EQ(graspmap::test::jsonNumber(info.out, "orientation_bins"), 16);
  const auto q = runTool("arm query " + reach + " --pose 0.456,0.002,0.434,0,1,0,0 --json");
  ASSERT_EQ(q.exit_code, 0) << q.err;
  EXPECT_TRUE(has(q.out, "\"reach_map\": ")) << q.out;
  const std::string scene = sourceDir() + "/config/scenes/gen3_table.yaml";
  const std::string golden = sourceDir() + "/maps/cylinder_study_coarse.gmap";
  const auto study =
      runTool("study --map " + golden + " --participants 1 --repetitions 1 --arm " + reach + " --scene " + scene);
  ASSERT_EQ(study.exit_code, 0) << study.err;
  EXPECT_TRUE(has(study.out, "Arm cannot reach (trials)")) << study.out;
  struct Case {
    std::string args, message;
  };
  const Case cases[] = {
      {"arm reach " + urdf + " -o " + dir.file("x.reach") + " --resolution 0",
       "reach.resolution = 0: must be in [0.005, 1] m"},
      {"arm reach " + urdf + " -o " + dir.path().string(), dir.path().string()},
      {"arm reach " + reach + " -o " + dir.file("y.reach"), "give the arm's URDF, not a reachability map"},
      {"arm info " + dir.write("bad.reach", "GMREACH"), "truncated"},
      {"study --map " + golden + " --arm " + reach, "--arm and --scene go together"},
      {"study --map " + golden + " --no-reach-filter", "--no-reach-filter needs --arm and --scene"},
      {"study --map " + golden + " --arm " + urdf + " --scene " + scene, "give the arm's reachability map"},
      {"study --map " + golden + " --arm " + reach + " --scene " + dir.write("s.yaml", "object_in_base: 1\n"),
       "scene.object_in_base: must be a mapping"},
  };
  for (const auto& c : cases) {
    const auto r = runTool(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.err;
    EXPECT_TRUE(has(r.err, c.message)) << c.args << "\n" << r.err;
  }
  EXPECT_FALSE(std::filesystem::exists(dir.file("x.reach")));
}

// No command writes over one of its inputs, whatever the name it is given by: the same path, a
// symbolic link or a hard link (compared by device and inode). Nothing is written, exit 2.
TEST(Cli, NoCommandOverwritesOneOfItsInputs) {
  TempDir dir;
  const std::string map = dir.file("m.gmap");
  std::filesystem::copy_file(sourceDir() + "/maps/box_60mm_coarse.gmap", map);
  std::filesystem::create_symlink(map, dir.file("link.gmap"));
  std::filesystem::create_hard_link(map, dir.file("hard.gmap"));
  const std::string bytes = graspmap::readFile(map);
  for (const char* flag : {"--poses-csv", "--voxels-csv", "--ply", "--hdf5"}) {
    for (const std::string& out : {map, dir.file("link.gmap"), dir.file("hard.gmap")}) {
      const auto r = runTool("export " + map + " " + flag + " " + out);
      EXPECT_EQ(r.exit_code, 2) << flag << " " << out;
      EXPECT_EQ(r.err, "error: " + out + ": the same file as the input " + map + ": refusing to overwrite an input\n")
          << flag;
      EXPECT_TRUE(graspmap::readFile(map) == bytes) << flag << " " << out;
    }
  }
  // generate --object self.obj -o self.obj: refused before the work, the mesh untouched.
  const std::string obj = dir.file("self.obj");
  std::filesystem::copy_file(sourceDir() + "/meshes/box_60mm.obj", obj);
  const std::string mesh = graspmap::readFile(obj);
  const std::string hand = sourceDir() + "/config/hands/dlr_hit_ii.yaml";
  for (const std::string& out : {obj, hand}) {
    const auto g =
        runTool("generate --object " + obj + " --hand " + hand + " --sigma 0.03 --orientations 24 -q -o " + out);
    EXPECT_EQ(g.exit_code, 2) << out;
    EXPECT_TRUE(has(g.err, out + ": the same file as the input ")) << g.err;
  }
  EXPECT_TRUE(graspmap::readFile(obj) == mesh);
  EXPECT_FALSE(std::filesystem::exists(obj + ".ckpt"));
}

// A lock file that is a symbolic link is refused: the PID is not written into the link's target.
TEST(Cli, GenerateRefusesASymlinkedLock) {
  TempDir dir;
  const std::string victim = dir.write("victim.txt", "precious\n");
  const std::string out = dir.file("v.gmap");
  std::filesystem::create_symlink(victim, out + ".lock");
  const auto r = runTool("generate --object " + sourceDir() + "/meshes/box_60mm.obj --hand " + sourceDir() +
                         "/config/hands/dlr_hit_ii.yaml --sigma 0.03 --orientations 24 -q -o " + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err,
            "error: " + out + ".lock: the lock file is a symbolic link: refusing to write through it (remove it)\n");
  EXPECT_EQ(graspmap::readFile(victim), "precious\n");
  EXPECT_FALSE(std::filesystem::exists(out));
}

// A map whose surface sample lies far outside the object's box is refused by every command that
// loads it, naming the file, and study / replay leave no output directory behind.
TEST(Cli, AMapWithAFarSampleIsRefusedAndLeavesNoOutputDirectory) {
  TempDir dir;
  const graspmap::map::GraspMap m = graspmap::map::loadMap(sourceDir() + "/maps/cylinder_study.gmap");
  for (float x : {2.0f, 1e6f, 1e20f}) {
    // OBJECT: 136 bytes of fields, then 24 bytes per sample (x first).
    const std::string path = dir.file("far.gmap");
    graspmap::writeFileAtomic(path,
                              graspmap::test::gmap::patched<float>(m, graspmap::test::gmap::kObject, 136 + 7 * 24, x));
    const auto replay = runTool("replay --map " + path + " --script " + sourceDir() +
                                "/config/replay/side_approach.yaml -o " + dir.file("r"));
    EXPECT_EQ(replay.exit_code, 2) << x;
    EXPECT_TRUE(has(replay.err, "error: " + path + ": inconsistent map: object sample 7 point = (")) << replay.err;
    EXPECT_TRUE(has(replay.err, "lies outside the object's bbox")) << replay.err;
    EXPECT_FALSE(std::filesystem::exists(dir.file("r"))) << x;
    const auto study = runTool("study --map " + path + " --participants 1 --repetitions 1 -o " + dir.file("s"));
    EXPECT_EQ(study.exit_code, 2) << x;
    EXPECT_TRUE(has(study.err, path + ": inconsistent map: object sample 7")) << study.err;
    EXPECT_FALSE(std::filesystem::exists(dir.file("s"))) << x;
  }
}

// Names read from a map reach the terminal as text (control characters shown as \xNN) and JSON as
// UTF-8; an index beyond 64 bits is echoed as given, not clamped.
TEST(Cli, NamesFromAMapAreSafeOnTheTerminalAndInJson) {
  TempDir dir;
  graspmap::map::GraspMap m = graspmap::map::loadMap(sourceDir() + "/maps/box_60mm_coarse.gmap");
  m.hand.name = "evil\x1b]0;owned\x07hand";
  m.provenance.emplace_back("note", "caf\xE9 \x1b[2J");
  const std::string path = dir.file("names.gmap");
  graspmap::map::writeMap(m, path);
  const auto text = runTool("info " + path);
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_TRUE(has(text.out, "hand            evil\\x1b]0;owned\\x07hand, TCP")) << text.out;
  EXPECT_TRUE(has(text.out, "  note = caf\\xe9 \\x1b[2J\n")) << text.out;
  EXPECT_FALSE(has(text.out, "\x1b"));
  const auto json = runTool("info " + path + " --json");
  ASSERT_EQ(json.exit_code, 0) << json.err;
  EXPECT_TRUE(has(json.out, "\"note\": \"caf\xEF\xBF\xBD \\u001b[2J\"")) << json.out;
  const auto big = runTool("lookup " + path + " --pose 18446744073709551616");
  EXPECT_EQ(big.exit_code, 2);
  EXPECT_EQ(big.err, "error: --pose = 18446744073709551616: must be in [-9223372036854775808, 9223372036854775807]\n");
}

// Every entry's options are checked before the first map is started, and a name given twice or
// written with quotes (the manifest has no quoting) is refused: nothing is generated.
TEST(Cli, BatchRefusesBadEntriesBeforeTheFirstMap) {
  TempDir dir;
  std::filesystem::copy_file(sourceDir() + "/meshes/box_60mm.obj", dir.file("box.obj"));
  const std::string common = " --hand " + sourceDir() + "/config/hands/dlr_hit_ii.yaml --config " + sourceDir() +
                             "/config/generate.yaml -o " + dir.file("maps");
  struct Case {
    std::string manifest, message;
  };
  for (const Case& c :
       {Case{"box.obj --sigma 0.03 --orientations 24\nbox.obj --name b2 --colour red\n",
             ":2: unknown per-object option '--colour'"},
        Case{"box.obj --sigma 0.03 --orientations 24\nbox.obj --name b2 --mu -1\n", ":2: generate.mu = -1"},
        Case{"box.obj --name a --name b\n", ":1: option --name given twice"},
        Case{"box.obj --name ''\n", ":1: --name = '''': must be a file name without '/' or quotes"}}) {
    const std::string manifest = dir.write("m.txt", c.manifest);
    const auto r = runTool("batch --manifest " + manifest + common);
    EXPECT_EQ(r.exit_code, 2) << c.manifest;
    EXPECT_TRUE(has(r.err, "error: " + manifest + c.message)) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir.file("maps"))) << c.manifest;  // not even the directory
  }
}

// hand workspace writes DIR/<finger name>.bt: a finger name that is not one plain file name is
// refused before anything is computed or written (it used to write ../escape.bt beside DIR).
TEST(Cli, HandWorkspaceRefusesFingerNamesThatAreNotFileNames) {
  TempDir dir;
  const std::string yaml = graspmap::readFile(sourceDir() + "/config/hands/dlr_hit_ii.yaml");
  const std::string key = "  - name: thumb\n";
  ASSERT_NE(yaml.find(key), std::string::npos);
  struct Case {
    std::string yaml_name, message;
  };
  for (const Case& c : {Case{"\"../escape\"", "'../escape': must not hold '/'"},
                        Case{"\"a/b\"", "'a/b': must not hold '/'"}, Case{"\"a..b\"", "'a..b': must not hold '..'"},
                        Case{"\"x\\0y\"", "'x\\x00y': must not hold control characters"},
                        Case{"\"\\e]0;owned\\a\"", "'\\x1b]0;owned\\x07': must not hold control characters"},
                        Case{std::string("\"") + std::string(201, 'n') + "\"",
                             "'" + std::string(201, 'n') + "': must be at most 200 bytes long"}}) {
    std::string text = yaml;
    text.replace(text.find(key), key.size(), "  - name: " + c.yaml_name + "\n");
    const std::string hand = dir.write("h.yaml", text);
    const auto r = runTool("hand workspace " + hand + " --resolution 0.005 -o " + dir.file("ws"));
    EXPECT_EQ(r.exit_code, 2) << c.yaml_name;
    EXPECT_TRUE(has(
        r.err, "error: " + hand + ": fingers[0].name = " + c.message + " (hand workspace writes DIR/<finger name>.bt)"))
        << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(r.err.find('\x1b'), std::string::npos);
    EXPECT_FALSE(std::filesystem::exists(dir.file("ws"))) << c.yaml_name;
    EXPECT_FALSE(std::filesystem::exists(dir.file("escape.bt")));
  }
}

// Names read from hand, arm and map files reach the terminal with their control characters written
// as \xNN, in every command that prints them and in the error line.
TEST(Cli, NamesFromHandArmAndMapFilesAreSafeOnTheTerminal) {
  TempDir dir;
  std::string yaml = graspmap::readFile(sourceDir() + "/config/hands/dlr_hit_ii.yaml");
  yaml.replace(yaml.find("name: dlr_hit_ii"), 16, "name: \"evil\\e]0;owned\\ahand\"");
  yaml.replace(yaml.find("  - name: thumb\n"), 16, "  - name: \"th\\e[2Jumb\"\n");
  const auto info = runTool("hand info " + dir.write("h.yaml", yaml) + " --resolution 0.01");
  ASSERT_EQ(info.exit_code, 0) << info.err;
  EXPECT_TRUE(has(info.out, "hand            evil\\x1b]0;owned\\x07hand (")) << info.out;
  EXPECT_TRUE(has(info.out, "finger th\\x1b[2Jumb ")) << info.out;
  EXPECT_EQ(info.out.find('\x1b'), std::string::npos);
  // A refusal naming such a name: the error line is escaped too.
  std::string twice = graspmap::readFile(sourceDir() + "/config/hands/dlr_hit_ii.yaml");
  twice.replace(twice.find("  - name: thumb\n"), 16, "  - name: \"a\\eb\"\n");
  twice.replace(twice.find("  - name: index\n"), 16, "  - name: \"a\\eb\"\n");
  const auto dup = runTool("hand info " + dir.write("d.yaml", twice));
  EXPECT_EQ(dup.exit_code, 2);
  EXPECT_TRUE(has(dup.err, "duplicate finger name 'a\\x1bb'")) << dup.err;
  EXPECT_EQ(dup.err.find('\x1b'), std::string::npos);
  // arm info: a joint name with a C1 control (CSI, U+009B) is valid XML.
  std::string urdf = graspmap::readFile(sourceDir() + "/config/arms/kinova_gen3.urdf");
  for (std::size_t at = urdf.find("\"joint_2\""); at != std::string::npos; at = urdf.find("\"joint_2\"", at + 1))
    urdf.replace(at, 9, "\"joint\xc2\x9b_2\"");
  const auto arm = runTool("arm info " + dir.write("a.urdf", urdf));
  ASSERT_EQ(arm.exit_code, 0) << arm.err;
  EXPECT_TRUE(has(arm.out, "joint\\xc2\\x9b_2")) << arm.out;
  EXPECT_EQ(arm.out.find("\xc2\x9b"), std::string::npos);
  // lookup: the map's finger names.
  graspmap::map::GraspMap m = graspmap::map::loadMap(sourceDir() + "/maps/box_60mm_coarse.gmap");
  m.fingers[0] = "th\x1b[2Jumb";
  const std::string path = dir.file("names.gmap");
  graspmap::map::writeMap(m, path);
  const auto lookup = runTool("lookup " + path + " --pose 0");
  ASSERT_EQ(lookup.exit_code, 0) << lookup.err;
  EXPECT_TRUE(has(lookup.out, "th\\x1b[2Jumb contact")) << lookup.out;
  EXPECT_EQ(lookup.out.find('\x1b'), std::string::npos);
}

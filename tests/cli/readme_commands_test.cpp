// README's command table, run as written on the shipped maps (issue 30 item 9): every command the
// table names is run here (exit 0 and the documented output: a JSON document where it has --json,
// the files it writes) or skipped with its reason; a command added to the table without an entry
// here fails the test.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "graspmap/core/files.hpp"
#include "test_helpers.hpp"

using graspmap::test::runCommand;
using graspmap::test::runTool;
using graspmap::test::sourceDir;
using graspmap::test::TempDir;

namespace {

/// The commands README's table names: "graspmap X" (and "X Y" for the groups object, hand, grasp
/// and arm), from every `graspmap ...` span of the table's first column.
std::set<std::string> readmeCommands() {
  std::ifstream in(sourceDir() + "/README.md");
  std::set<std::string> out;
  const std::set<std::string> groups{"object", "hand", "grasp", "arm"};
  bool table = false;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("## What exists today", 0) == 0) table = true;
    if (!table) continue;
    if (line.rfind("| `graspmap ", 0) != 0) {
      if (!out.empty() && line.rfind("|", 0) != 0) break;  // the end of the table
      continue;
    }
    const std::string first = line.substr(0, line.find("` |") + 1);
    for (std::size_t at = first.find("`graspmap "); at != std::string::npos; at = first.find("`graspmap ", at + 1)) {
      std::istringstream words(first.substr(at + 10, first.find('`', at + 1) - at - 10));
      std::string a, b;
      words >> a >> b;
      out.insert(groups.count(a) ? a + " " + b : a);
    }
    if (line.find("`mpirun ") != std::string::npos) out.insert("mpirun");
  }
  return out;
}

/// One JSON document on stdout, by Python's strict parser; "" or the reason it is not.
std::string jsonProblem(const TempDir& dir, const std::string& text) {
  const std::string file = dir.write("out.json", text);
  const auto r = runCommand("/usr/bin/python3 -c 'import json,sys; json.load(open(sys.argv[1]))' " + file);
  return r.exit_code == 0 ? "" : "not one JSON document: " + r.err;
}

struct Shipped {
  std::string map, object, config;  ///< config: the generate options the map was made with
};

}  // namespace

TEST(ReadmeCommands, EveryCommandOfTheTableRunsOnTheShippedMaps) {
  TempDir dir;
  const std::string src = sourceDir(), hand = src + "/config/hands/dlr_hit_ii.yaml",
                    cfg = " --config " + src + "/config/generate.yaml";
  const std::vector<Shipped> maps{
      {src + "/maps/box_60mm_coarse.gmap", src + "/meshes/box_60mm.obj", cfg + " --sigma 0.03 --orientations 24"},
      {src + "/maps/cylinder_study_coarse.gmap", src + "/meshes/cylinder_study.obj",
       cfg + " --sigma 0.03 --orientations 24"},
      {src + "/maps/cylinder_study.gmap", src + "/meshes/cylinder_study.obj", cfg},
      {src + "/maps/025_mug.gmap", src + "/meshes/025_mug.ply", cfg}};
  std::set<std::string> ran;
  // Why a command of the table is not run here.
  const std::map<std::string, std::string> skipped{
      {"mpirun", "needs an MPI launcher; tests/cli/mpi_test.sh runs it"},
      {"batch", "needs a manifest of objects and generates a map per object (over 30 s); Cli.Batch* run it"},
  };
  const auto run = [&](const std::string& command, const std::string& args, bool json,
                       const std::vector<std::string>& files = {}) {
    ran.insert(command);
    const auto r = runTool(args);
    ASSERT_EQ(r.exit_code, 0) << args << "\n" << r.err;
    if (json) {
      EXPECT_EQ(jsonProblem(dir, r.out), "") << args;
    }
    for (const std::string& f : files)
      EXPECT_TRUE(std::filesystem::exists(f) && (std::filesystem::is_directory(f) || std::filesystem::file_size(f) > 0))
          << args << ": " << f;
  };
  // The map commands on every shipped map; pose and physics on the coarse ones (the default
  // maps' 1,643 orientations take 25 s to set up per call).
  for (std::size_t k = 0; k < maps.size(); ++k) {
    const Shipped& s = maps[k];
    const std::string d = dir.file(std::to_string(k) + "_map");
    std::filesystem::create_directories(d);
    run("info", "info " + s.map + " --json", true);
    run("info", "info " + s.map, false);
    run("lookup", "lookup " + s.map + " --pose 0 --json", true);
    run("lookup", "lookup " + s.map + " --voxel 1,1,1 --json --regions", true);
    run("lookup", "lookup " + s.map + " --point 0,0,0.05 --json", true);
    run("export",
        "export " + s.map + " --ply " + d + "/f.ply --color epsilon --poses-csv " + d + "/p.csv --voxels-csv " + d +
            "/v.csv --hdf5 " + d + "/m.h5",
        false, {d + "/f.ply", d + "/p.csv", d + "/v.csv", d + "/m.h5"});
    run("view", "view " + s.map + " -o " + d + "/view --object " + s.object + " --json", true,
        {d + "/view/index.html"});
    run("diff", "diff " + s.map + " " + s.map + " --json", true);
    if (k < 2) {
      run("pose", "pose --object " + s.object + " --hand " + hand + s.config + " --map " + s.map + " --pose 0 --json",
          true);
      run("physics",
          "physics " + s.map + " --object " + s.object + " --hand " + hand + " --pose 0 -o " + d + "/r.gphys --json",
          true, {d + "/r.gphys"});
      run("info", "info " + s.map + " --physics " + d + "/r.gphys --json", true);
    }
  }
  const std::string d = dir.file("top");
  std::filesystem::create_directories(d);
  for (const std::string shard : {"0", "1"})
    run("physics",
        "physics " + maps[0].map + " --object " + maps[0].object + " --hand " + hand + " --poses 0,1 --shard " + shard +
            "/2 -o " + d + "/p" + shard + ".gphys",
        false, {d + "/p" + shard + ".gphys"});
  run("physics-merge", "physics-merge " + d + "/p0.gphys " + d + "/p1.gphys -o " + d + "/merged.gphys", false,
      {d + "/merged.gphys"});
  run("object info", "object info " + src + "/meshes/box_60mm.obj --json", true);
  run("object primitive", "object primitive cylinder --radius 0.03 --height 0.1 --segments 48 -q -o " + d + "/c.obj",
      false, {d + "/c.obj"});
  run("hand info", "hand info " + hand + " --json", true);
  run("hand workspace", "hand workspace " + hand + " -o " + d + "/ws", false, {d + "/ws"});
  const std::string contacts =
      dir.write("c.csv", "x,y,z,nx,ny,nz\n0.03,0,0,1,0,0\n-0.03,0.01,0,-1,0,0\n-0.03,-0.01,0.01,-1,0,0\n");
  run("grasp quality", "grasp quality --contacts " + contacts + " --center 0,0,0 --torque-scale 0.05 --json", true);
  run("grasp icr", "grasp icr --object " + src + "/meshes/box_60mm.obj --contacts " + contacts + " --json", true);
  run("generate",
      "generate --object " + src + "/meshes/box_60mm.obj --hand " + hand + maps[0].config + " -q -o " + d +
          "/g.gmap --json",
      true, {d + "/g.gmap"});
  for (const std::string shard : {"0", "1"})
    run("generate",
        "generate --object " + src + "/meshes/box_60mm.obj --hand " + hand + maps[0].config + " -q --shard " + shard +
            "/2 -o " + d + "/s" + shard + ".gmap",
        false);
  run("merge", "merge " + d + "/s0.gmap " + d + "/s1.gmap -o " + d + "/merged.gmap", false, {d + "/merged.gmap"});
  run("diff", "diff " + d + "/g.gmap " + d + "/merged.gmap --json", true);
  const std::string arm = src + "/config/arms/kinova_gen3.urdf";
  run("arm info", "arm info " + arm + " --json", true);
  run("arm query", "arm query " + arm + " --q 0,0,0,0,0,0,0 --json", true);
  run("arm reach", "arm reach " + arm + " -o " + d + "/gen3.reach", false, {d + "/gen3.reach"});
  run("replay",
      "replay --map " + src + "/maps/cylinder_study.gmap --script " + src + "/config/replay/side_approach.yaml -o " +
          d + "/replay --json",
      true, {d + "/replay/trajectory.csv", d + "/replay/metrics.json"});
  run("study", "study --map " + src + "/maps/cylinder_study.gmap --participants 2 -o " + d + "/study --json", true);

  const std::set<std::string> table = readmeCommands();
  EXPECT_GE(table.size(), 20u);
  for (const std::string& c : table)
    EXPECT_TRUE(ran.count(c) || skipped.count(c)) << "README's command '" << c << "' is neither run nor skipped here";
  for (const std::string& c : ran) EXPECT_TRUE(table.count(c)) << "'" << c << "' is run here but not in README's table";
}

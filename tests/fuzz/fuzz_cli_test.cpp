// CLI-level fuzzing (docs/robustness.md): the graspmap binary on mutated objects and maps. Each
// run must exit 0 or 2 (never a signal, never past its 20 s timeout), say why on stderr when it
// exits 2, and leave the output files of an earlier run byte-identical when it refuses.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "fuzz_harness.hpp"
#include "fuzz_seeds.hpp"
#include "graspmap/core/files.hpp"
#include "test_helpers.hpp"

using namespace graspmap;
using graspmap::test::sourceDir;
using graspmap::test::TempDir;

namespace {

constexpr double kCliTimeout = 20.0;

struct ToolRun {
  int exit_code = -1;  ///< -1 when killed by a signal or the timeout
  int signal = 0;
  bool timed_out = false;
  std::string err;
  [[nodiscard]] std::string describe() const {
    if (timed_out) return "timed out after " + std::to_string(kCliTimeout) + " s (killed)";
    if (signal != 0) return "killed by signal " + std::to_string(signal) + " (" + strsignal(signal) + ")";
    return "exit " + std::to_string(exit_code) + ", stderr: " + err.substr(0, 400);
  }
};

/// Runs graspmap with `args` (no shell), stdout discarded, stderr captured, killed after the timeout.
ToolRun runGraspmap(const std::vector<std::string>& args, const std::string& err_path) {
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = graspmap::test::spawnTool(args, "/dev/null", err_path);
  ToolRun r;
  int status = 0;
  r.timed_out = !fuzz::waitWithTimeout(pid, kCliTimeout, t0);
  if (!r.timed_out) ::waitpid(pid, &status, 0);
  r.err = readFile(err_path);
  if (r.timed_out) return r;
  if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
  if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  return r;
}

/// Every regular file under `dir` (relative path -> bytes).
std::map<std::string, std::string> snapshot(const std::string& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir))
    if (e.is_regular_file()) out[std::filesystem::relative(e.path(), dir).string()] = readFile(e.path().string());
  return out;
}

/// One CLI campaign: `mutants` inputs from the seeds, written to `input` and run with `args`
/// (where "{in}" stands for the input). With `outputs`, that directory is filled with sentinel
/// files before each run and must be unchanged after a refusal.
struct CliCampaign {
  CliCampaign(std::string t, std::vector<std::string> s, std::string in, std::vector<std::string> a)
      : target(std::move(t)), seeds(std::move(s)), input_name(std::move(in)), args(std::move(a)) {}
  std::string target;
  std::vector<std::string> seeds;
  std::string input_name;
  std::vector<std::string> args;
  std::string outputs;  ///< sub-directory name of pre-existing outputs ("" for none)
  std::vector<std::string> output_files;
  std::size_t cases = 15;
  std::uint64_t seed = 1;
  bool map_mutator = false;
};

void runCli(const CliCampaign& c) {
  TempDir tmp;
  const std::string in = tmp.file(c.input_name), err = tmp.file("stderr");
  const std::string out_dir = c.outputs.empty() ? std::string() : tmp.file(c.outputs);
  auto expand = [&](std::vector<std::string> a) {
    for (auto& w : a) {
      if (w == "{in}") w = in;
      if (w.rfind("{out}", 0) == 0) w = out_dir + w.substr(5);
    }
    return a;
  };
  auto prepareOutputs = [&] {
    if (out_dir.empty()) return;
    std::filesystem::remove_all(out_dir);
    std::filesystem::create_directories(out_dir);
    for (const auto& f : c.output_files) std::ofstream(out_dir + "/" + f) << "previous output of " << f << "\n";
  };
  const std::uint64_t seed = fuzz::envNumber("GRASPMAP_FUZZ_SEED", c.seed);
  const std::uint64_t cases = fuzz::envNumber("GRASPMAP_FUZZ_CLI_CASES", c.cases);
  const fuzz::Mutator generic;
  std::size_t accepted = 0, refused = 0, failed = 0;
  const auto t0 = std::chrono::steady_clock::now();
  // Each seed is accepted (exit 0): the mutants start from inputs the tool takes.
  for (std::size_t s = 0; s < c.seeds.size(); ++s) {
    prepareOutputs();
    std::ofstream(in, std::ios::binary | std::ios::trunc) << c.seeds[s];
    const ToolRun r = runGraspmap(expand(c.args), err);
    EXPECT_EQ(r.exit_code, 0) << c.target << ": seed " << s << ": " << r.describe();
  }
  for (std::uint64_t i = 0; i < cases; ++i) {
    const std::string& base = c.seeds[static_cast<std::size_t>(i % c.seeds.size())];
    const fuzz::Mutant m = c.map_mutator ? fuzz::mapfile::mutateMap(base, seed, i) : generic.mutate(base, seed, i);
    prepareOutputs();
    const auto before = out_dir.empty() ? std::map<std::string, std::string>{} : snapshot(out_dir);
    std::ofstream(in, std::ios::binary | std::ios::trunc) << m.bytes;
    const ToolRun r = runGraspmap(expand(c.args), err);
    std::string problem;
    if (r.timed_out || r.signal != 0 || (r.exit_code != 0 && r.exit_code != 2)) {
      problem = r.describe();
    } else if (r.exit_code == 2 && r.err.find_first_not_of(" \t\r\n") == std::string::npos) {
      problem = "exit 2 with an empty stderr";
    } else if (r.exit_code == 2 && !out_dir.empty() && snapshot(out_dir) != before) {
      problem = "refused (" + r.err.substr(0, 200) + ") but changed the previous outputs in " + c.outputs;
    }
    if (problem.empty()) {
      (r.exit_code == 0 ? accepted : refused) += 1;
      continue;
    }
    ++failed;
    const std::string path = fuzz::saveFailure("cli_" + c.target, seed, i, m.bytes);
    ADD_FAILURE() << "cli " << c.target << " seed " << seed << " mutant " << i << " (" << m.how << "): " << problem
                  << "\n  input saved to " << path;
  }
  std::printf("[fuzz] cli %-18s seed %llu: %llu cases, %zu accepted, %zu refused, %zu failed; %.2f s\n",
              c.target.c_str(), static_cast<unsigned long long>(seed), static_cast<unsigned long long>(cases), accepted,
              refused, failed, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
}

}  // namespace

TEST(FuzzCli, ObjectInfoObj) {
  runCli({"object_info_obj", {readFile(sourceDir() + "/meshes/box_60mm.obj")}, "m.obj", {"object", "info", "{in}"}});
}

TEST(FuzzCli, ObjectInfoPlyOffStlPcd) {
  // The unit cube at 6 cm (--scale): PLY, OFF and STL in one campaign each.
  const std::vector<std::string> scaled{"object", "info", "--scale", "0.06", "{in}"};
  CliCampaign ply{"object_info_ply", {fuzz::cubePlyBinary(false), fuzz::cubePlyAscii()}, "m.ply", scaled};
  ply.cases = 6;
  ply.seed = 2;
  runCli(ply);
  CliCampaign off{"object_info_off", {fuzz::cubeOff()}, "m.off", scaled};
  off.cases = 6;
  off.seed = 3;
  runCli(off);
  CliCampaign stl{"object_info_stl", {fuzz::cubeStlBinary(), fuzz::cubeStlAscii()}, "m.stl", scaled};
  stl.cases = 6;
  stl.seed = 4;
  runCli(stl);
  // A point cloud (24 points on a 3 cm sphere) through PCL: ASCII and binary PCD.
  CliCampaign pcd{
      "object_info_pcd", {fuzz::cloudPcdAscii(true), fuzz::cloudPcdBinary()}, "c.pcd", {"object", "info", "{in}"}};
  pcd.cases = 6;
  pcd.seed = 8;
  runCli(pcd);
}

TEST(FuzzCli, Info) {
  CliCampaign c{"info", {readFile(sourceDir() + "/maps/box_60mm_coarse.gmap")}, "m.gmap", {"info", "{in}"}};
  c.seed = 5;
  c.map_mutator = true;
  runCli(c);
}

TEST(FuzzCli, ExportKeepsPreviousOutputs) {
  CliCampaign c{"export",
                {readFile(sourceDir() + "/maps/box_60mm_coarse.gmap")},
                "m.gmap",
                {"export", "{in}", "--poses-csv", "{out}/poses.csv", "--voxels-csv", "{out}/voxels.csv", "--ply",
                 "{out}/valid.ply"}};
  c.outputs = "out";
  c.output_files = {"poses.csv", "voxels.csv", "valid.ply"};
  c.seed = 6;
  c.map_mutator = true;
  runCli(c);
}

TEST(FuzzCli, ReplayKeepsPreviousOutputs) {
  CliCampaign c{
      "replay",
      {readFile(sourceDir() + "/maps/cylinder_study_coarse.gmap")},
      "m.gmap",
      {"replay", "--map", "{in}", "--script", sourceDir() + "/config/replay/side_approach.yaml", "-o", "{out}"}};
  c.outputs = "out";
  c.output_files = {"trajectory.csv", "metrics.json", "trajectory.svg"};
  c.seed = 7;
  c.map_mutator = true;
  runCli(c);
}

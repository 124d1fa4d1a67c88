// Writes the seed corpora of the libFuzzer targets: DIR/<target>/<n> from the seeds of the CTest
// harness (tests/fuzz/fuzz_seeds.hpp) and the shipped configuration and map files.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "../fuzz_seeds.hpp"
#include "graspmap/core/files.hpp"

using namespace graspmap;

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s DIR\n", argv[0]);
    return 2;
  }
  const std::string src = GRASPMAP_SOURCE_DIR;
  auto shipped = [&](const std::string& rel) { return readFile(src + "/" + rel); };
  const std::map<std::string, std::vector<std::string>> seeds{
      {"ply",
       {fuzz::cubePlyAscii(), fuzz::cubePlyBinary(false), fuzz::cubePlyBinary(true), fuzz::cubePlyBinary(false, true)}},
      {"off", {fuzz::cubeOff(false), fuzz::cubeOff(true)}},
      {"obj", {fuzz::cubeObj(false), fuzz::cubeObj(true), shipped("meshes/box_60mm.obj")}},
      {"stl", {fuzz::cubeStlAscii(), fuzz::cubeStlBinary()}},
      {"pcd",
       {fuzz::cloudPcdAscii(false), fuzz::cloudPcdAscii(true), fuzz::cloudPcdBinary(), fuzz::cloudPcdCompressed()}},
      {"ply_cloud", {fuzz::cloudPly(false), fuzz::cloudPly(true)}},
      {"map", {shipped("maps/box_60mm_coarse.gmap"), shipped("maps/cylinder_study_coarse.gmap")}},
      {"hand_yaml", {shipped("config/hands/dlr_hit_ii.yaml")}},
      {"generate_config", {shipped("config/generate.yaml")}},
      {"batch_manifest", {fuzz::batchManifest()}},
      {"replay_script",
       {shipped("config/replay/side_approach.yaml"), shipped("config/replay/operator_distorted.yaml")}},
      {"contacts_csv", {fuzz::contactsCsv()}}};
  for (const auto& [target, inputs] : seeds) {
    const std::filesystem::path dir = std::filesystem::path(argv[1]) / target;
    std::filesystem::create_directories(dir);
    for (std::size_t i = 0; i < inputs.size(); ++i)
      std::ofstream(dir / ("seed" + std::to_string(i)), std::ios::binary) << inputs[i];
    std::printf("%s: %zu seeds in %s\n", target.c_str(), inputs.size(), dir.string().c_str());
  }
  return 0;
}

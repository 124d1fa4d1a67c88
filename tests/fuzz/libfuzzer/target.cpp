// One libFuzzer target of docs/robustness.md, chosen at build time by GRASPMAP_FUZZ_TARGET (the
// same entry points as the CTest harness). An input is accepted, or refused with InputError and a
// non-empty message; anything else (a crash, a sanitizer report, another exception escaping,
// which terminates) is reported by libFuzzer with the input.
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "graspmap/core/error.hpp"
#include "graspmap/generate/batch_manifest.hpp"
#include "graspmap/generate/config.hpp"
#include "graspmap/grasp/quality.hpp"
#include "graspmap/grasp/wrench.hpp"
#include "graspmap/io/contacts_csv.hpp"
#include "graspmap/io/hand_yaml.hpp"
#include "graspmap/io/object_io.hpp"
#include "graspmap/io/replay_io.hpp"
#include "graspmap/map/map_file.hpp"

#ifndef GRASPMAP_FUZZ_TARGET
#error "GRASPMAP_FUZZ_TARGET must name the target (tests/fuzz/libfuzzer/CMakeLists.txt)"
#endif

using namespace graspmap;

namespace {

/// readCloud reads files: the input goes to a file of this process (one per worker).
std::string inputFile(const char* ext) {
  static const std::string path =
      (std::filesystem::temp_directory_path() / ("graspmap-libfuzzer-" + std::to_string(::getpid()) + "." + ext))
          .string();
  return path;
}

std::string writeInput(const std::string& bytes, const char* ext) {
  const std::string path = inputFile(ext);
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
  return path;
}

void run(std::string_view target, const std::string& bytes) {
  if (target == "ply" || target == "off" || target == "obj" || target == "stl") {
    const std::string format(target);
    (void)io::parseMesh(bytes, format, "fuzz." + format);
  } else if (target == "pcd") {
    (void)io::readCloud(writeInput(bytes, "pcd"));
  } else if (target == "ply_cloud") {
    (void)io::readCloud(writeInput(bytes, "ply"));
  } else if (target == "map") {
    (void)map::parseMap(bytes, "fuzz.gmap");
  } else if (target == "hand_yaml") {
    (void)io::parseHandYaml(bytes, "fuzz_hand.yaml");
  } else if (target == "generate_config") {
    generate::GenerateConfig config;
    generate::parseGenerateConfig(bytes, "fuzz_generate.yaml", config);
  } else if (target == "batch_manifest") {
    (void)generate::parseBatchManifest(bytes, "/data");
  } else if (target == "replay_script") {
    (void)io::parseReplayScript(bytes, "fuzz_replay.yaml");
  } else if (target == "contacts_csv") {
    const auto contacts = io::parseContactsCsv(bytes, "fuzz.csv");
    const grasp::WrenchSet W = grasp::primitiveWrenches(contacts, grasp::ContactModel{}, Eigen::Vector3d::Zero(), 0.03);
    (void)grasp::epsilon(W, grasp::QualityMethod::Fast);
  } else {
    std::abort();  // an unknown target name: a build error in spirit
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  try {
    run(GRASPMAP_FUZZ_TARGET, bytes);
  } catch (const InputError& e) {
    if (*e.what() == '\0') std::abort();  // a refusal must say why
  }
  return 0;
}

// The regression corpus (tests/data/fuzz/, README.md there): inputs that crashed, hung or were
// accepted by earlier versions. Each is run through the reader its name selects, in a child
// process, and must be refused with an InputError whose message names the file.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "fuzz_harness.hpp"
#include "graspmap/core/files.hpp"
#include "graspmap/generate/batch_manifest.hpp"
#include "graspmap/generate/config.hpp"
#include "graspmap/grasp/quality.hpp"
#include "graspmap/grasp/wrench.hpp"
#include "graspmap/io/contacts_csv.hpp"
#include "graspmap/io/hand_yaml.hpp"
#include "graspmap/io/object_io.hpp"
#include "graspmap/io/replay_io.hpp"
#include "graspmap/map/map_file.hpp"
#include "map_fixtures.hpp"
#include "test_helpers.hpp"

using namespace graspmap;
using graspmap::test::sourceDir;
using graspmap::test::TempDir;

namespace {

bool startsWith(const std::string& s, const std::string& p) {
  return s.rfind(p, 0) == 0;
}

/// The reader a corpus file goes through, chosen by its extension and (for YAML) its name prefix.
std::function<void()> targetFor(const std::string& path) {
  const std::string name = std::filesystem::path(path).filename().string();
  const std::string ext = extension(path);
  if (ext == "ply" || ext == "off" || ext == "obj" || ext == "stl" || ext == "pcd")
    return [path] { (void)io::loadObject(path, object::ObjectOptions{}); };
  if (ext == "gmap") return [path] { (void)map::loadMap(path); };
  if (ext == "csv")
    return [path] {
      const auto contacts = io::readContactsCsv(path);
      const grasp::WrenchSet W =
          grasp::primitiveWrenches(contacts, grasp::ContactModel{}, Eigen::Vector3d::Zero(), 0.03);
      (void)grasp::epsilon(W, grasp::QualityMethod::Fast);
    };
  if (ext == "yaml" && startsWith(name, "generate_"))
    return [path] {
      generate::GenerateConfig config;
      generate::parseGenerateConfig(readFile(path), path, config);
    };
  if (ext == "txt" && startsWith(name, "manifest_"))
    return [path] {
      generate::BatchManifestContext context;
      context.source = path;
      (void)generate::parseBatchManifest(readFile(path), std::filesystem::path(path).parent_path().string(), context);
    };
  if (ext == "yaml" && startsWith(name, "hand_")) return [path] { (void)io::loadHandYaml(path); };
  if (ext == "yaml" && startsWith(name, "replay_"))
    return [path] { (void)io::parseReplayScript(readFile(path), path); };
  return nullptr;
}

/// Refused in a child within 20 s; the message contains `expected` (by default the file's name).
void expectCleanRefusal(const std::string& path, std::string expected = "") {
  const auto run = targetFor(path);
  ASSERT_TRUE(run) << path << ": no target for this file name (tests/data/fuzz/README.md)";
  const fuzz::CaseResult r = fuzz::runInChild(run, 20.0);
  EXPECT_EQ(r.exit_code, fuzz::kRefused) << path << ": " << r.describe() << " (" << r.seconds << " s)";
  if (expected.empty()) expected = std::filesystem::path(path).filename().string();
  if (r.exit_code == fuzz::kRefused) {
    EXPECT_NE(r.message.find(expected), std::string::npos)
        << path << ": message without '" << expected << "': " << r.message;
  }
}

}  // namespace

TEST(FuzzCorpus, EveryStoredInputIsRefusedCleanly) {
  const std::string dir = sourceDir() + "/tests/data/fuzz";
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.is_regular_file() && e.path().filename() != "README.md") files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  ASSERT_GE(files.size(), 9u);
  const std::string readme = readFile(dir + "/README.md");
  for (const auto& f : files) {
    SCOPED_TRACE(f);
    const std::string name = std::filesystem::path(f).filename().string();
    EXPECT_LE(std::filesystem::file_size(f), 50u * 1024) << "corpus files stay small";
    EXPECT_NE(readme.find("`" + name + "`"), std::string::npos) << name << " has no line in README.md";
    expectCleanRefusal(f);
  }
}

/// Generated rather than stored: a map whose section-table offset is 2^64 - 64, the header
/// checksum recomputed (so only the range check can refuse it).
TEST(FuzzCorpus, MapTableOffsetNear2To64) {
  TempDir tmp;
  std::string b = map::serializeMap(test::makeTestMap(3));
  test::gmap::writeAt<std::uint64_t>(b, 32, ~std::uint64_t{0} - 63);
  test::gmap::writeAt<std::uint64_t>(b, 48, test::gmap::xxh3(b.substr(0, 48)));
  expectCleanRefusal(tmp.write("map_table_offset_near_2_64.gmap", b));
  // The same for a section offset near 2^64, table and header checksums recomputed.
  b = map::serializeMap(test::makeTestMap(3));
  test::gmap::writeAt<std::uint64_t>(b, test::gmap::kTable + 8, ~std::uint64_t{0} - 63);
  test::gmap::writeAt<std::uint64_t>(
      b, 40, test::gmap::xxh3(b.substr(test::gmap::kTable, test::gmap::sectionCount(b) * test::gmap::kEntry)));
  test::gmap::writeAt<std::uint64_t>(b, 48, test::gmap::xxh3(b.substr(0, 48)));
  expectCleanRefusal(tmp.write("map_section_offset_near_2_64.gmap", b));
}

/// Generated rather than stored (half a megabyte): 10,000 contacts, 80,000 primitive wrenches,
/// which once hung in qhull; refused by the quality step's wrench cap.
TEST(FuzzCorpus, TenThousandContactsAreRefusedByTheQualityStepNotTheReader) {
  TempDir tmp;
  std::string csv = "x,y,z,nx,ny,nz\n";
  SplitMix64 rng(10000);
  for (int i = 0; i < 10000; ++i) {
    const Eigen::Vector3d n = Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()).normalized();
    const Eigen::Vector3d p = 0.03 * n;
    char line[200];
    std::snprintf(line, sizeof line, "%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", p.x(), p.y(), p.z(), n.x(), n.y(), n.z());
    csv += line;
  }
  // The file itself is valid: the quality step refuses it, and that step knows no file name.
  expectCleanRefusal(tmp.write("contacts_10000.csv", csv), "80000 primitive wrenches");
}

/// Generated rather than stored (100 KB): YAML nested 100,000 levels deep, for the hand, generate
/// and replay parsers (yaml-cpp recurses per level; its depth guard must refuse it, not the stack).
TEST(FuzzCorpus, DeeplyNestedYamlIsRefusedWithoutAStackOverflow) {
  TempDir tmp;
  const std::string deep(100000, '[');
  expectCleanRefusal(tmp.write("hand_nested_100000.yaml", deep));
  expectCleanRefusal(tmp.write("generate_nested_100000.yaml", "seed: " + deep));
  expectCleanRefusal(tmp.write("replay_nested_100000.yaml", "commands: " + std::string(100000, '{')));
}

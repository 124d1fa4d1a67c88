#include "graspmap/map/mapped_map.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <stdexcept>
#include <string>

#include "graspmap/core/error.hpp"
#include "graspmap/map/map_file.hpp"
#include "map_fixtures.hpp"
#include "test_helpers.hpp"

using namespace graspmap::map;
using graspmap::InputError;
using graspmap::test::makeTestMapWithRegions;
using namespace graspmap::test::gmap;

namespace {

/// loadMap's outcome: "" when it reads the file, else its message.
std::string loadError(const std::string& path) {
  try {
    (void)loadMap(path);
    return "";
  } catch (const InputError& e) {
    return e.what();
  }
}

std::string mappedError(const std::string& path) {
  try {
    const MappedMap m(path);
    return "";
  } catch (const InputError& e) {
    return e.what();
  }
}

/// The mapped map against loadMap's, record by record (region points included: PoseRecord's ==
/// leaves them out).
void expectSameMap(const std::string& path) {
  const GraspMap full = loadMap(path);
  const MappedMap mapped(path);
  GraspMap header = full;
  header.poses.clear();
  EXPECT_TRUE(mapped.map() == header) << path;
  EXPECT_TRUE(mapped.map().poses.empty());
  ASSERT_EQ(mapped.poseCount(), full.poses.size()) << path;
  PoseRecord r;
  for (std::size_t i = 0; i < full.poses.size(); ++i) {
    mapped.readPose(i, r);
    ASSERT_TRUE(r == full.poses[i]) << path << " pose " << i;
    ASSERT_EQ(r.region, full.poses[i].region) << path << " pose " << i;
    mapped.readPose(i, r, false);
    ASSERT_TRUE(r == full.poses[i]) << path << " pose " << i;
    ASSERT_TRUE(r.region.empty());
  }
  EXPECT_THROW((void)mapped.pose(full.poses.size()), std::out_of_range);
}

}  // namespace

TEST(MappedMap, ReadsWhatLoadMapReads) {
  graspmap::test::TempDir dir;
  writeMap(makeTestMapWithRegions(3), dir.file("r.gmap"));
  expectSameMap(dir.file("r.gmap"));
  writeMap(graspmap::test::makeTestMap(4), dir.file("p.gmap"));  // no region surface
  expectSameMap(dir.file("p.gmap"));
  expectSameMap(graspmap::test::sourceDir() + "/maps/cylinder_study.gmap");
}

// Every flipped byte, a truncation and content that the checksums pass but the checks refuse:
// MappedMap refuses each with loadMap's message.
TEST(MappedMap, RefusesWhatLoadMapRefusesWithItsMessage) {
  graspmap::test::TempDir dir;
  const GraspMap m = makeTestMapWithRegions(5);
  const std::string bytes = serializeMap(m), path = dir.file("bad.gmap");
  const auto same = [&](const std::string& b, const std::string& expect) {
    std::ofstream(path, std::ios::binary | std::ios::trunc) << b;  // no fsync: hundreds of cases
    const std::string loaded = loadError(path);
    EXPECT_NE(loaded.find(expect), std::string::npos) << loaded;
    EXPECT_EQ(mappedError(path), loaded);
  };
  for (std::size_t pos = 0; pos < bytes.size(); pos += 13) {  // every 13th: each region of the file, in seconds
    std::string bad = bytes;
    bad[pos] = static_cast<char>(bad[pos] ^ 0x10);
    same(bad, "bad.gmap: ");
  }
  same(bytes.substr(0, bytes.size() - 64), "truncated");
  // A region point out of order in the last pose, the file rehashed: only the content checks see it.
  {
    std::string bad = bytes;
    const std::size_t end =
        sectionOffset(bad, kRegions) + readAt<std::uint64_t>(bad, kTable + sectionEntry(bad, kRegions) * kEntry + 16);
    const PoseRecord& last = m.poses.back();
    ASSERT_GE(last.ricr_samples.back(), 2u);
    const std::uint32_t a = readAt<std::uint32_t>(bad, end - 8), b = readAt<std::uint32_t>(bad, end - 4);
    writeAt<std::uint32_t>(bad, end - 8, b);
    writeAt<std::uint32_t>(bad, end - 4, a);
    rehash(bad);
    same(bad, "are not ascending");
  }
  same(patched(m, kPoses, 28, -1.0f), "epsilon = -1");  // pose 0's epsilon
}

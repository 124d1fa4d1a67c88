#include "graspmap/map/map_file.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <limits>

#include <sys/stat.h>

#include "graspmap/core/error.hpp"
#include "map_fixtures.hpp"
#include "test_helpers.hpp"

using namespace graspmap::map;
using graspmap::InputError;
using graspmap::test::makeTestMap;
using graspmap::test::makeTestMapWithRegions;
using namespace graspmap::test::gmap;

extern "C" std::uint64_t XXH3_64bits(const void*, std::size_t);

namespace {

std::uint64_t XXH3_64bits_helper(const void* p, std::size_t n) { return XXH3_64bits(p, n); }

constexpr float kNan = std::numeric_limits<float>::quiet_NaN();

std::size_t firstVoxel(const GraspMap& m, bool valid) {
  for (std::size_t v = 0; v < m.dims.size(); ++v)
    if ((m.voxel_count[v] > 0) == valid) return v;
  ADD_FAILURE() << "no " << (valid ? "valid" : "empty") << " voxel";
  return 0;
}

/// A voxel other than `except` for which `pred` holds.
std::size_t otherVoxel(const GraspMap& m, std::size_t except, const std::function<bool(std::size_t)>& pred) {
  for (std::size_t v = 0; v < m.dims.size(); ++v)
    if (v != except && pred(v)) return v;
  ADD_FAILURE() << "no such voxel";
  return 0;
}

}  // namespace

TEST(MapFile, RoundTripEveryField) {
  graspmap::test::TempDir dir;
  const GraspMap m = makeTestMap(1);
  ASSERT_GT(m.poses.size(), 10u);
  writeMap(m, dir.file("m.gmap"));
  const GraspMap back = loadMap(dir.file("m.gmap"));
  EXPECT_TRUE(back == m);
  EXPECT_EQ(back.poses.size(), m.poses.size());
  EXPECT_EQ(back.provenance, m.provenance);
  EXPECT_TRUE(parseMap(serializeMap(m), "mem") == m);
}

TEST(MapFile, DeterministicBytesAndAlignment) {
  const std::string a = serializeMap(makeTestMap(2)), b = serializeMap(makeTestMap(2));
  EXPECT_EQ(a, b);
  EXPECT_EQ(a.size() % 64, 0u);
  EXPECT_EQ(a.substr(0, 8), "GRASPMAP");
}

TEST(MapFile, TruncatedFilesAreRefused) {
  const std::string bytes = serializeMap(makeTestMap(3));
  for (std::size_t len : {std::size_t{0}, std::size_t{10}, std::size_t{63}, std::size_t{64}, bytes.size() / 2, bytes.size() - 1}) {
    EXPECT_THROW_MSG((void)parseMap(bytes.substr(0, len), "t.gmap"), InputError, "t.gmap: truncated");
  }
}

TEST(MapFile, EveryFlippedByteIsDetected) {
  const std::string bytes = serializeMap(makeTestMap(4));
  // Flip one bit of every byte in turn: header, table, sections and zero padding are all covered.
  for (std::size_t pos = 0; pos < bytes.size(); ++pos) {
    std::string bad = bytes;
    bad[pos] = static_cast<char>(bad[pos] ^ 0x10);
    try {
      (void)parseMap(bad, "f.gmap");
      ADD_FAILURE() << "undetected flip at byte " << pos;
    } catch (const InputError& e) {
      const std::string msg = e.what();
      EXPECT_TRUE(msg.find("corrupted") != std::string::npos || msg.find("bad magic") != std::string::npos ||
                  msg.find("truncated") != std::string::npos)
          << msg;
    }
  }
}

TEST(MapFile, ChecksumMismatchNamesTheSection) {
  std::string bytes = serializeMap(makeTestMap(5));
  bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 1);
  try {
    (void)parseMap(bytes, "s.gmap");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("checksum mismatch in section"), std::string::npos) << e.what();
  }
}

TEST(MapFile, WrongMagicAndNewerVersion) {
  std::string bytes = serializeMap(makeTestMap(6));
  std::string magic = bytes;
  magic[0] = 'X';
  EXPECT_THROW_MSG((void)parseMap(magic, "m.gmap"), InputError, "not a graspmap file (bad magic)");
  // A newer version with a valid header checksum.
  std::string newer = bytes;
  const std::uint32_t v = 7;
  std::memcpy(newer.data() + 8, &v, 4);
  const std::uint64_t h = XXH3_64bits_helper(newer.data(), 48);
  std::memcpy(newer.data() + 48, &h, 8);
  EXPECT_THROW_MSG((void)parseMap(newer, "v.gmap"), InputError, "format version 7 is newer than this tool's 3");
  // A version-1 file (before the whole-hand check and the stored contacts) asks for regeneration.
  std::string older = bytes;
  const std::uint32_t v1 = 1;
  std::memcpy(older.data() + 8, &v1, 4);
  const std::uint64_t h1 = XXH3_64bits_helper(older.data(), 48);
  std::memcpy(older.data() + 48, &h1, 8);
  EXPECT_THROW_MSG((void)parseMap(older, "o.gmap"), InputError, "format version 1 is older than this tool's 3");
  EXPECT_THROW_MSG((void)parseMap(older, "o.gmap"), InputError, "regenerate the map");
  // A version-2 file (regions on the coarse samples, no region points) asks for regeneration too.
  std::string v2 = bytes;
  const std::uint32_t two = 2;
  std::memcpy(v2.data() + 8, &two, 4);
  const std::uint64_t h2 = XXH3_64bits_helper(v2.data(), 48);
  std::memcpy(v2.data() + 48, &h2, 8);
  EXPECT_THROW_MSG((void)parseMap(v2, "o.gmap"), InputError, "format version 2 is older than this tool's 3");
  EXPECT_THROW_MSG((void)parseMap(v2, "o.gmap"), InputError, "no region points): regenerate the map");
}

// Format 3's region surface and region points: a round trip keeps them, and each impossible one is
// refused naming the pose, the finger and the rule.
TEST(MapFile, RegionPointsRoundTripAndImpossibleOnesAreRefused) {
  const GraspMap m = makeTestMapWithRegions(21);
  ASSERT_FALSE(m.poses.empty());
  EXPECT_TRUE(parseMap(serializeMap(m), "mem") == m);
  EXPECT_EQ(parseMap(serializeMap(m), "mem").poses[0].region, m.poses[0].region);
  const auto refused = [&](GraspMap bad, const std::string& what) {
    EXPECT_THROW_MSG((void)serializeMap(bad), InputError, what);
  };
  {
    GraspMap b = m;
    b.poses[0].region[0] = 6;  // beyond the six region samples
    refused(b, "is not one of the 6 region samples");
  }
  {
    GraspMap b = m;
    b.poses[0].region.pop_back();
    refused(b, "ricr_samples sum to");
  }
  {
    GraspMap b = m;
    for (auto& p : b.poses) {  // regions of their contacts alone, on a map without a region surface
      p.region = p.contacts;
      p.ricr_samples.assign(3, 1);
    }
    b.object.region_points.clear();
    b.object.region_normals.clear();
    refused(b, "stores region points, but the map has no region surface");
  }
  {
    GraspMap b = m;
    b.object.region_points[1].x() += 0.001f;  // the prefix must be the object samples
    refused(b, "object region sample 1 is not object sample 1");
  }
  {
    GraspMap b = m;
    b.object.region_points.resize(1);
    b.object.region_normals.resize(1);
    refused(b, "fewer than the 2 object samples");
  }
  {
    GraspMap b = m;
    b.object.region_points[3].z() = 1.0f;
    refused(b, "object region sample 3 point = (0.0399999991, 0.00200000009, 1) lies outside the object's bbox");
  }
  {
    GraspMap b = m;
    auto& p = b.poses[0];
    // The thumb's region without its contact: replace it by a dense sample not in the region.
    std::vector<std::uint32_t> thumb(p.region.begin(), p.region.begin() + p.ricr_samples[0]);
    std::uint32_t other = 2;
    while (std::find(thumb.begin(), thumb.end(), other) != thumb.end()) ++other;
    ASSERT_LT(other, 6u);
    for (std::uint32_t k = 0; k < p.ricr_samples[0]; ++k)
      if (p.region[k] == p.contacts[0]) p.region[k] = other;
    std::sort(p.region.begin(), p.region.begin() + p.ricr_samples[0]);
    refused(b, "the region of thumb does not hold its contact sample");
  }
  {
    GraspMap b = m;
    auto& p = b.poses[0];
    std::size_t f = 0;
    while (f < 3 && p.ricr_samples[f] < 2) ++f;
    ASSERT_LT(f, 3u);
    std::size_t at = 0;
    for (std::size_t g = 0; g < f; ++g) at += p.ricr_samples[g];
    std::swap(p.region[at], p.region[at + 1]);
    refused(b, "region points of " + b.fingers[f] + " are not ascending");
  }
  // The REGIONS section's own count disagreeing with POSES.
  {
    std::string bytes = serializeMap(m);
    const std::size_t at = sectionOffset(bytes, kRegions) + 8 + 24 * m.object.region_points.size();
    writeAt<std::uint64_t>(bytes, at, readAt<std::uint64_t>(bytes, at) + 1);
    rehash(bytes);
    EXPECT_THROW_MSG((void)parseMap(bytes, "r.gmap"), InputError, "REGIONS point count does not match its section");
  }
}

TEST(MapFile, ContactsAndTcpRoundTrip) {
  const GraspMap m = makeTestMap(8);
  const GraspMap back = parseMap(serializeMap(m), "mem");
  ASSERT_EQ(back.poses.size(), m.poses.size());
  for (std::size_t i = 0; i < m.poses.size(); ++i) EXPECT_EQ(back.poses[i].contacts, m.poses[i].contacts);
  EXPECT_EQ(back.hand.tcp, m.hand.tcp);
  EXPECT_EQ(back.hand.name, "test_hand");
  EXPECT_EQ(back.hand.proxy_spheres, m.hand.proxy_spheres);
  // poseTcp = position + R tcp, by hand for the first pose.
  const auto& p = m.poses[0];
  const Eigen::Vector3d expect = p.position.cast<double>() + p.orientation.cast<double>().toRotationMatrix() * m.hand.tcp;
  EXPECT_TRUE(back.poseTcp(0).isApprox(expect, 1e-12));
  // A contact outside the samples is refused.
  GraspMap bad = makeTestMap(8);
  bad.poses[0].contacts[1] = 2;
  EXPECT_THROW_MSG((void)serializeMap(bad), InputError, "names contact sample 2 of 2");
}

// A section table offset near 2^64 (header checksum recomputed) must not wrap the bound check.
TEST(MapFile, HugeSectionTableOffsetIsRefused) {
  std::string bytes = serializeMap(makeTestMap(9));
  const std::uint64_t off = ~std::uint64_t{0} - 16;
  std::memcpy(bytes.data() + 32, &off, 8);
  const std::uint64_t h = XXH3_64bits_helper(bytes.data(), 48);
  std::memcpy(bytes.data() + 48, &h, 8);
  EXPECT_THROW_MSG((void)parseMap(bytes, "h.gmap"), InputError, "section table out of range");
}

// A FIFO is refused at once (opening it must not wait for a writer).
TEST(MapFile, FifoIsRefusedWithoutBlocking) {
  graspmap::test::TempDir dir;
  const std::string fifo = dir.file("pipe.gmap");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_THROW_MSG((void)loadMap(fifo), InputError, "not a regular file");
}

TEST(MapFile, MissingFileAndInconsistentMaps) {
  graspmap::test::TempDir dir;
  EXPECT_THROW_MSG((void)loadMap(dir.file("none.gmap")), InputError, "none.gmap: No such file");
  EXPECT_THROW_MSG((void)loadMap(dir.write("empty.gmap", "")), InputError, "truncated");
  GraspMap m = makeTestMap(7);
  m.voxel_count[0] += 1;
  EXPECT_THROW_MSG((void)serializeMap(m), InputError, "inconsistent map");
  GraspMap n = makeTestMap(7);
  n.poses[0].q_goal.pop_back();
  EXPECT_THROW_MSG((void)serializeMap(n), InputError, "wrong number of per-finger values");
  // A failed write leaves nothing behind.
  EXPECT_THROW((void)writeMap(m, dir.file("bad.gmap")), InputError);
  EXPECT_FALSE(std::filesystem::exists(dir.file("bad.gmap")));
}

// The patching helper alone (checksums recomputed, nothing changed) gives a file that loads.
TEST(MapFile, RehashedFileStillLoads) {
  const GraspMap m = makeTestMap(10);
  std::string b = serializeMap(m);
  rehash(b);
  EXPECT_EQ(b, serializeMap(m));
  EXPECT_TRUE(parseMap(patched<float>(m, kPoses, 28, m.poses[0].epsilon * 2.0f), "p.gmap").poses[0].epsilon ==
              m.poses[0].epsilon * 2.0f);
}

// Files whose checksums are valid but whose content is impossible are refused on load, with a
// message naming the pose, voxel or field and its value (issue 15). Pose records (104 bytes with
// three fingers of three joints): q w,x,y,z at 0, position at 16, epsilon at 28, ricr_samples at
// 32, ricr_area at 44, q_goal at 56, contacts at 92.
TEST(MapFile, ImpossiblePosesAreRefusedOnLoad) {
  const GraspMap m = makeTestMap(11);
  const std::size_t v0 = firstVoxel(m, true);
  const std::string p0 = "pose 0 (voxel " + std::to_string(v0) + " (";
  EXPECT_THROW_MSG((void)parseMap(patched<float>(m, kPoses, 28, kNan), "e.gmap"), InputError,
                   "e.gmap: inconsistent map: " + p0);
  EXPECT_THROW_MSG((void)parseMap(patched<float>(m, kPoses, 28, kNan), "e.gmap"), InputError, "epsilon = nan");
  EXPECT_THROW_MSG((void)parseMap(patched<float>(m, kPoses, 28, 0.0f), "e.gmap"), InputError,
                   "epsilon = 0: a stored grasp is force closure");
  EXPECT_THROW_MSG((void)parseMap(patched<float>(m, kPoses, 28, -0.01f), "e.gmap"), InputError,
                   "epsilon = -0.00999999978");
  EXPECT_THROW_MSG((void)parseMap(patched<float>(m, kPoses, 20, kNan), "x.gmap"), InputError, "position = (");
  EXPECT_THROW_MSG((void)parseMap(patched<float>(m, kPoses, 20, kNan), "x.gmap"), InputError, "nan");
  EXPECT_THROW_MSG((void)parseMap(patched<float>(m, kPoses, 16, m.poses[0].position.x() + 0.011f), "x.gmap"),
                   InputError, "lies outside its voxel");
  // A non-unit quaternion (w scaled), a NaN one, and one stored with w < 0.
  EXPECT_THROW_MSG((void)parseMap(patched<float>(m, kPoses, 0, m.poses[0].orientation.w() + 0.1f), "q.gmap"),
                   InputError, "must be a unit quaternion");
  EXPECT_THROW_MSG((void)parseMap(patched<float>(m, kPoses, 8, kNan), "q.gmap"), InputError,
                   "must be a unit quaternion");
  {
    std::string b = serializeMap(m);
    const std::size_t at = sectionOffset(b, kPoses);
    for (int k = 0; k < 4; ++k) writeAt<float>(b, at + 4 * k, -readAt<float>(b, at + 4 * k));
    rehash(b);
    if (m.poses[0].orientation.w() > 0.0f)
      EXPECT_THROW_MSG((void)parseMap(b, "w.gmap"), InputError, "stored with w >= 0");
  }
  EXPECT_THROW_MSG((void)parseMap(patched<std::uint32_t>(m, kPoses, 32, 3), "r.gmap"), InputError,
                   "ricr_samples[thumb] = 3: more than the 2 samples of the region surface");
  EXPECT_THROW_MSG((void)parseMap(patched<float>(m, kPoses, 48, -1e-4f), "r.gmap"), InputError,
                   "ricr_area[index] = -9.99999975e-05");
  EXPECT_THROW_MSG((void)parseMap(patched<float>(m, kPoses, 56 + 4 * 4, kNan), "g.gmap"), InputError,
                   "q_goal[4] = nan");
}

TEST(MapFile, ImpossibleNearestTablesAreRefusedOnLoad) {
  const GraspMap m = makeTestMap(12);
  const std::size_t valid = firstVoxel(m, true), empty = firstVoxel(m, false);
  const auto at = [](std::size_t v) { return 8 * v; };  // i32 nearest, f32 distance per voxel
  // -1 although the map has valid voxels.
  EXPECT_THROW_MSG((void)parseMap(patched<std::int32_t>(m, kNearest, at(empty), -1), "n.gmap"), InputError,
                   "voxel " + std::to_string(empty) + " (");
  EXPECT_THROW_MSG((void)parseMap(patched<std::int32_t>(m, kNearest, at(empty), -1), "n.gmap"), InputError,
                   "nearest = -1, but the map has " + std::to_string(m.validVoxels()) + " valid voxels");
  // Pointing at an empty voxel, at a valid voxel that is not the nearest, out of the grid.
  const std::size_t other_empty = otherVoxel(m, empty, [&](std::size_t v) { return m.voxel_count[v] == 0; });
  EXPECT_THROW_MSG(
      (void)parseMap(patched<std::int32_t>(m, kNearest, at(empty), static_cast<std::int32_t>(other_empty)), "n.gmap"),
      InputError, "has no pose");
  const auto d2 = [&](std::size_t a, std::size_t b) {
    const auto x = m.dims.ijk(a), y = m.dims.ijk(b);
    return (x[0] - y[0]) * (x[0] - y[0]) + (x[1] - y[1]) * (x[1] - y[1]) + (x[2] - y[2]) * (x[2] - y[2]);
  };
  const auto best = static_cast<std::size_t>(m.nearest[empty]);
  const std::size_t farther =
      otherVoxel(m, best, [&](std::size_t v) { return m.voxel_count[v] > 0 && d2(empty, v) > d2(empty, best); });
  EXPECT_THROW_MSG(
      (void)parseMap(patched<std::int32_t>(m, kNearest, at(empty), static_cast<std::int32_t>(farther)), "n.gmap"),
      InputError, "nearest is voxel " + std::to_string(farther));
  EXPECT_THROW_MSG((void)parseMap(patched<std::int32_t>(m, kNearest, at(empty), 100000), "n.gmap"), InputError,
                   "= 100000 out of range");
  // A valid voxel names another valid voxel, not itself.
  const std::size_t other_valid = otherVoxel(m, valid, [&](std::size_t v) { return m.voxel_count[v] > 0; });
  EXPECT_THROW_MSG(
      (void)parseMap(patched<std::int32_t>(m, kNearest, at(valid), static_cast<std::int32_t>(other_valid)), "n.gmap"),
      InputError, "holds poses, but its nearest is voxel " + std::to_string(other_valid));
  // The distance disagrees with the voxel centres, or is NaN.
  EXPECT_THROW_MSG(
      (void)parseMap(patched<float>(m, kNearest, at(empty) + 4, m.nearest_distance[empty] + 0.001f), "d.gmap"),
      InputError, "nearest_distance = ");
  EXPECT_THROW_MSG((void)parseMap(patched<float>(m, kNearest, at(valid) + 4, kNan), "d.gmap"), InputError,
                   "nearest_distance = nan");
}

TEST(MapFile, ImpossibleZonesAreRefusedOnLoad) {
  const GraspMap m = makeTestMap(13);
  // GRID: zone_inscribed at 80, zone_circumscribed at 88 (f64).
  EXPECT_THROW_MSG((void)parseMap(patched<double>(m, kGrid, 80, std::nan("")), "z.gmap"), InputError,
                   "z.gmap: inconsistent map: zone_inscribed = nan: must be finite and >= 0");
  EXPECT_THROW_MSG((void)parseMap(patched<double>(m, kGrid, 88, std::nan("")), "z.gmap"), InputError,
                   "zone_circumscribed = nan");
  EXPECT_THROW_MSG((void)parseMap(patched<double>(m, kGrid, 80, -0.01), "z.gmap"), InputError,
                   "zone_inscribed = -0.01");
  EXPECT_THROW_MSG((void)parseMap(patched<double>(m, kGrid, 88, -0.5), "z.gmap"), InputError,
                   "zone_circumscribed = -0.5");
  EXPECT_THROW_MSG((void)parseMap(patched<double>(m, kGrid, 80, 0.08), "z.gmap"), InputError,
                   "zone_inscribed = 0.08 > zone_circumscribed = 0.0707");
  EXPECT_THROW_MSG((void)parseMap(patched<double>(m, kGrid, 88, std::numeric_limits<double>::infinity()), "z.gmap"),
                   InputError, "zone_circumscribed = inf");
}

TEST(MapFile, ImpossibleObjectAndHandRecordsAreRefusedOnLoad) {
  const GraspMap m = makeTestMap(14);
  // OBJECT: com 0, gravity 24, cylinder radius 48, h_top 56, h_bottom 64, bbox_min 72, bbox_max 96,
  // torque scale 120, sample count 128, samples (f32 point, normal) from 136.
  EXPECT_THROW_MSG((void)parseMap(patched<double>(m, kObject, 8, std::nan("")), "o.gmap"), InputError,
                   "object center_of_mass = (");
  EXPECT_THROW_MSG((void)parseMap(patched<double>(m, kObject, 40, -2.0), "o.gmap"), InputError,
                   "object gravity = (0, 0, -2): must be a unit vector");
  EXPECT_THROW_MSG((void)parseMap(patched<double>(m, kObject, 48, -0.01), "o.gmap"), InputError,
                   "object cylinder_radius = -0.01");
  EXPECT_THROW_MSG((void)parseMap(patched<double>(m, kObject, 64, std::nan("")), "o.gmap"), InputError,
                   "object cylinder_h_bottom = nan");
  EXPECT_THROW_MSG((void)parseMap(patched<double>(m, kObject, 72, 0.05), "o.gmap"), InputError,
                   "must be finite with min <= max");
  EXPECT_THROW_MSG((void)parseMap(patched<double>(m, kObject, 120, 0.0), "o.gmap"), InputError,
                   "object torque_scale = 0: must be finite and > 0");
  EXPECT_THROW_MSG((void)parseMap(patched<float>(m, kObject, 136 + 4, kNan), "o.gmap"), InputError,
                   "object sample 0 point = (");
  EXPECT_THROW_MSG((void)parseMap(patched<float>(m, kObject, 136 + 24 + 12 + 4, 0.5f), "o.gmap"), InputError,
                   "object sample 1 normal = (0, 0.5, 0): must be a unit vector");
  // HAND: tcp (f64) at 0, then counts and name; spheres (x, y, z, r) at the end.
  EXPECT_THROW_MSG((void)parseMap(patched<double>(m, kHand, 16, std::nan("")), "h.gmap"), InputError, "hand TCP = (");
  std::string b = serializeMap(m);
  const std::size_t hand = sectionOffset(b, kHand),
                    len = readAt<std::uint64_t>(b, kTable + sectionEntry(b, kHand) * kEntry + 16);
  writeAt<float>(b, hand + len - 4, -0.001f);
  rehash(b);
  EXPECT_THROW_MSG((void)parseMap(b, "h.gmap"), InputError,
                   "hand proxy sphere 1 = (0, 0, 0.119999997, -0.00100000005)");
}

// The reserved fields of docs/map-format.md are zero; a file with one set (checksums recomputed)
// is refused, as are a table that lists a section twice, a GRID with bytes after its fields and a
// valid-voxel count that disagrees with VOXELS.
TEST(MapFile, NonZeroReservedFieldsAreRefused) {
  const std::string good = serializeMap(makeTestMap(15));
  std::string h = good;
  writeAt<std::uint32_t>(h, 28, 1);
  rehash(h);
  EXPECT_THROW_MSG((void)parseMap(h, "r.gmap"), InputError,
                   "r.gmap: corrupted: reserved header field at byte 28 is 1, not zero");
  std::string h56 = good;
  writeAt<std::uint64_t>(h56, 56, 7);  // not under the header checksum
  EXPECT_THROW_MSG((void)parseMap(h56, "r.gmap"), InputError, "reserved header bytes are not zero");
  std::string t = good;
  writeAt<std::uint32_t>(t, kTable + sectionEntry(t, kPoses) * kEntry + 4, 0x100);
  rehash(t);
  EXPECT_THROW_MSG((void)parseMap(t, "r.gmap"), InputError,
                   "reserved field of section table entry " + std::to_string(sectionEntry(good, kPoses)) +
                       " (POSES) is 256, not zero");
  std::string dup = good;
  writeAt<std::uint32_t>(dup, kTable + sectionEntry(dup, kHand) * kEntry, kGrid);
  rehash(dup);
  EXPECT_THROW_MSG((void)parseMap(dup, "r.gmap"), InputError, "section GRID appears twice in the table");
  std::string longer = good;  // GRID's 96 bytes are followed by zero padding: claim 8 of it
  writeAt<std::uint64_t>(longer, kTable + sectionEntry(longer, kGrid) * kEntry + 16, 104);
  rehash(longer);
  EXPECT_THROW_MSG((void)parseMap(longer, "r.gmap"), InputError, "section GRID: corrupted: 8 bytes after its fields");
  std::string count = good;
  const std::size_t grid = sectionOffset(count, kGrid);
  writeAt<std::uint64_t>(count, grid + 64, readAt<std::uint64_t>(count, grid + 64) + 1);  // valid voxels
  rehash(count);
  EXPECT_THROW_MSG((void)parseMap(count, "r.gmap"), InputError, "GRID counts");
}

// The in-memory checks (GraspMap::validate, run by serializeMap before anything is written).
TEST(MapFile, ValidateNamesTheImpossibleValue) {
  struct Case {
    const char* name;
    std::function<void(GraspMap&)> mutate;
    std::string message;
  };
  const Case cases[] = {
      {"NaN epsilon", [](GraspMap& m) { m.poses[1].epsilon = kNan; }, "pose 1 (voxel "},
      {"NaN position", [](GraspMap& m) { m.poses[2].position.y() = kNan; }, "pose 2 (voxel "},
      {"infinite position", [](GraspMap& m) { m.poses[0].position.z() = std::numeric_limits<float>::infinity(); },
       "inf"},
      {"non-unit quaternion", [](GraspMap& m) { m.poses[0].orientation.coeffs() *= 1.01f; },
       "must be a unit quaternion"},
      {"zero quaternion", [](GraspMap& m) { m.poses[0].orientation.coeffs().setZero(); },
       "(w, x, y, z) = (0, 0, 0, 0)"},
      {"NaN ricr area", [](GraspMap& m) { m.poses[0].ricr_area[2] = kNan; }, "ricr_area[middle] = nan"},
      {"NaN q_goal", [](GraspMap& m) { m.poses[0].q_goal[8] = kNan; }, "q_goal[8] = nan"},
      {"NaN gravity", [](GraspMap& m) { m.object.gravity.x() = std::nan(""); }, "object gravity"},
      {"non-unit gravity",
       [](GraspMap& m) {
         m.object.gravity = {0, 0, -0.9};
       },
       "object gravity = (0, 0, -0.9)"},
      {"negative h_top", [](GraspMap& m) { m.object.cylinder_h_top = -0.01; }, "object cylinder_h_top = -0.01"},
      {"bbox min > max", [](GraspMap& m) { m.object.bbox_min.z() = 0.1; },
       "object bbox (-0.04, -0.04, 0.1) .. (0.04, 0.04, 0.06)"},
      {"NaN bbox", [](GraspMap& m) { m.object.bbox_max.x() = std::nan(""); }, "object bbox"},
      {"NaN torque scale", [](GraspMap& m) { m.object.torque_scale = std::nan(""); }, "object torque_scale = nan"},
      {"zero normal", [](GraspMap& m) { m.object.sample_normals[0].setZero(); }, "object sample 0 normal = (0, 0, 0)"},
      {"samples and normals", [](GraspMap& m) { m.object.sample_normals.pop_back(); },
       "sample points and normals differ"},
      {"NaN zone", [](GraspMap& m) { m.zone_circumscribed = std::nan(""); }, "zone_circumscribed = nan"},
      {"negative zones",
       [](GraspMap& m) {
         m.zone_inscribed = -0.2;
         m.zone_circumscribed = -0.1;
       },
       "zone_inscribed = -0.2"},
      {"inscribed > circumscribed", [](GraspMap& m) { m.zone_inscribed = 0.1; },
       "zone_inscribed = 0.1 > zone_circumscribed"},
      {"NaN sigma", [](GraspMap& m) { m.sigma = std::nan(""); }, "sigma = nan"},
      {"repeated provenance key", [](GraspMap& m) { m.provenance.emplace_back("sigma", "0.03"); },
       "provenance key 'sigma' appears twice"},
      // A surface sample far away: replay's "stopped at contact", 943 MB at 1e6, a vector past
      // max_size() at 1e20 (the runtime's grids are derived from the samples' box).
      {"sample outside the box", [](GraspMap& m) { m.object.sample_points[1].x() = 2.0f; },
       "object sample 1 point = (2, 0.0399999991, 0) lies outside the object's bbox (-0.04, -0.04, -0.06) .. (0.04, "
       "0.04, 0.06)"},
      {"sample at 1e20", [](GraspMap& m) { m.object.sample_points[0].x() = 1e20f; },
       "object sample 0 point = (1.00000002e+20, 0, 0) lies outside the object's bbox"},
      {"box far away",
       [](GraspMap& m) {
         m.object.bbox_max.x() = 1e6;
         m.object.sample_points[0].x() = 1e6f;
       },
       "object bbox (-0.04, -0.04, -0.06) .. (1000000, 0.04, 0.06): must lie within 1000 m of the origin"},
      {"centre of mass outside the box", [](GraspMap& m) { m.object.center_of_mass.y() = 0.05; },
       "object center_of_mass = (0.001, 0.05, 0.003) lies outside the object's bbox"},
      {"cylinder larger than the box", [](GraspMap& m) { m.object.cylinder_h_top = 1e6; },
       "object cylinder_h_top = 1000000: larger than the object's bbox (diagonal 0.164925285 m)"},
      {"huge sigma", [](GraspMap& m) { m.sigma = 1e4; }, "sigma = 10000: must be in [0.0001, 1] m"},
      {"origin far away", [](GraspMap& m) { m.origin.x() = -1e20; },
       "origin = (-1e+20, -0.08, -0.06): must lie within 1000 m"},
      {"NaN origin", [](GraspMap& m) { m.origin.y() = std::nan(""); }, "origin = (-0.1, nan, -0.06)"},
      {"valid voxel not itself",
       [](GraspMap& m) {
         const std::size_t v = firstVoxel(m, true);
         m.nearest[v] =
             static_cast<std::int32_t>(otherVoxel(m, v, [&](std::size_t u) { return m.voxel_count[u] > 0; }));
       },
       "holds poses, but its nearest is"},
      {"NaN nearest distance", [](GraspMap& m) { m.nearest_distance[firstVoxel(m, false)] = kNan; },
       "nearest_distance = nan"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    GraspMap m = makeTestMap(16);
    c.mutate(m);
    EXPECT_THROW_MSG(m.validate("mem"), InputError, c.message);
    EXPECT_THROW_MSG((void)serializeMap(m), InputError, "map: inconsistent map: ");
  }
  EXPECT_NO_THROW(makeTestMap(16).validate("mem"));
}

// A map without a valid voxel: every nearest entry is -1 at distance -1 (as the generator writes
// it); anything else is refused.
TEST(MapFile, EmptyMapNearestIsMinusOne) {
  GraspMap m = makeTestMap(17);
  m.poses.clear();
  std::fill(m.voxel_first.begin(), m.voxel_first.end(), 0u);
  std::fill(m.voxel_count.begin(), m.voxel_count.end(), 0u);
  graspmap::test::fillNearestTable(m);
  EXPECT_TRUE(parseMap(serializeMap(m), "e.gmap") == m);
  GraspMap zero = m;
  zero.nearest_distance[3] = 0.0f;
  EXPECT_THROW_MSG(zero.validate("e.gmap"), InputError,
                   "voxel 3 (3,0,0): nearest = -1 at distance 0: the map has no valid voxel");
  GraspMap self = m;
  self.nearest[4] = 4;
  EXPECT_THROW_MSG(self.validate("e.gmap"), InputError, "voxel 4 (4,0,0): nearest = 4");
}

// Loading and checking a shipped map stays fast: the checks are linear in the map's size (the
// speed is measured in bench/, this only proves that the shipped maps pass).
TEST(MapFile, ShippedMapsPassTheContentChecks) {
  for (const char* name :
       {"025_mug.gmap", "cylinder_study.gmap", "cylinder_study_coarse.gmap", "box_60mm_coarse.gmap"}) {
    const std::string path = graspmap::test::sourceDir() + "/maps/" + name;
    try {
      const GraspMap m = loadMap(path);
      EXPECT_GT(m.poses.size(), 0u) << name;
    } catch (const InputError& e) {
      ADD_FAILURE() << e.what();
    }
  }
}

// A section id this version does not define is refused (a reader that skipped it would let diff
// call two different files equal), and a header of the wrong size is named as such, not as a
// version problem.
TEST(MapFile, UnknownSectionsAndAWrongHeaderSizeAreRefused) {
  const std::string good = serializeMap(makeTestMap(18));
  std::string extra = good;
  writeAt<std::uint32_t>(extra, kTable + sectionEntry(extra, kHand) * kEntry, 99);
  rehash(extra);
  EXPECT_THROW_MSG((void)parseMap(extra, "x.gmap"), InputError,
                   "x.gmap: corrupted: section id 99 is not one of format version " +
                       std::to_string(graspmap::map::kFormatVersion) + "'s");
  std::string header = good;
  writeAt<std::uint32_t>(header, 12, 72);
  rehash(header);
  EXPECT_THROW_MSG((void)parseMap(header, "h.gmap"), InputError,
                   "h.gmap: corrupted: header size 72, format version " +
                       std::to_string(graspmap::map::kFormatVersion) + "'s is 64");
}

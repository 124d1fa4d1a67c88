#include "graspmap/map/map_file.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>

#include <sys/stat.h>

#include "graspmap/core/error.hpp"
#include "graspmap/core/random.hpp"
#include "graspmap/map/nearest.hpp"
#include "test_helpers.hpp"

using namespace graspmap::map;
using graspmap::InputError;

extern "C" std::uint64_t XXH3_64bits(const void*, std::size_t);

namespace {

std::uint64_t XXH3_64bits_helper(const void* p, std::size_t n) { return XXH3_64bits(p, n); }

/// A small, fully populated map: 5 x 4 x 3 voxels, random valid voxels with 1-3 poses each.
GraspMap makeMap(std::uint64_t seed) {
  graspmap::SplitMix64 rng(seed);
  GraspMap m;
  m.origin = {-0.1, -0.08, -0.06};
  m.sigma = 0.02;
  m.dims = {5, 4, 3};
  m.fingers = {"thumb", "index", "middle"};
  m.finger_dofs = {3, 3, 3};
  const std::size_t n = m.dims.size();
  m.voxel_first.assign(n, 0);
  m.voxel_count.assign(n, 0);
  std::vector<char> valid(n, 0);
  for (std::size_t v = 0; v < n; ++v) {
    if (rng.uniform() < 0.4) continue;
    valid[v] = 1;
    m.voxel_first[v] = static_cast<std::uint32_t>(m.poses.size());
    const int k = 1 + static_cast<int>(rng.next() % 3);
    m.voxel_count[v] = static_cast<std::uint32_t>(k);
    for (int i = 0; i < k; ++i) {
      PoseRecord p;
      // Coefficients (x, y, z, w); stored quaternions are unit with w >= 0.
      p.orientation = Eigen::Quaternionf(Eigen::Vector4f(static_cast<float>(rng.uniform()), static_cast<float>(rng.normal()),
                                                         static_cast<float>(rng.normal()), static_cast<float>(rng.normal())))
                          .normalized();
      if (p.orientation.w() < 0.0f) p.orientation.coeffs() = -p.orientation.coeffs();
      p.position = m.voxelCenter(v).cast<float>();
      p.epsilon = static_cast<float>(0.001 + rng.uniform() * 0.2);  // force closure: > 0
      for (int f = 0; f < 3; ++f) {
        p.ricr_samples.push_back(static_cast<std::uint32_t>(rng.next() % 3));  // at most the 2 samples
        p.ricr_area.push_back(static_cast<float>(rng.uniform() * 1e-3));
      }
      for (int q = 0; q < 9; ++q) p.q_goal.push_back(static_cast<float>(rng.uniform()));
      for (int f = 0; f < 3; ++f) p.contacts.push_back(static_cast<std::uint32_t>(rng.next() % 2));
      m.poses.push_back(p);
    }
  }
  const NearestTable t = nearestValidEdt(m.dims, valid);
  for (std::size_t v = 0; v < n; ++v) {
    m.nearest.push_back(static_cast<std::int32_t>(t.nearest[v]));
    m.nearest_distance.push_back(static_cast<float>(m.sigma * std::sqrt(static_cast<double>(t.distance2[v]))));
  }
  m.zone_inscribed = 0.03;
  m.zone_circumscribed = 0.0707;
  m.object.center_of_mass = {0.001, 0.002, 0.003};
  m.object.cylinder_radius = 0.04;
  m.object.cylinder_h_top = 0.06;
  m.object.cylinder_h_bottom = 0.06;
  m.object.bbox_min = {-0.04, -0.04, -0.06};
  m.object.bbox_max = {0.04, 0.04, 0.06};
  m.object.torque_scale = 0.07;
  m.object.sample_points = {{0.04f, 0, 0}, {0, 0.04f, 0}};
  m.object.sample_normals = {{1, 0, 0}, {0, 1, 0}};
  m.hand.name = "test_hand";
  m.hand.tcp = {0.011, 0.006, 0.102};
  m.hand.proxy_spheres = {{0.0f, 0.0f, 0.05f, 0.02f}, {0.0f, 0.0f, 0.12f, 0.009f}};
  m.provenance = {{"tool_version", "0.1.0"}, {"object_xxh3", "0123456789abcdef"}, {"sigma", "0.02"}};
  return m;
}

}  // namespace

TEST(MapFile, RoundTripEveryField) {
  graspmap::test::TempDir dir;
  const GraspMap m = makeMap(1);
  ASSERT_GT(m.poses.size(), 10u);
  writeMap(m, dir.file("m.gmap"));
  const GraspMap back = loadMap(dir.file("m.gmap"));
  EXPECT_TRUE(back == m);
  EXPECT_EQ(back.poses.size(), m.poses.size());
  EXPECT_EQ(back.provenance, m.provenance);
  EXPECT_TRUE(parseMap(serializeMap(m), "mem") == m);
}

TEST(MapFile, DeterministicBytesAndAlignment) {
  const std::string a = serializeMap(makeMap(2)), b = serializeMap(makeMap(2));
  EXPECT_EQ(a, b);
  EXPECT_EQ(a.size() % 64, 0u);
  EXPECT_EQ(a.substr(0, 8), "GRASPMAP");
}

TEST(MapFile, TruncatedFilesAreRefused) {
  const std::string bytes = serializeMap(makeMap(3));
  for (std::size_t len : {std::size_t{0}, std::size_t{10}, std::size_t{63}, std::size_t{64}, bytes.size() / 2, bytes.size() - 1}) {
    EXPECT_THROW_MSG((void)parseMap(bytes.substr(0, len), "t.gmap"), InputError, "t.gmap: truncated");
  }
}

TEST(MapFile, EveryFlippedByteIsDetected) {
  const std::string bytes = serializeMap(makeMap(4));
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
  std::string bytes = serializeMap(makeMap(5));
  bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 1);
  try {
    (void)parseMap(bytes, "s.gmap");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("checksum mismatch in section"), std::string::npos) << e.what();
  }
}

TEST(MapFile, WrongMagicAndNewerVersion) {
  std::string bytes = serializeMap(makeMap(6));
  std::string magic = bytes;
  magic[0] = 'X';
  EXPECT_THROW_MSG((void)parseMap(magic, "m.gmap"), InputError, "not a graspmap file (bad magic)");
  // A newer version with a valid header checksum.
  std::string newer = bytes;
  const std::uint32_t v = 7;
  std::memcpy(newer.data() + 8, &v, 4);
  const std::uint64_t h = XXH3_64bits_helper(newer.data(), 48);
  std::memcpy(newer.data() + 48, &h, 8);
  EXPECT_THROW_MSG((void)parseMap(newer, "v.gmap"), InputError, "format version 7 is newer than this tool's 2");
  // A version-1 file (before the whole-hand check and the stored contacts) asks for regeneration.
  std::string older = bytes;
  const std::uint32_t v1 = 1;
  std::memcpy(older.data() + 8, &v1, 4);
  const std::uint64_t h1 = XXH3_64bits_helper(older.data(), 48);
  std::memcpy(older.data() + 48, &h1, 8);
  EXPECT_THROW_MSG((void)parseMap(older, "o.gmap"), InputError, "format version 1 is older than this tool's 2");
  EXPECT_THROW_MSG((void)parseMap(older, "o.gmap"), InputError, "regenerate the map");
}

TEST(MapFile, ContactsAndTcpRoundTrip) {
  const GraspMap m = makeMap(8);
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
  GraspMap bad = makeMap(8);
  bad.poses[0].contacts[1] = 2;
  EXPECT_THROW_MSG((void)serializeMap(bad), InputError, "names contact sample 2 of 2");
}

// A section table offset near 2^64 (header checksum recomputed) must not wrap the bound check.
TEST(MapFile, HugeSectionTableOffsetIsRefused) {
  std::string bytes = serializeMap(makeMap(9));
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
  GraspMap m = makeMap(7);
  m.voxel_count[0] += 1;
  EXPECT_THROW_MSG((void)serializeMap(m), InputError, "inconsistent map");
  GraspMap n = makeMap(7);
  n.poses[0].q_goal.pop_back();
  EXPECT_THROW_MSG((void)serializeMap(n), InputError, "wrong number of per-finger values");
  // A failed write leaves nothing behind.
  EXPECT_THROW((void)writeMap(m, dir.file("bad.gmap")), InputError);
  EXPECT_FALSE(std::filesystem::exists(dir.file("bad.gmap")));
}

#pragma once
// Hand-built maps for tests that pass GraspMap::validate: the nearest-valid-voxel table as the
// generator writes it, and a small fully populated map; patching map files with their checksums
// recomputed.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "graspmap/core/random.hpp"
#include "graspmap/map/map_file.hpp"
#include "graspmap/map/nearest.hpp"

namespace graspmap::test {

/// Fills m.nearest and m.nearest_distance from m.voxel_count (exact distance transform; distance
/// sigma sqrt(d2) between voxel centres, -1 with index -1 when the map has no valid voxel), as
/// generate::finalizeMap does.
inline void fillNearestTable(map::GraspMap& m) {
  const std::size_t n = m.dims.size();
  std::vector<char> valid(n, 0);
  for (std::size_t v = 0; v < n; ++v) valid[v] = m.voxel_count[v] > 0 ? 1 : 0;
  const map::NearestTable t = map::nearestValidEdt(m.dims, valid);
  m.nearest.assign(n, -1);
  m.nearest_distance.assign(n, -1.0f);
  for (std::size_t v = 0; v < n; ++v) {
    m.nearest[v] = static_cast<std::int32_t>(t.nearest[v]);
    if (t.distance2[v] >= 0)
      m.nearest_distance[v] = static_cast<float>(m.sigma * std::sqrt(static_cast<double>(t.distance2[v])));
  }
}

/// A small, fully populated map that passes GraspMap::validate: 5 x 4 x 3 voxels, random valid
/// voxels with 1-3 poses each, two object samples, three fingers of three joints.
inline map::GraspMap makeTestMap(std::uint64_t seed) {
  graspmap::SplitMix64 rng(seed);
  map::GraspMap m;
  m.origin = {-0.1, -0.08, -0.06};
  m.sigma = 0.02;
  m.dims = {5, 4, 3};
  m.fingers = {"thumb", "index", "middle"};
  m.finger_dofs = {3, 3, 3};
  const std::size_t n = m.dims.size();
  m.voxel_first.assign(n, 0);
  m.voxel_count.assign(n, 0);
  for (std::size_t v = 0; v < n; ++v) {
    if (rng.uniform() < 0.4) continue;
    m.voxel_first[v] = static_cast<std::uint32_t>(m.poses.size());
    const int k = 1 + static_cast<int>(rng.next() % 3);
    m.voxel_count[v] = static_cast<std::uint32_t>(k);
    for (int i = 0; i < k; ++i) {
      map::PoseRecord p;
      // Coefficients (x, y, z, w); stored quaternions are unit with w >= 0.
      p.orientation =
          Eigen::Quaternionf(Eigen::Vector4f(static_cast<float>(rng.uniform()), static_cast<float>(rng.normal()),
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
  fillNearestTable(m);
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

/// makeTestMap's map with a region surface (the two object samples, then four more) and every pose's
/// regions: per finger its contact and some of the four dense samples, ascending.
inline map::GraspMap makeTestMapWithRegions(std::uint64_t seed) {
  map::GraspMap m = makeTestMap(seed);
  graspmap::SplitMix64 rng(seed + 100);
  m.object.region_points = m.object.sample_points;
  m.object.region_normals = m.object.sample_normals;
  for (int k = 0; k < 4; ++k) {
    m.object.region_points.push_back({0.04f, 0.001f * static_cast<float>(k + 1), 0.0f});
    m.object.region_normals.push_back({1, 0, 0});
  }
  for (auto& p : m.poses) {
    p.region.clear();
    for (std::size_t f = 0; f < p.contacts.size(); ++f) {
      std::vector<std::uint32_t> r{p.contacts[f]};
      for (std::uint32_t s = 2; s < 6; ++s)
        if (rng.uniform() < 0.5) r.push_back(s);
      p.ricr_samples[f] = static_cast<std::uint32_t>(r.size());
      p.region.insert(p.region.end(), r.begin(), r.end());
    }
  }
  return m;
}

/// Patching map files in tests: section ids, header and table layout of docs/map-format.md.
namespace gmap {

enum : std::uint32_t {
  kGrid = 1,
  kObject = 2,
  kVoxels = 3,
  kPoses = 4,
  kNearest = 5,
  kProvenance = 6,
  kFingers = 7,
  kHand = 8,
  kRegions = 9
};
constexpr std::size_t kTable = 64, kEntry = 32;

template <typename T>
inline T readAt(const std::string& b, std::size_t pos) {
  T v;
  std::memcpy(&v, b.data() + pos, sizeof(T));
  return v;
}

template <typename T>
inline void writeAt(std::string& b, std::size_t pos, T v) {
  std::memcpy(b.data() + pos, &v, sizeof(T));
}

inline std::uint32_t sectionCount(const std::string& b) {
  return readAt<std::uint32_t>(b, 24);
}

/// Index of section `id` in the table.
inline std::size_t sectionEntry(const std::string& b, std::uint32_t id) {
  for (std::uint32_t s = 0; s < sectionCount(b); ++s)
    if (readAt<std::uint32_t>(b, kTable + s * kEntry) == id) return s;
  ADD_FAILURE() << "no section " << id;
  return 0;
}

/// Byte offset of section `id` in the file.
inline std::size_t sectionOffset(const std::string& b, std::uint32_t id) {
  return readAt<std::uint64_t>(b, kTable + sectionEntry(b, id) * kEntry + 8);
}

/// xxh3-64 of bytes (through the library's xxh3Hex: tests need not link libxxhash).
inline std::uint64_t xxh3(const std::string& bytes) {
  return std::strtoull(map::xxh3Hex(bytes).c_str(), nullptr, 16);
}

/// Recomputes every section checksum, the table's and the header's: a patched file then passes
/// every integrity check, and only the content checks can refuse it.
inline void rehash(std::string& b) {
  for (std::uint32_t s = 0; s < sectionCount(b); ++s) {
    const std::size_t e = kTable + s * kEntry;
    const auto off = readAt<std::uint64_t>(b, e + 8), len = readAt<std::uint64_t>(b, e + 16);
    writeAt<std::uint64_t>(b, e + 24, xxh3(b.substr(off, len)));
  }
  writeAt<std::uint64_t>(b, 40, xxh3(b.substr(kTable, sectionCount(b) * kEntry)));
  writeAt<std::uint64_t>(b, 48, xxh3(b.substr(0, 48)));
}

/// The bytes of `m` with `value` written at `offset` within section `id`, checksums recomputed.
template <typename T>
inline std::string patched(const map::GraspMap& m, std::uint32_t id, std::size_t offset, T value) {
  std::string b = map::serializeMap(m);
  writeAt<T>(b, sectionOffset(b, id) + offset, value);
  rehash(b);
  return b;
}

}  // namespace gmap

}  // namespace graspmap::test

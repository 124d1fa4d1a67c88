#include "graspmap/io/pose_selection.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "graspmap/core/error.hpp"
#include "graspmap/core/format.hpp"

namespace graspmap::io {

namespace {

/// Higher epsilon first; ties: the lower index.
struct ByEpsilon {
  const map::GraspMap& m;
  bool operator()(std::size_t x, std::size_t y) const {
    return m.poses[x].epsilon != m.poses[y].epsilon ? m.poses[x].epsilon > m.poses[y].epsilon : x < y;
  }
};

std::vector<std::size_t> sortedUnique(std::vector<std::size_t> out) {
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

}  // namespace

std::vector<std::size_t> posesByIndex(const map::GraspMap& m, const std::vector<double>& indices,
                                      const std::string& field) {
  const std::size_t n = m.poses.size();
  std::vector<std::size_t> out;
  out.reserve(indices.size());
  for (const double v : indices) {
    if (v != std::floor(v) || v < 0 || v >= static_cast<double>(n)) {
      throw InputError(field + " = " + numberText(v) + ": must be a pose index in [0, " + std::to_string(n) +
                       ") (the map has " + std::to_string(n) + " poses)");
    }
    out.push_back(static_cast<std::size_t>(v));
  }
  return sortedUnique(std::move(out));
}

std::vector<std::size_t> allPoses(const map::GraspMap& m) {
  std::vector<std::size_t> out(m.poses.size());
  std::iota(out.begin(), out.end(), std::size_t{0});
  return out;
}

std::vector<std::size_t> topPosesPerVoxel(const map::GraspMap& m, std::size_t k) {
  std::vector<std::size_t> out;
  for (std::size_t v = 0; v < m.voxel_count.size(); ++v) {
    std::vector<std::size_t> vox(m.voxel_count[v]);
    std::iota(vox.begin(), vox.end(), static_cast<std::size_t>(m.voxel_first[v]));
    std::sort(vox.begin(), vox.end(), ByEpsilon{m});
    vox.resize(std::min(vox.size(), k));
    out.insert(out.end(), vox.begin(), vox.end());
  }
  return sortedUnique(std::move(out));
}

std::vector<std::size_t> topPoses(const map::GraspMap& m, std::size_t k) {
  std::vector<std::size_t> out = allPoses(m);
  std::sort(out.begin(), out.end(), ByEpsilon{m});
  out.resize(std::min(out.size(), k));
  return sortedUnique(std::move(out));
}

std::vector<std::size_t> shardOfSelection(const std::vector<std::size_t>& selection, const Shard& shard) {
  std::vector<std::size_t> part;
  for (std::size_t k = shard.index; k < selection.size(); k += shard.count) part.push_back(selection[k]);
  return part;
}

std::vector<std::size_t> poseVoxels(const map::GraspMap& m) {
  std::vector<std::size_t> voxel_of(m.poses.size(), 0);
  for (std::size_t v = 0; v < m.voxel_count.size(); ++v) {
    for (std::uint32_t k = 0; k < m.voxel_count[v]; ++k) voxel_of[m.voxel_first[v] + k] = v;
  }
  return voxel_of;
}

}  // namespace graspmap::io

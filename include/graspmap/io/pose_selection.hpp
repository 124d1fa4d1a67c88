#pragma once
/// Which stored poses of a map a tool works on (`graspmap physics --pose/--poses/--all/--top/
/// --top-global`): pose indices into GraspMap::poses, ascending and unique. Ties in epsilon go to the
/// lower index, so every selection is deterministic.

#include <cstddef>
#include <string>
#include <vector>

#include "graspmap/core/shard.hpp"
#include "graspmap/map/map_file.hpp"

namespace graspmap::io {

/// The given indices, checked: each a whole number in [0, poses): InputError
/// "FIELD = 1.5: must be a pose index in [0, 12) (the map has 12 poses)".
[[nodiscard]] std::vector<std::size_t> posesByIndex(const map::GraspMap& map, const std::vector<double>& indices,
                                                    const std::string& field);

/// Every pose of the map.
[[nodiscard]] std::vector<std::size_t> allPoses(const map::GraspMap& map);

/// The `k` poses of highest epsilon in every valid voxel (all of a voxel's when it has fewer).
[[nodiscard]] std::vector<std::size_t> topPosesPerVoxel(const map::GraspMap& map, std::size_t k);

/// The `k` poses of highest epsilon in the whole map.
[[nodiscard]] std::vector<std::size_t> topPoses(const map::GraspMap& map, std::size_t k);

/// Part `shard` of a selection: its k-th poses with k % N == I (order kept).
[[nodiscard]] std::vector<std::size_t> shardOfSelection(const std::vector<std::size_t>& selection, const Shard& shard);

/// The voxel of every pose of the map (poses are stored voxel by voxel).
[[nodiscard]] std::vector<std::size_t> poseVoxels(const map::GraspMap& map);

}  // namespace graspmap::io

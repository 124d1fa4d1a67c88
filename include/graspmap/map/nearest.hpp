#pragma once
/// Nearest-valid-voxel table (DESIGN.md section 3 step 5): for every voxel, the nearest voxel that
/// has a valid pose, by L2 distance between voxel centres.

#include <cstdint>
#include <vector>

#include "graspmap/map/grid.hpp"

namespace graspmap::map {

struct NearestTable {
  std::vector<std::int64_t> nearest;    ///< linear index of the nearest valid voxel, -1 when none
  std::vector<std::int64_t> distance2;  ///< squared distance in voxel units (exact integer), -1 when none
};

/// Exact Euclidean distance transform in linear time: Felzenszwalb & Huttenlocher's lower envelope
/// of parabolas along x, then y, then z, carrying the index of the winning site through each pass.
[[nodiscard]] NearestTable nearestValidEdt(const GridDims& dims, const std::vector<char>& valid);

/// Oracle: every voxel against every valid voxel (ties: lowest linear index).
[[nodiscard]] NearestTable nearestValidBrute(const GridDims& dims, const std::vector<char>& valid);

}  // namespace graspmap::map

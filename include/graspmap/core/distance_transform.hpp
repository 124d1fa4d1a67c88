#pragma once
/// Exact Euclidean distance transform of a 3-D grid of cells in linear time (Felzenszwalb &
/// Huttenlocher's lower envelope of parabolas along x, then y, then z), carrying the index of the
/// winning site through each pass. Used for the map's nearest-valid-voxel table and for the
/// fingers' reach bounds (a 2-D grid is nz = 1).

#include <cstdint>
#include <vector>

namespace graspmap {

struct DistanceTransform {
  std::vector<std::int64_t> distance2;  ///< squared distance to the nearest site in cells (exact), -1 without sites
  std::vector<std::int64_t> nearest;    ///< linear index (x fastest) of that site, -1 without sites
};

/// Sites are the cells with `site[i] != 0`; `site.size()` must be nx * ny * nz (all positive).
[[nodiscard]] DistanceTransform exactDistanceTransform(int nx, int ny, int nz, const std::vector<char>& site);

}  // namespace graspmap

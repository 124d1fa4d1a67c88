#pragma once
// Hand-built maps for tests: the nearest-valid-voxel table as the generator writes it, so that a
// test map passes GraspMap::validate.

#include <cmath>
#include <vector>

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

}  // namespace graspmap::test

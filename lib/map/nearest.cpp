#include "graspmap/map/nearest.hpp"

#include <limits>
#include <utility>

#include "graspmap/core/distance_transform.hpp"
#include "graspmap/core/error.hpp"

namespace graspmap::map {

namespace {

constexpr std::int64_t kNone = -1;

void checkInput(const GridDims& dims, const std::vector<char>& valid) {
  if (dims.nx <= 0 || dims.ny <= 0 || dims.nz <= 0) throw InputError("grid dimensions must be positive");
  if (valid.size() != dims.size()) throw InputError("valid mask size does not match the grid");
}

}  // namespace

NearestTable nearestValidEdt(const GridDims& dims, const std::vector<char>& valid) {
  checkInput(dims, valid);
  DistanceTransform t = exactDistanceTransform(dims.nx, dims.ny, dims.nz, valid);
  return {std::move(t.nearest), std::move(t.distance2)};
}

NearestTable nearestValidBrute(const GridDims& dims, const std::vector<char>& valid) {
  checkInput(dims, valid);
  const std::size_t N = dims.size();
  std::vector<std::size_t> sites;
  for (std::size_t i = 0; i < N; ++i)
    if (valid[i]) sites.push_back(i);
  NearestTable t;
  t.distance2.assign(N, kNone);
  t.nearest.assign(N, kNone);
  for (std::size_t i = 0; i < N; ++i) {
    const auto a = dims.ijk(i);
    std::int64_t best = std::numeric_limits<std::int64_t>::max();
    for (const auto s : sites) {
      const auto b = dims.ijk(s);
      const std::int64_t dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
      const std::int64_t d = dx * dx + dy * dy + dz * dz;
      if (d < best) {
        best = d;
        t.nearest[i] = static_cast<std::int64_t>(s);
      }
    }
    if (!sites.empty()) t.distance2[i] = best;
  }
  return t;
}

}  // namespace graspmap::map

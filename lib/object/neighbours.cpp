#include "graspmap/object/neighbours.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "graspmap/core/error.hpp"
#include "graspmap/core/format.hpp"

namespace graspmap::object {

namespace {
std::uint64_t cellKey(std::int64_t i, std::int64_t j, std::int64_t k) {
  const auto m = [](std::int64_t v) { return static_cast<std::uint64_t>(v + (1ll << 20)) & 0x1FFFFFull; };
  return (m(i) << 42) | (m(j) << 21) | m(k);
}
}  // namespace

NeighbourGraph buildNeighbourGraph(const std::vector<Eigen::Vector3d>& points, double radius) {
  if (!(radius > 0.0) || !std::isfinite(radius))
    throw InputError("neighbour radius = " + numberText(radius) + ": must be > 0");
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> cells;
  auto coord = [&](const Eigen::Vector3d& p) {
    return std::array<std::int64_t, 3>{static_cast<std::int64_t>(std::floor(p.x() / radius)),
                                       static_cast<std::int64_t>(std::floor(p.y() / radius)),
                                       static_cast<std::int64_t>(std::floor(p.z() / radius))};
  };
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto c = coord(points[i]);
    cells[cellKey(c[0], c[1], c[2])].push_back(static_cast<std::uint32_t>(i));
  }
  NeighbourGraph g;
  g.radius = radius;
  g.offsets.reserve(points.size() + 1);
  g.offsets.push_back(0);
  const double r2 = radius * radius;
  std::vector<std::uint32_t> nb;
  for (std::size_t i = 0; i < points.size(); ++i) {
    nb.clear();
    const auto c = coord(points[i]);
    for (int di = -1; di <= 1; ++di)
      for (int dj = -1; dj <= 1; ++dj)
        for (int dk = -1; dk <= 1; ++dk) {
          auto it = cells.find(cellKey(c[0] + di, c[1] + dj, c[2] + dk));
          if (it == cells.end()) continue;
          for (auto j : it->second)
            if (j != i && (points[j] - points[i]).squaredNorm() < r2) nb.push_back(j);
        }
    std::sort(nb.begin(), nb.end());
    g.ids.insert(g.ids.end(), nb.begin(), nb.end());
    g.offsets.push_back(static_cast<std::uint32_t>(g.ids.size()));
  }
  return g;
}

double defaultNeighbourRadius(const std::vector<Eigen::Vector3d>& points) {
  if (points.size() < 2) return 1e-3;
  // Nearest-neighbour distances through a coarse grid: cell from the bounding box density.
  Eigen::AlignedBox3d box;
  for (const auto& p : points) box.extend(p);
  const double vol_side = std::max(box.sizes().maxCoeff(), 1e-6);
  double cell = vol_side / std::cbrt(static_cast<double>(points.size()));
  for (int attempt = 0; attempt < 8; ++attempt, cell *= 2.0) {
    const NeighbourGraph g = buildNeighbourGraph(points, cell);
    std::vector<double> nn;
    nn.reserve(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
      double best = std::numeric_limits<double>::infinity();
      for (auto k = g.offsets[i]; k < g.offsets[i + 1]; ++k) best = std::min(best, (points[g.ids[k]] - points[i]).norm());
      if (std::isfinite(best)) nn.push_back(best);
    }
    if (nn.size() * 10 < points.size() * 9) continue;  // too many isolated points: widen
    std::nth_element(nn.begin(), nn.begin() + static_cast<std::ptrdiff_t>(nn.size() / 2), nn.end());
    return 2.0 * nn[nn.size() / 2];
  }
  return cell;
}

std::uint32_t nearestPoint(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& p) {
  std::uint32_t best = 0;
  double bd = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double d = (points[i] - p).squaredNorm();
    if (d < bd) {
      bd = d;
      best = static_cast<std::uint32_t>(i);
    }
  }
  return best;
}

}  // namespace graspmap::object

#pragma once
/// Neighbour graph of surface samples (the graph the contact regions grow over).

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace graspmap::object {

/// Compressed adjacency: neighbours of sample i are ids[offsets[i] .. offsets[i+1]), ascending.
struct NeighbourGraph {
  double radius = 0.0;
  std::vector<std::uint32_t> offsets;
  std::vector<std::uint32_t> ids;
  [[nodiscard]] std::size_t size() const { return offsets.empty() ? 0 : offsets.size() - 1; }
};

/// All pairs closer than `radius` (hash grid of cell `radius`). Deterministic.
[[nodiscard]] NeighbourGraph buildNeighbourGraph(const std::vector<Eigen::Vector3d>& points, double radius);

/// 2 x the median nearest-neighbour distance: connects a Poisson-disk sample set.
[[nodiscard]] double defaultNeighbourRadius(const std::vector<Eigen::Vector3d>& points);

/// Index of the point nearest to p (lowest index on ties); points must not be empty.
[[nodiscard]] std::uint32_t nearestPoint(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& p);

}  // namespace graspmap::object

#pragma once
/// The reach stage's tables (private to lib/generate): the fingertip cells a rotated workspace
/// touches, as bit rows of a window around the voxel centre, and a workspace's voxels as a
/// summed-volume table that classifies a box of the hand frame (docs/map-generation.md, "Reachable
/// samples").

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "graspmap/hand/workspace.hpp"

namespace graspmap::generate::pose {

/// Per orientation and finger: the cells touched by the rotated workspace, as 64-bit masks over x
/// within rows (z, y) of a window of (2 window_radius + 1)^3 cells around the voxel centre
/// (EvaluatorTables::workspace_rows).
struct RowBits {
  std::uint32_t word;    ///< ((dz + radius) * width + (dy + radius)) * words + x word, in the window
  std::int16_t x0;       ///< dx of bit 0, in cells
  std::int8_t dy, dz;    ///< the row's offsets from the voxel centre's cell corner, in cells
  std::uint64_t mask;    ///< the cells of the row the rotated workspace touches
  std::uint64_t inside;  ///< the cells of mask that lie inside the workspace whole: no sample test
};

/// A finger's workspace voxels as a summed-volume table: whether an axis-aligned box of the hand
/// frame meets no occupied voxel, or lies in occupied voxels only (the voxels FingertipWorkspace::
/// contains indexes, found the same way: floor(p / resolution)).
class OccupancyBoxes {
 public:
  enum class Box { Empty, Partial, Full };
  explicit OccupancyBoxes(const hand::FingertipWorkspace& workspace);
  /// Every point p of [lo, hi] (hand frame, m) has floor(p / resolution) in the voxel box [a, b]:
  /// Empty when none of its voxels is occupied, Full when all are (and lie in the grid), else
  /// Partial.
  [[nodiscard]] Box classify(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) const;

 private:
  [[nodiscard]] std::size_t at(std::int64_t x, std::int64_t y, std::int64_t z) const {
    return static_cast<std::size_t>((z * (n_[1] + 1) + y) * (n_[0] + 1) + x);
  }
  double inv_;                                         ///< 1 / resolution, 1/m
  std::int64_t lo_[3] = {0, 0, 0}, n_[3] = {0, 0, 0};  ///< the grid's first voxel index and size
  std::vector<std::int64_t> sum_;                      ///< (n + 1)^3 prefix counts
};

}  // namespace graspmap::generate::pose

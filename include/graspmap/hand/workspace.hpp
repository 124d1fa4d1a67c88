#pragma once
/// Fingertip workspace Phi of one finger (paper Sec. II): the fingertip centres reachable within
/// the joint limits, sampled from joint space, as an OctoMap OcTree and a flat occupancy grid.

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "graspmap/hand/hand_model.hpp"

namespace graspmap::hand {

struct WorkspaceOptions {
  double resolution = 0.003;  ///< m, voxel edge (OctoMap resolution)
  /// Largest fingertip displacement between neighbouring joint samples, as a fraction of the
  /// resolution; the joint grid is refined until it holds.
  double step_fraction = 0.5;
  void validate() const;
};

class FingertipWorkspace {
 public:
  FingertipWorkspace() = default;
  /// Voxel containing p (hand frame) is reachable. Inline: the hot path of map generation.
  [[nodiscard]] bool contains(const Eigen::Vector3d& p) const {
    if (res_ <= 0.0) return false;
    const double inv = 1.0 / res_;
    const double x = std::floor(p.x() * inv) - static_cast<double>(lo_[0]);
    const double y = std::floor(p.y() * inv) - static_cast<double>(lo_[1]);
    const double z = std::floor(p.z() * inv) - static_cast<double>(lo_[2]);
    // NaN compares false: not contained.
    if (!(x >= 0.0 && y >= 0.0 && z >= 0.0 && x < static_cast<double>(dims_[0]) && y < static_cast<double>(dims_[1]) &&
          z < static_cast<double>(dims_[2]))) {
      return false;
    }
    const auto i = static_cast<std::size_t>(x), j = static_cast<std::size_t>(y), k = static_cast<std::size_t>(z);
    const std::size_t c = (k * static_cast<std::size_t>(dims_[1]) + j) * static_cast<std::size_t>(dims_[0]) + i;
    return ((bits_[c >> 6] >> (c & 63)) & 1) != 0;
  }
  /// Joint values of the joint-grid sample whose fingertip lies nearest the centre of p's voxel
  /// (a start for inverse kinematics); false (q untouched) when p's voxel is not reachable.
  bool seed(const Eigen::Vector3d& p, Eigen::VectorXd& q) const;
  /// The index of seed()'s seed for p among the occupiedVoxels() seeds, -1 where p is not contained.
  [[nodiscard]] std::ptrdiff_t seedIndex(const Eigen::Vector3d& p) const;
  /// The dofs joint values of seed `index` (0 <= index < occupiedVoxels()).
  [[nodiscard]] const double* seedValues(std::size_t index) const {
    return seeds_.data() + index * static_cast<std::size_t>(dofs_);
  }
  /// Some reachable voxel lies within `margin` of p.
  [[nodiscard]] bool containsWithin(const Eigen::Vector3d& p, double margin) const;
  [[nodiscard]] std::size_t occupiedVoxels() const { return occupied_; }
  [[nodiscard]] double volume() const;  ///< m^3
  [[nodiscard]] double resolution() const { return res_; }
  [[nodiscard]] std::size_t jointSamples() const { return samples_; }
  /// Centres of the occupied voxels (hand frame), in grid order.
  [[nodiscard]] std::vector<Eigen::Vector3d> occupiedCentres() const;
  /// Axis-aligned bounds of the occupied voxels.
  [[nodiscard]] Eigen::Vector3d boundsMin() const;
  [[nodiscard]] Eigen::Vector3d boundsMax() const;
  /// The same voxels as an OctoMap OcTree in binary form (.bt), for octovis.
  [[nodiscard]] std::string octreeBinary() const;

  friend FingertipWorkspace computeWorkspace(const Finger&, const WorkspaceOptions&);

 private:
  [[nodiscard]] bool voxel(std::int64_t i, std::int64_t j, std::int64_t k) const;
  double res_ = 0.0;
  Eigen::Matrix<std::int64_t, 3, 1> lo_ = Eigen::Matrix<std::int64_t, 3, 1>::Zero();  ///< voxel index of grid corner
  Eigen::Matrix<std::int64_t, 3, 1> dims_ = Eigen::Matrix<std::int64_t, 3, 1>::Zero();
  std::vector<std::uint8_t> grid_;
  /// The occupancy again, a bit per cell (8 times smaller than grid_: the reach stage's lookups
  /// stay in cache), and per 64-bit word the occupied cells before it.
  std::vector<std::uint64_t> bits_;
  std::vector<std::uint32_t> rank_;
  std::vector<double> seeds_;  ///< dofs values per occupied cell, in grid order
  int dofs_ = 0;
  std::size_t occupied_ = 0;
  std::size_t samples_ = 0;
};

/// Samples the actuated joint box on a regular grid fine enough that neighbouring samples move
/// the fingertip by at most step_fraction * resolution, and marks the voxel of every sample.
/// Voxels are aligned with OctoMap's key grid (boundaries at multiples of the resolution).
[[nodiscard]] FingertipWorkspace computeWorkspace(const Finger& finger, const WorkspaceOptions& options);

/// Number of occupied leaves of a .bt OcTree (to check a written file).
[[nodiscard]] std::size_t countOctreeLeaves(const std::string& bt_bytes);
/// Whether the .bt OcTree marks p occupied.
[[nodiscard]] bool octreeOccupied(const std::string& bt_bytes, const Eigen::Vector3d& p);

}  // namespace graspmap::hand

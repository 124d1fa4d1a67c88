#pragma once
/// Arm reachability map (docs/arm.md, "Reachability map"): the base frame cut into voxels, the
/// hand orientations into bins (a super-Fibonacci set on SO(3)); per (voxel, bin) cell, the
/// fraction of test poses in the cell that inverse kinematics solves within the joint limits.
/// Built by forward-kinematics sampling (which cells the hand reaches at all, and a configuration
/// that reaches each) followed by IK verification of the cell's test poses from that
/// configuration, after Zacharias et al.'s capability maps. Cells no sample reaches stay 0: the map
/// under-approximates (measured in docs/arm.md). Versioned, checksummed file; Eigen and the map
/// library only, so that the runtime can read it and look poses up in constant time.

#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "graspmap/arm/arm.hpp"
#include "graspmap/map/grid.hpp"

namespace graspmap::arm {

inline constexpr std::uint32_t kReachFormatVersion = 1;

struct ReachOptions {
  double resolution = 0.08;         ///< voxel edge, m
  int orientations = 128;           ///< orientation bins (super-Fibonacci)
  std::size_t samples = 2'000'000;  ///< forward-kinematics samples
  int checks = 4;                   ///< IK test poses per reached cell (the centre first)
  std::uint64_t seed = 1;
  int threads = 0;  ///< 0: the hardware's; the map does not depend on it
  /// Throws InputError naming the field, value and rule.
  void validate() const;
};

struct ReachMap {
  Arm arm;                                           ///< the chain and mount it was built for
  /// The first moving joint turns the rest of the arm about the base z axis without limits (the
  /// Gen3's joint 1): reachability is then the same on every vertical half-plane through z, and the
  /// map is stored in the radial frame only, after RM4D (Rudorfer et al.): voxels over (r, z) with
  /// dims (nr, 1, nz) and origin (0, -resolution / 2, z0), orientations relative to the radial frame.
  bool axial = false;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  ///< corner of voxel (0, 0, 0), base frame, m
  double resolution = 0.08;
  map::GridDims dims;
  std::vector<Eigen::Quaterniond> bins;
  /// Per cell (voxel-major: cell = voxel * bins + bin): solved checks / checks, times 255.
  std::vector<std::uint8_t> value;
  std::vector<std::pair<std::string, std::string>> provenance;

  /// The orientation bin nearest to q (largest |<q, b>|), O(bins).
  [[nodiscard]] std::size_t binOf(const Eigen::Quaterniond& q) const;
  /// The cell fraction in [0, 1] of a hand pose in the base frame; 0 outside the grid. Constant
  /// time in the map's size (one rotation about z in the axial form, then the voxel and the bin).
  [[nodiscard]] double lookup(const Eigen::Isometry3d& hand_in_base) const;
  [[nodiscard]] Eigen::Vector3d voxelCenter(std::size_t voxel) const;  ///< in the radial frame when axial
  /// The pose in the frame the cells are stored in: the base frame, or (axial) the base frame
  /// turned about z so that the pose lies on the +x half-plane; `angle` is that turn (rad).
  [[nodiscard]] Eigen::Isometry3d cellFrame(const Eigen::Isometry3d& hand_in_base, double* angle = nullptr) const;
  [[nodiscard]] std::size_t reachedCells() const;  ///< value > 0
  bool operator==(const ReachMap& o) const;
};

struct ReachStats {
  std::size_t samples = 0, cells = 0, sampled_cells = 0, reached_cells = 0, checks = 0, solved = 0;
};

/// True when the first moving joint is continuous (or spans at least 2 pi) about the base z axis
/// through the base origin, with only fixed joints before it.
[[nodiscard]] bool isAxial(const Arm& arm);

/// Builds the map (axial when isAxial(arm)); `progress(done, total)` is called now and then.
[[nodiscard]] ReachMap buildReachMap(const Arm& arm, const ReachOptions& options, ReachStats* stats = nullptr,
                                     const std::function<void(std::size_t, std::size_t)>& progress = {});

/// Deterministic bytes (the same map gives the same bytes).
[[nodiscard]] std::string serializeReachMap(const ReachMap& m);
/// Checks magic, version, size and checksum, then every field; InputError naming `source`.
[[nodiscard]] ReachMap parseReachMap(const std::string& bytes, const std::string& source);
[[nodiscard]] ReachMap loadReachMap(const std::string& path);

}  // namespace graspmap::arm

#pragma once
/// Map generation (DESIGN.md section 3 steps 4-6): voxelised search of hand poses with
/// force-closure precision grasps, their quality, reachable ICR sizes and q_goal.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "graspmap/hand/hand_model.hpp"
#include "graspmap/map/map_file.hpp"
#include "graspmap/object/object_model.hpp"

namespace graspmap::generate {

struct GenerateOptions {
  double sigma = 0.02;             ///< voxel edge (m)
  int orientations = 64;           ///< hand orientations per voxel (super-Fibonacci set)
  double mu = 0.5;
  int edges = 8;
  double quality_fraction = 0.5;   ///< q of the reachable ICR
  std::vector<std::string> fingers{"thumb", "index", "middle"};
  double workspace_resolution = 0.004;  ///< m
  double sdf_resolution = 0.004;        ///< collision distance field (m)
  int prototype_tries = 16;
  int prototype_rounds = 1;
  int prototype_candidates = 8;
  int threads = 0;                 ///< 0: all cores
  std::uint64_t seed = 1;
  /// Throws InputError naming the option and the rule.
  void validate() const;
};

struct GenerateStats {
  std::size_t voxels = 0;
  std::size_t voxels_near = 0;        ///< voxels within the hand's reach of the object
  std::size_t valid_voxels = 0;
  std::size_t poses_evaluated = 0;    ///< hand poses examined (voxels near the object x orientations)
  std::size_t poses_palm_collision = 0;
  std::size_t poses_unreachable = 0;  ///< some finger reaches no surface sample
  std::size_t poses_no_fc = 0;        ///< prototype search found no force-closure grasp
  std::size_t poses_link_collision = 0;
  std::size_t poses_ik_failed = 0;
  std::size_t poses_valid = 0;
  double seconds = 0.0;
};

/// Called from one thread at a time with (voxels done, voxels total).
using Progress = std::function<void(std::size_t, std::size_t)>;

/// Deterministic: the map is a pure function of (object, hand, options) whatever the thread
/// count. `provenance` entries are appended to the map's provenance after the parameters.
[[nodiscard]] map::GraspMap generateMap(const object::ObjectModel& object, const hand::HandModel& hand,
                                        const GenerateOptions& options, GenerateStats& stats,
                                        const Progress& progress = {},
                                        const std::vector<std::pair<std::string, std::string>>& provenance = {});

}  // namespace graspmap::generate

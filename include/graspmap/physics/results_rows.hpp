#pragma once
/// What `graspmap physics` writes per checked pose (docs/physics.md): the .gphys record, the CSV
/// line (`--csv`) and the JSON object (`--json`) of one pose at one friction value. Beside the check
/// they describe because they read GraspCheckResult; the pose selection they follow is
/// io/pose_selection.hpp (maptools, light).

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "graspmap/core/json.hpp"
#include "graspmap/map/map_file.hpp"
#include "graspmap/map/physics_results.hpp"
#include "graspmap/physics/grasp_check.hpp"
#include "graspmap/physics/robustness.hpp"

namespace graspmap::physics {

/// The map's side of one row: which pose, where, and at which friction it was checked.
struct PoseRow {
  std::size_t pose = 0;            ///< index in the map's pose list
  std::size_t voxel = 0;           ///< its voxel
  double epsilon = 0.0;            ///< the map's epsilon of the pose
  std::uint64_t ricr_samples = 0;  ///< surface samples of its reachable ICR, all fingers
  double mu = 0.0;                 ///< friction of this check
};

/// The row's map side from the map itself (voxel from `voxel_of`, io::poseVoxels).
[[nodiscard]] PoseRow poseRow(const map::GraspMap& map, const std::vector<std::size_t>& voxel_of, std::size_t pose,
                              double mu);

/// The .gphys record of a check (contacts capped at 65535; lengths as float), with the robustness
/// counts when `robust` is given.
[[nodiscard]] map::PhysicsPoseResult physicsRecord(std::size_t pose, const GraspCheckResult& result,
                                                   const RobustnessResult* robust = nullptr);

/// The CSV header line (with its newline); `torque` adds the torque test's columns, `robust` the
/// robustness columns (robustness_trials, robustness_held, robustness) at the end.
[[nodiscard]] std::string physicsCsvHeader(bool torque, bool robust = false);

/// One CSV line (with its newline), the columns of physicsCsvHeader(torque, robust != nullptr):
/// numbers as %.6g, mu as numberText, the reasons quoted.
[[nodiscard]] std::string physicsCsvRow(const PoseRow& row, const GraspCheckResult& result, bool torque,
                                        const RobustnessResult* robust = nullptr);

/// One pose's JSON object: pose, voxel, epsilon, pass, failure, reason, ..., pushes (and with
/// `torque`: torque_pass, torque_reason, torques; with `robust`: robustness {trials, held,
/// fraction, failures by name}).
[[nodiscard]] json::Object physicsJsonRow(const PoseRow& row, const GraspCheckResult& result, bool torque,
                                          const RobustnessResult* robust = nullptr);

}  // namespace graspmap::physics

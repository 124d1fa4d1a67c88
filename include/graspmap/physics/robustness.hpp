#pragma once
/// Robustness of a stored grasp (docs/physics.md "Robustness"): the fraction of K executions from
/// perturbed hand poses that still hold. Each execution runs the stored plan blind: the same q_goal,
/// the same squeeze directions in the hand frame, the hand placed off by a rigid motion drawn from a
/// seeded distribution (a translation uniform in the ball of radius max_translation and a rotation
/// about the tool centre point, uniform axis, angle uniform in [0, max_rotation]). Such an execution
/// is not gated at q_goal (fingers that meet the object early stop there, as a real hand's would);
/// the pre-grasp and the start gate apply as to any check, so a hand moved into the object fails.
/// The draws depend on (seed, pose index, trial) only: the same for any thread count, shard or
/// selection.

#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "graspmap/physics/grasp_check.hpp"

namespace graspmap::physics {

struct RobustnessOptions {
  int trials = 8;                          ///< K, executions per pose (1 to 255)
  double max_translation = 0.002;          ///< m, radius of the translation ball
  double max_rotation = 0.05235987755983;  ///< rad (3 deg), largest rotation about the TCP
  std::uint64_t seed = 1;
  /// Throws InputError naming the option (--robustness-trials = 0: must be 1 to 255, ...).
  void validate() const;
};

/// One execution's error: the hand moved by `translation` (object frame) after turning by `angle`
/// about `axis` (unit, object frame) through the hand's TCP.
struct Perturbation {
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();  ///< m
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
  double angle = 0.0;  ///< rad, in [0, max_rotation]
};

/// The draw of trial `trial` of pose `pose` (splitmix64 of seed, pose and trial).
[[nodiscard]] Perturbation drawPerturbation(const RobustnessOptions& options, std::size_t pose, int trial);

/// `pose` executed with the error `p`: the hand pose moved (rotation about the TCP `tcp_hand`, given
/// in the hand frame, then the translation), the contact normals turned with the hand (the squeeze
/// keeps its hand-frame direction), q_goal unchanged, not gated at q_goal.
[[nodiscard]] GraspPose perturbedPose(const GraspPose& pose, const Eigen::Vector3d& tcp_hand, const Perturbation& p);

/// One pose's executions.
struct RobustnessResult {
  int trials = 0, held = 0;
  std::vector<Failure> failures;  ///< per trial, Failure::None when it held
  long steps = 0;                 ///< MuJoCo steps of all trials
  [[nodiscard]] double fraction() const { return trials > 0 ? static_cast<double>(held) / trials : 0.0; }
};

/// The K executions of every pose (`pose_ids[i]` is poses[i]'s index in the map, the draws' key),
/// with `threads` threads; the same results for any thread count. `progress(done, total)` counts
/// executions.
[[nodiscard]] std::vector<RobustnessResult> checkRobustness(
    const Scene& scene, const std::vector<GraspPose>& poses, const std::vector<std::size_t>& pose_ids,
    const RobustnessOptions& options, int threads, const std::function<void(std::size_t, std::size_t)>& progress = {});

}  // namespace graspmap::physics

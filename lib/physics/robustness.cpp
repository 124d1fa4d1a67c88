// Robustness of a stored grasp: K executions from perturbed hand poses (include/graspmap/physics/robustness.hpp).
#include "graspmap/physics/robustness.hpp"

#include <cmath>
#include <string>

#include "graspmap/core/error.hpp"
#include "graspmap/core/format.hpp"
#include "graspmap/core/random.hpp"

namespace graspmap::physics {

void RobustnessOptions::validate() const {
  if (trials < 1 || trials > 255)
    throw InputError("--robustness-trials = " + std::to_string(trials) + ": must be 1 to 255");
  if (!(max_translation >= 0.0) || !std::isfinite(max_translation) || max_translation > 0.05) {
    throw InputError("--perturb-position = " + numberText(max_translation) + ": must be 0 to 0.05 m");
  }
  if (!(max_rotation >= 0.0) || !std::isfinite(max_rotation) || max_rotation > M_PI / 4) {
    throw InputError("--perturb-angle = " + numberText(max_rotation * 180.0 / M_PI) + ": must be 0 to 45 deg");
  }
}

Perturbation drawPerturbation(const RobustnessOptions& options, std::size_t pose, int trial) {
  // A key per (seed, pose, trial): three splitmix64 rounds, each folding in the next part.
  SplitMix64 key(options.seed);
  SplitMix64 key_pose(key.next() ^ (0x9E3779B97F4A7C15ull * (static_cast<std::uint64_t>(pose) + 1)));
  SplitMix64 rng(key_pose.next() ^ (0xC2B2AE3D27D4EB4Full * (static_cast<std::uint64_t>(trial) + 1)));
  auto direction = [&rng] {
    for (;;) {  // a normal triple, normalised: uniform on the sphere
      const Eigen::Vector3d v(rng.normal(), rng.normal(), rng.normal());
      const double n = v.norm();
      if (n > 1e-9) return Eigen::Vector3d(v / n);
    }
  };
  Perturbation p;
  const Eigen::Vector3d t_dir = direction();
  p.translation = options.max_translation * std::cbrt(rng.uniform()) * t_dir;  // uniform in the ball
  p.axis = direction();
  p.angle = options.max_rotation * rng.uniform();
  return p;
}

GraspPose perturbedPose(const GraspPose& pose, const Eigen::Vector3d& tcp_hand, const Perturbation& p) {
  GraspPose out = pose;
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(p.angle, p.axis).toRotationMatrix();
  const Eigen::Vector3d tcp = pose.hand_pose * tcp_hand;  // object frame
  Eigen::Isometry3d moved = Eigen::Isometry3d::Identity();
  moved.linear() = turn * pose.hand_pose.linear();
  moved.translation() = tcp + turn * (pose.hand_pose.translation() - tcp) + p.translation;
  out.hand_pose = moved;
  for (Eigen::Vector3d& n : out.contact_normal) n = turn * n;
  out.gate_goal = false;
  return out;
}

std::vector<RobustnessResult> checkRobustness(const Scene& scene, const std::vector<GraspPose>& poses,
                                              const std::vector<std::size_t>& pose_ids,
                                              const RobustnessOptions& options, int threads,
                                              const std::function<void(std::size_t, std::size_t)>& progress) {
  options.validate();
  if (pose_ids.size() != poses.size()) throw std::logic_error("checkRobustness: one pose index per pose");
  const auto k = static_cast<std::size_t>(options.trials);
  std::vector<GraspPose> runs;
  runs.reserve(poses.size() * k);
  for (std::size_t i = 0; i < poses.size(); ++i) {
    for (int t = 0; t < options.trials; ++t)
      runs.push_back(perturbedPose(poses[i], scene.hand().tcp, drawPerturbation(options, pose_ids[i], t)));
  }
  const std::vector<GraspCheckResult> rs = checkGrasps(scene, runs, threads, progress);
  std::vector<RobustnessResult> out(poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    RobustnessResult& r = out[i];
    r.trials = options.trials;
    for (std::size_t t = 0; t < k; ++t) {
      const GraspCheckResult& c = rs[i * k + t];
      r.held += c.pass ? 1 : 0;
      r.failures.push_back(c.failure);
      r.steps += c.steps;
    }
  }
  return out;
}

}  // namespace graspmap::physics

#pragma once
/// Replay scripts (YAML) and replay outputs: trajectory CSV and an SVG plot.

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "graspmap/sim/script.hpp"

namespace graspmap::io {

/// Where the object stands for the arm (docs/arm.md, "Scenes"): the object frame in the arm's base
/// frame, and the reach filter's threshold.
struct Scene {
  std::string description;
  Eigen::Isometry3d object_in_base = Eigen::Isometry3d::Identity();
  double min_fraction = 0.5;
};

/// Scene YAML: `description` (optional), `object_in_base: {position: [x, y, z], orientation: [qw,
/// qx, qy, qz]}` (required; the quaternion of unit norm within 1e-6), `reach_min_fraction` (optional,
/// [0, 1]). Strict keys; errors name the file, the line and the field.
[[nodiscard]] Scene parseScene(const std::string& text, const std::string& source);

/// Strict keys; errors name the file, the line and the field.
[[nodiscard]] sim::ReplayScript parseReplayScript(const std::string& text, const std::string& source);

/// Header `t,x,y,z,qw,qx,qy,qz,zone,alpha,vux,vuy,vuz,vrx,vry,vrz,target,lambda,wx,wy,wz,blocked`, one
/// row per step: x,y,z the TCP, q the hand orientation, wx,wy,wz the hand base (wrist) position,
/// blocked 1 when the step's motion was not taken (contact with the object).
[[nodiscard]] std::string trajectoryCsv(const std::vector<sim::StepRecord>& trace);

/// Top view of the TCP path with the zones around p_cm and the target, alpha and the distance to
/// p_cm over time.
[[nodiscard]] std::string trajectorySvg(const std::vector<sim::StepRecord>& trace, const Eigen::Vector3d& p_cm,
                                        const fixture::FixtureConfig& zones, const Eigen::Vector3d* target_tcp);

/// The same, each written atomically to `path`.
void writeTrajectoryCsv(const std::vector<sim::StepRecord>& trace, const std::string& path);
void writeTrajectorySvg(const std::vector<sim::StepRecord>& trace, const Eigen::Vector3d& p_cm,
                        const fixture::FixtureConfig& zones, const Eigen::Vector3d* target_tcp,
                        const std::string& path);

}  // namespace graspmap::io

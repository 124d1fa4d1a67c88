#pragma once
/// A replay script (docs/runtime.md): start pose, condition, mapping and either timed velocity
/// commands with a trigger time or a simulated operator.

#include <Eigen/Geometry>
#include <optional>
#include <vector>

#include "graspmap/sim/sim.hpp"

namespace graspmap::sim {

struct TimedCommand {
  double t = 0.0;                                  ///< s, from this time on
  Eigen::Vector3d v = Eigen::Vector3d::Zero();     ///< m/s, object frame
};

struct ReplayScript {
  Eigen::Vector3d start_position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond start_orientation = Eigen::Quaterniond::Identity();
  Condition condition = Condition::TriggerWhenFar;
  Mapping mapping = Mapping::Undistorted;
  std::optional<double> d1, d2, d3;
  double time_limit = 20.0;
  std::vector<TimedCommand> commands;  ///< ascending t; empty when an operator drives
  std::optional<double> trigger;       ///< s
  std::optional<OperatorModel> op;
};

/// Piecewise-constant command operator from the script (trigger pressed from `trigger` on).
[[nodiscard]] Operator scriptedOperator(const ReplayScript& s);

}  // namespace graspmap::sim

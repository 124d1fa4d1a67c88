#pragma once
/// Kinematic hand simulation at 1 kHz driven by a user command (scripted or a simulated operator)
/// through the virtual fixture (paper Sec. IV). Object frame of the map; SI units.

#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "graspmap/fixture/fixture.hpp"
#include "graspmap/map/map_file.hpp"

namespace graspmap::sim {

enum class Condition { Manual, TriggerWhenNear, TriggerWhenFar };
enum class Mapping { Undistorted, Distorted };
[[nodiscard]] const char* toString(Condition c);
[[nodiscard]] const char* toString(Mapping m);

/// Eq. 12: v' = M v with diagonal 1 and off-diagonal +-gamma, each sign chosen so that its term
/// pushes away from the goal along its axis, then rescaled to |v| (magnitude kept).
[[nodiscard]] Eigen::Vector3d distort(const Eigen::Vector3d& v, const Eigen::Vector3d& to_goal, double gamma = 0.3) noexcept;

struct SimConfig {
  Condition condition = Condition::TriggerWhenFar;
  Mapping mapping = Mapping::Undistorted;
  fixture::FixtureConfig fixture;
  double dt = 0.001;             ///< s (1 kHz)
  double selector_period = 0.01; ///< s (100 Hz)
  double time_limit = 20.0;      ///< s
  double near_distance = 0.05;   ///< trigger-when-near / manual: surface distance (m)
  double far_distance = 0.13;    ///< trigger-when-far: surface distance (m)
  double auto_speed = 0.1;       ///< m/s of the autonomous motion after the trigger
  double finger_speed = 1.0;     ///< rad/s of the fingers closing to q_goal
};

struct StepRecord {
  double t;
  Eigen::Vector3d p;
  Eigen::Quaterniond q;
  fixture::Zone zone;
  double alpha;
  Eigen::Vector3d v_user, v_res;
  std::int64_t target;  ///< pose index, -1 none
  double lambda;
};

struct Metrics {
  bool success = false;
  double time_to_complete = 0.0;  ///< s: manual: until the trigger; assisted: until the target voxel is reached
  double path_length = 0.0;       ///< m of translation until then
  double triggered_at = -1.0;     ///< s, -1 when never
  double epsilon = 0.0;           ///< target pose's quality (assisted)
  std::int64_t target_pose = -1;
  double grasp_closed_at = -1.0;  ///< s: the fingers reached q_goal (assisted), -1 when never
  std::vector<float> q_goal;      ///< the target pose's finger configuration
  std::string failure;
};

/// What drives the user command: returns (v_user, trigger pressed) for time t and the state seen.
struct OperatorInput {
  double t;
  Eigen::Vector3d p;
  bool trigger_allowed;  ///< the object "turns green"
};
using Operator = std::function<std::pair<Eigen::Vector3d, bool>(const OperatorInput&)>;

/// Runs one trial from (p0, q0). Records every step in `trace` when given.
[[nodiscard]] Metrics simulate(const map::GraspMap& map, const SimConfig& config, const Eigen::Vector3d& p0,
                               const Eigen::Quaterniond& q0, const Operator& op, std::vector<StepRecord>* trace = nullptr);

/// Distance from p to the object's surface samples stored in the map (m).
[[nodiscard]] double surfaceDistance(const map::GraspMap& map, const Eigen::Vector3d& p);

/// Simulated operator (docs/runtime.md): aims at the object centre, speed limited to v_max and
/// slowing within `slow_radius`, reacts to what it saw `delay` s ago, Gaussian direction noise of
/// `noise` (rad-ish, per axis) resampled every 0.1 s, presses the trigger `delay` s after it is allowed.
struct OperatorModel {
  double v_max = 0.05;
  double slow_radius = 0.08;
  double delay = 0.25;
  double noise = 0.25;
  std::uint64_t seed = 1;
};
[[nodiscard]] Operator makeOperator(const OperatorModel& model, const Eigen::Vector3d& goal);

}  // namespace graspmap::sim

#pragma once
/// Kinematic hand simulation at 1 kHz driven by a user command (scripted or a simulated operator)
/// through the virtual fixture (paper Sec. IV). Object frame of the map; SI units.
///
/// State: the hand's TCP (end-effector point, map.hand.tcp placed with the hand pose) and the hand
/// orientation. The TCP is what the user commands, the fixture measures (p_msr), the operator sees,
/// the trigger distance and the path length use; the hand base (wrist) position, in which map poses
/// and the proxy spheres are written, is derived: p_wrist = p_tcp - R tcp.

#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "graspmap/arm/reach.hpp"
#include "graspmap/fixture/fixture.hpp"
#include "graspmap/map/map_file.hpp"

namespace graspmap::sim {

enum class Condition { Manual, TriggerWhenNear, TriggerWhenFar };
enum class Mapping { Undistorted, Distorted };
[[nodiscard]] const char* toString(Condition c);
[[nodiscard]] const char* toString(Mapping m);

/// Eq. 12: v' = M v with diagonal 1 and off-diagonal +-gamma, each sign chosen so that its term
/// pushes away from the goal along its axis, then rescaled to |v| (magnitude kept).
[[nodiscard]] Eigen::Vector3d distort(const Eigen::Vector3d& v, const Eigen::Vector3d& to_goal,
                                      double gamma = 0.3) noexcept;

/// How the signs of Eq. 12 are read (docs/study.md, "The distortion's reading"). PerCommand (the
/// default, `distort`): re-chosen for every command from its signs and the TCP's side of the goal,
/// so that every off-diagonal term pushes away from the goal whatever the command (a nonlinear,
/// position-dependent field). Fixed (`fixedDistortion`): one constant matrix per trial, its signs
/// chosen once at the start so that a command straight towards the goal is pushed away on every
/// axis (a linear map: the reversed command is pushed the other way).
enum class DistortionReading : std::uint8_t { PerCommand, Fixed };
[[nodiscard]] const char* toString(DistortionReading r);

/// The Fixed reading's matrix: diagonal 1, M_ij = gamma away_i s_j with away_i = -sign(to_goal_i)
/// and s_j = sign(to_goal_j) (sign(0) = +1, as in `distort`). The command is M v rescaled to |v|.
[[nodiscard]] Eigen::Matrix3d fixedDistortion(const Eigen::Vector3d& to_goal, double gamma = 0.3) noexcept;

/// The arm that carries the hand (docs/arm.md): its reachability map (which holds the chain and the
/// mount), where the object stands in the arm's base frame, and whether the selector filters its
/// candidates by the arm's reach (paper Sec. V). The arm tracks the hand by IK at the selector's
/// rate (100 Hz) from its previous configuration within the joint limits; a hand motion the arm
/// cannot follow is not taken (counted in Metrics::arm_blocked). The trial fails when the arm
/// cannot reach the start pose, or, after the trigger, the target grasp (the paper's failure).
struct ArmSetup {
  const arm::ReachMap* reach = nullptr;  ///< not owned
  Eigen::Isometry3d object_in_base = Eigen::Isometry3d::Identity();
  bool reach_filter = true;
  double min_fraction = 0.5;  ///< the filter's threshold on the map's cell fraction
  /// With the filter: after this many consecutive 100 Hz checks at which the arm could not follow
  /// the hand towards the target (the fixture moving it, or after the trigger), the selector drops
  /// that target (TargetSelector::excludePose) and falls back to the next-best one.
  int retarget_after = 3;
  /// With the filter: it checks the path to each target from the arm's configuration, and drops
  /// targets the arm could not follow (above). False: it checks only the target pose (the reach map
  /// and IK of the target), as the first slice did.
  bool path_aware = true;
};

struct SimConfig {
  Condition condition = Condition::TriggerWhenFar;
  Mapping mapping = Mapping::Undistorted;
  DistortionReading distortion = DistortionReading::PerCommand;  ///< of the distorted mapping
  fixture::FixtureConfig fixture;
  double dt = 0.001;              ///< s (1 kHz)
  double selector_period = 0.01;  ///< s (100 Hz)
  double time_limit = 20.0;       ///< s
  /// Manual and trigger-when-near: the trigger is allowed within this distance of the surface (m).
  /// Trigger-when-far has no distance of its own: the buffer zone or closer, |p_tcp - p_cm| <=
  /// fixture.d1 + fixture.d2 (DESIGN.md section 4; the paper's 0.13 m is its d1 + d2).
  double near_distance = 0.05;
  double auto_speed = 0.1;    ///< m/s of the autonomous motion after the trigger
  double finger_speed = 1.0;  ///< rad/s of the fingers closing to q_goal
  /// Hand-object contact (map.hand.proxy_spheres against map.object samples): a motion step that
  /// would make a sphere penetrate deeper than this tolerance (m) is not taken (the hand stops at
  /// contact). Off: the hand passes through the object.
  bool check_collisions = true;
  double collision_tolerance = 0.001;
  /// The arm that carries the hand; none: the hand moves freely (the paper's tables without an arm).
  std::optional<ArmSetup> arm;
  /// Poses the selector may choose (fixture::TargetSelector::setPoseMask: 0 = skip, e.g. the poses
  /// that failed the physics check); not owned; nullptr: all.
  const std::vector<std::uint8_t>* pose_mask = nullptr;
};

/// The open hand's proxy spheres against the map's object surface samples (no mesh at runtime).
/// A sphere (centre c, radius r) collides when its nearest sample s lies inside it by more than the
/// tolerance (|c - s| < r - tol) or c lies on the inner side of s's tangent plane (n_s . (c - s) < 0:
/// the centre is inside the object). The nearest sample is found exactly on a uniform grid. Keeps a
/// reference to the map (which must outlive it).
class HandObjectCollision {
 public:
  explicit HandObjectCollision(const map::GraspMap& map, double tolerance = 0.001);
  /// Hand base (wrist) pose in the object frame. `ignore` (size = sphere count, or null): spheres to skip.
  [[nodiscard]] bool collides(const Eigen::Vector3d& wrist, const Eigen::Quaterniond& q,
                              const std::vector<std::uint8_t>* ignore = nullptr) const;
  /// Per sphere: 1 when it collides at this hand pose.
  [[nodiscard]] std::vector<std::uint8_t> collidingSpheres(const Eigen::Vector3d& wrist,
                                                           const Eigen::Quaterniond& q) const;
  [[nodiscard]] bool sphereCollides(const Eigen::Vector3d& c, double r) const;
  /// Distance from p to the nearest surface sample (infinity without samples); its index in *index.
  [[nodiscard]] double nearestSample(const Eigen::Vector3d& p, double max_distance, std::size_t* index) const;
  [[nodiscard]] std::size_t sphereCount() const { return spheres_.size(); }

 private:
  const map::GraspMap& map_;
  double tol_;
  std::vector<Eigen::Vector4d> spheres_;
  Eigen::AlignedBox3d box_;  // of the samples
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  double h_ = 0.01;
  int nx_ = 0, ny_ = 0, nz_ = 0;
  std::vector<std::uint32_t> cell_first_, cell_samples_;  // CSR
};

struct StepRecord {
  double t;
  Eigen::Vector3d p;      ///< the TCP
  Eigen::Quaterniond q;   ///< the hand orientation
  Eigen::Vector3d wrist;  ///< the hand base position (p - R tcp)
  bool blocked;           ///< this step's motion was not taken (it would have penetrated the object)
  fixture::Zone zone;
  double alpha;
  Eigen::Vector3d v_user, v_res;
  std::int64_t target;  ///< pose index, -1 none
  double lambda;
};

struct Metrics {
  bool success = false;
  double time_to_complete =
      0.0;                     ///< s: manual: until the trigger; assisted: until the TCP reaches the target TCP's voxel
  double path_length = 0.0;    ///< m of TCP translation until then
  double triggered_at = -1.0;  ///< s, -1 when never
  double epsilon = 0.0;        ///< target pose's quality (assisted)
  std::int64_t target_pose = -1;
  double grasp_closed_at = -1.0;  ///< s: the fingers reached q_goal (assisted), -1 when never
  std::vector<float> q_goal;      ///< the target pose's finger configuration
  std::string failure;
  std::int64_t collisions = 0;       ///< motion steps blocked at contact with the object
  double first_contact_time = -1.0;  ///< s of the first blocked step, -1 when never
  /// With an arm: 100 Hz checks at which the arm could not follow the hand (the motion was undone).
  std::int64_t arm_blocked = 0;
  /// With an arm: the trial failed because the arm cannot reach the target grasp (or the start):
  /// at the trigger, or, without the reach filter, when the arm stopped the hand on the way to a
  /// target that IK with restarts does not reach (failure: kArmCannotReachTarget, then the reason).
  bool arm_unreachable = false;
  /// With an arm and the reach filter: targets dropped because the arm could not follow the hand
  /// towards them (the selector fell back to the next-best candidate).
  std::int64_t arm_retargets = 0;
};

/// The failure text of a trial whose target grasp the arm cannot reach (Metrics::failure starts with it).
inline constexpr const char* kArmCannotReachTarget = "the arm cannot reach the target grasp";

/// What drives the user command: returns (v_user, trigger pressed) for time t and the state seen.
struct OperatorInput {
  double t;
  Eigen::Vector3d p;     ///< the TCP
  bool trigger_allowed;  ///< the object "turns green"
  bool blocked = false;  ///< the previous step was not taken: the hand is stopped at contact
};
using Operator = std::function<std::pair<Eigen::Vector3d, bool>(const OperatorInput&)>;

/// Runs one trial from the TCP position p0 and hand orientation q0 (object frame). Records every
/// step in `trace` when given. Contact is checked with `collision` (built from the map when null;
/// pass one to share it between trials).
[[nodiscard]] Metrics simulate(const map::GraspMap& map, const SimConfig& config, const Eigen::Vector3d& p0,
                               const Eigen::Quaterniond& q0, const Operator& op,
                               std::vector<StepRecord>* trace = nullptr,
                               const HandObjectCollision* collision = nullptr);

/// The hand base (wrist) position whose TCP is at `tcp` with orientation q.
[[nodiscard]] Eigen::Vector3d wristFromTcp(const map::GraspMap& map, const Eigen::Vector3d& tcp,
                                           const Eigen::Quaterniond& q);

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

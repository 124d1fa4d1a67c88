#pragma once
/// Serial arms (docs/arm.md): a kinematic chain from the base link to the flange, with the hand
/// mounted on the flange by a fixed transform; forward kinematics, the geometric Jacobian and
/// inverse kinematics with joint limits (damped least squares with deterministic random restarts,
/// after TRAC-IK's observation that one local solver from one seed fails near limits). Eigen only:
/// the runtime can use it. Arms are read from URDF files by graspmap::io (io/urdf.hpp).

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

namespace graspmap::arm {

enum class JointType { Revolute, Continuous, Prismatic, Fixed };
[[nodiscard]] const char* toString(JointType t);

/// One URDF joint: parent link frame -> child link frame is origin * motion(axis, q).
struct ArmJoint {
  std::string name;
  JointType type = JointType::Fixed;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  ///< unit, in the child frame
  double lower = 0.0, upper = 0.0;                  ///< rad or m; continuous joints: -pi, pi (sampling only)
  [[nodiscard]] bool moves() const { return type != JointType::Fixed; }
};

struct Arm {
  std::string name;
  std::string base_link, flange_link;
  std::string source;            ///< where the kinematics come from (citation)
  std::vector<ArmJoint> joints;  ///< base -> flange, fixed joints included
  /// Flange -> hand frame (the hand's mount, docs/arm.md); identity by default.
  Eigen::Isometry3d mount = Eigen::Isometry3d::Identity();

  [[nodiscard]] int dofs() const;
  [[nodiscard]] Eigen::VectorXd lowerLimits() const;  ///< moving joints, chain order
  [[nodiscard]] Eigen::VectorXd upperLimits() const;
  [[nodiscard]] std::vector<std::string> jointNames() const;  ///< moving joints
  /// Within the limits (continuous joints: any value); false for NaN or a wrong size.
  [[nodiscard]] bool withinLimits(const Eigen::VectorXd& q, double tolerance = 1e-12) const;
  /// Unit axes, ordered finite limits, at least one moving joint; throws InputError naming
  /// `source_name` and the joint.
  void validate(const std::string& source_name) const;
};

/// The flange (with the mount: the hand frame) in the base frame at joint values q (moving joints).
[[nodiscard]] Eigen::Isometry3d forwardKinematics(const Arm& arm, const Eigen::VectorXd& q);
/// The flange without the mount.
[[nodiscard]] Eigen::Isometry3d flangePose(const Arm& arm, const Eigen::VectorXd& q);

/// Geometric Jacobian of the hand frame's origin (rows: linear velocity, angular velocity; base
/// frame), 6 x dofs.
[[nodiscard]] Eigen::Matrix<double, 6, Eigen::Dynamic> jacobian(const Arm& arm, const Eigen::VectorXd& q);

struct IkOptions {
  int max_iterations = 150;          ///< per start
  int restarts = 40;                 ///< random starts after the seed
  double position_tolerance = 1e-6;  ///< m
  double rotation_tolerance = 1e-6;  ///< rad
  double damping = 1e-2;             ///< Levenberg-Marquardt lambda (m), adapted per step
  std::uint64_t seed = 1;            ///< random starts are a pure function of it
  /// Weight of the rotation error against the position error in the least-squares problem (m/rad).
  double rotation_weight = 0.2;
};

enum class IkStatus { Converged, NotReached, InvalidInput };
[[nodiscard]] const char* toString(IkStatus s);

struct IkResult {
  IkStatus status = IkStatus::InvalidInput;
  Eigen::VectorXd q;            ///< best found (within limits; continuous joints in [-pi, pi])
  double position_error = 0.0;  ///< m
  double rotation_error = 0.0;  ///< rad
  int starts = 0;               ///< starts used (1 = the seed converged)
  int iterations = 0;           ///< over all starts
};

/// Joint values whose hand frame reaches `target` (base frame), within the limits. Starts from
/// `seed` (empty: the middle of the limits), then from random configurations. Deterministic.
[[nodiscard]] IkResult solveIk(const Arm& arm, const Eigen::Isometry3d& target, const Eigen::VectorXd& seed,
                               const IkOptions& options = {});

}  // namespace graspmap::arm

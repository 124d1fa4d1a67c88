#pragma once
/// Kinematic hand description (immutable, shared between threads). Frames: the hand base frame
/// has z_hand pointing from the palm towards the fingertips; every finger is a serial chain of
/// revolute joints, each rotating about its own local axis after a fixed origin transform.

#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace graspmap::hand {

struct Joint {
  std::string name;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  ///< parent frame -> joint frame (at q = 0)
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();           ///< unit, in the joint frame
  double lower = 0.0;                                        ///< rad
  double upper = 0.0;                                        ///< rad
  /// Linear coupling q = ratio * q[coupled_to] + offset; -1 when the joint is actuated.
  int coupled_to = -1;
  double ratio = 1.0;
  double offset = 0.0;
  /// Largest torque the joint's actuator exerts (N m; actuated joints only; 0: not given, no limit).
  /// Applied on the position actuators of the physics check (docs/physics.md).
  double torque_limit = 0.0;
  [[nodiscard]] bool actuated() const { return coupled_to < 0; }
};

/// Capsule attached to a frame: -1 = the finger base frame, k = the frame after joint k.
struct Capsule {
  int frame = -1;
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  double radius = 0.0;
};

/// Oriented box in the hand frame (palm collision geometry).
struct Box {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  ///< box centre and axes in the hand frame
  Eigen::Vector3d half_extents = Eigen::Vector3d::Zero();
};

struct Finger {
  std::string name;
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();  ///< finger base frame in the hand frame
  std::vector<Joint> joints;
  Eigen::Vector3d tip = Eigen::Vector3d::Zero();  ///< fingertip sphere centre in the last joint frame
  std::vector<Capsule> links;
  std::vector<int> actuated;  ///< indices of actuated joints, in chain order
  /// Actuated joint values while the finger takes no part in a grasp (empty: all zero, open).
  Eigen::VectorXd rest;

  [[nodiscard]] int dofs() const { return static_cast<int>(actuated.size()); }
  /// Lower/upper limits of the actuated joints.
  [[nodiscard]] Eigen::VectorXd lowerLimits() const;
  [[nodiscard]] Eigen::VectorXd upperLimits() const;
  /// `rest`, or zeros when it is empty (rad).
  [[nodiscard]] Eigen::VectorXd restConfiguration() const;
};

struct HandModel {
  std::string name;
  std::string source;             ///< where the figures come from (citation)
  double fingertip_radius = 0.0;  ///< m
  std::vector<Box> palm;
  std::vector<Finger> fingers;
  /// Tool centre point in the hand frame (m): the point the paper calls "the end effector", from
  /// which zones, trigger distances and path lengths are measured (DESIGN.md section 4).
  Eigen::Vector3d tcp = Eigen::Vector3d::Zero();

  /// Index of the finger called `name`, or -1.
  [[nodiscard]] int fingerIndex(const std::string& finger_name) const;
  /// Largest distance from the hand origin to any fingertip over the joint box (bound, m).
  [[nodiscard]] double reach() const;
  /// Checks invariants (limits ordered, axes unit, couplings to earlier actuated joints and
  /// inside the coupled joint's limits...). Throws InputError naming `source_name` and the field.
  void validate(const std::string& source_name) const;
};

}  // namespace graspmap::hand

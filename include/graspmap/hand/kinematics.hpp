#pragma once
/// Forward kinematics and position inverse kinematics of one finger.

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "graspmap/hand/hand_model.hpp"

namespace graspmap::hand {

/// All joint values of the chain from the actuated ones (couplings applied).
[[nodiscard]] Eigen::VectorXd expandJoints(const Finger& finger, const Eigen::VectorXd& q_actuated);

struct FingerPose {
  std::vector<Eigen::Isometry3d> frames;  ///< hand frame <- frame after joint k (rotation applied)
  Eigen::Vector3d tip;                    ///< fingertip centre in the hand frame (m)
};

/// FK in the hand frame. q has finger.dofs() entries (rad), not checked against the limits.
[[nodiscard]] FingerPose forwardKinematics(const Finger& finger, const Eigen::VectorXd& q_actuated);
/// Fingertip centre only (the hot path).
[[nodiscard]] Eigen::Vector3d fingertipPosition(const Finger& finger, const Eigen::VectorXd& q_actuated);
/// 3 x dofs Jacobian of the fingertip centre w.r.t. the actuated joints (hand frame).
[[nodiscard]] Eigen::Matrix3Xd fingertipJacobian(const Finger& finger, const Eigen::VectorXd& q_actuated);

enum class IkStatus { Converged, Unreachable, InvalidInput };
[[nodiscard]] const char* toString(IkStatus s);

struct IkOptions {
  double tolerance = 1e-7;  ///< m; residual at or below it is Converged
  int max_evaluations = 400;  ///< per start
  int starts = 9;             ///< deterministic starts: joint-box centre, then the 2^dofs inner corners
  /// Optional first start (e.g. FingertipWorkspace::seed()); counts as one of `starts`.
  const Eigen::VectorXd* initial = nullptr;
};

struct IkResult {
  Eigen::VectorXd q;         ///< actuated joint values (rad), within the limits
  double residual = 0.0;     ///< |FK(q) - target| (m)
  IkStatus status = IkStatus::Unreachable;
  int evaluations = 0;
};

/// Position IK by projected Gauss-Newton from `initial` (the hot path of map generation, seeded
/// from FingertipWorkspace::seed()): each step solves J dq = e in the least-squares sense over the
/// joints not held at a limit by the step (a joint at a bound whose step points outward is frozen
/// and the step recomputed), then clamps to the joint box; a step that does not reduce the residual
/// is halved (up to 8 times). Stops at `tolerance` (Converged) or after `max_iterations`, or when
/// no step reduces the residual (a constrained minimum: Unreachable). No heap allocation for
/// fingers of up to 8 joints. Agrees with solvePositionIk on the status and reaches the same
/// point within the tolerance (tests/hand/kinematics_test.cpp).
[[nodiscard]] IkResult refinePositionIk(const Finger& finger, const Eigen::Vector3d& target,
                                        const Eigen::VectorXd& initial, double tolerance, int max_iterations = 40);

/// Position IK: minimises |FK(q) - target|^2 over the joint box with NLopt (SLSQP, analytic
/// gradient) from deterministic starts; returns the best. Target in the hand frame.
[[nodiscard]] IkResult solvePositionIk(const Finger& finger, const Eigen::Vector3d& target, const IkOptions& options = {});

}  // namespace graspmap::hand

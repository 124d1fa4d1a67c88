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

/// Position IK by projected Levenberg-Marquardt from `initial` (the hot path of map generation,
/// seeded from FingertipWorkspace::seed()): the start is moved 1 % of the range inside the joint
/// box (at a bound the Jacobian may be singular, e.g. a stretched finger); each step solves the
/// damped normal equations over the joints not held at a bound (held: at a bound with the
/// gradient J^T e pointing outward), then clamps to the box; lambda falls after a step that
/// reduces the residual and rises tenfold after one that does not (12 in a row end the search).
/// Iterates to 1 % of `tolerance` (so that q rounded to float still meets it) or `max_iterations`;
/// Converged when the residual is at most `tolerance`. No heap allocation for fingers of up to 8
/// joints. Agrees with solvePositionIk on reachability (tests/hand/workspace_test.cpp).
[[nodiscard]] IkResult refinePositionIk(const Finger& finger, const Eigen::Vector3d& target,
                                        const Eigen::VectorXd& initial, double tolerance, int max_iterations = 40);

/// refinePositionIk's start, computed once per seed (map generation keeps one per workspace
/// seed): the seed moved 1 % of the range inside the joint box, the fingertip there and its
/// Jacobian, as ikStartSize(finger) doubles (q, tip, J by columns). false for a finger of more than
/// 8 joints or no dofs, or a non-finite seed (then refinePositionIk takes its own paths).
[[nodiscard]] int ikStartSize(const Finger& finger);
bool ikStart(const Finger& finger, const double* initial, double* out);
/// refinePositionIk from a start ikStart() wrote: the same result, bit for bit, as
/// refinePositionIk(finger, target, initial, ...) from that start's seed.
[[nodiscard]] IkResult refinePositionIkFrom(const Finger& finger, const Eigen::Vector3d& target, const double* start,
                                            double tolerance, int max_iterations = 40);

/// Position IK: minimises |FK(q) - target|^2 over the joint box with NLopt (SLSQP, analytic
/// gradient) from deterministic starts; returns the best. Target in the hand frame.
[[nodiscard]] IkResult solvePositionIk(const Finger& finger, const Eigen::Vector3d& target, const IkOptions& options = {});

}  // namespace graspmap::hand

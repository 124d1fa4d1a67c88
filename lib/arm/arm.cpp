#include "graspmap/arm/arm.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <numbers>

#include "graspmap/core/error.hpp"
#include "graspmap/core/format.hpp"
#include "graspmap/core/random.hpp"

namespace graspmap::arm {

namespace {

constexpr double kPi = std::numbers::pi;

Eigen::Isometry3d motion(const ArmJoint& j, double q) {
  Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
  switch (j.type) {
    case JointType::Revolute:
    case JointType::Continuous:
      m.linear() = Eigen::AngleAxisd(q, j.axis).toRotationMatrix();
      break;
    case JointType::Prismatic:
      m.translation() = q * j.axis;
      break;
    case JointType::Fixed:
      break;
  }
  return m;
}

/// Wraps an angle into [-pi, pi].
double wrap(double a) {
  a = std::remainder(a, 2.0 * kPi);
  return a;
}

/// Pose error: position (m) and rotation vector (rad) from `at` to `target`, base frame.
Eigen::Matrix<double, 6, 1> poseError(const Eigen::Isometry3d& at, const Eigen::Isometry3d& target) {
  Eigen::Matrix<double, 6, 1> e;
  e.head<3>() = target.translation() - at.translation();
  const Eigen::AngleAxisd d(target.linear() * at.linear().transpose());
  e.tail<3>() = d.angle() * d.axis();
  return e;
}

/// Moving joints within limits: revolute and prismatic clamped, continuous wrapped.
void project(const Arm& arm, Eigen::VectorXd& q) {
  int k = 0;
  for (const ArmJoint& j : arm.joints) {
    if (!j.moves()) continue;
    if (j.type == JointType::Continuous) {
      q[k] = wrap(q[k]);
    } else {
      q[k] = std::clamp(q[k], j.lower, j.upper);
    }
    ++k;
  }
}

}  // namespace

const char* toString(JointType t) {
  switch (t) {
    case JointType::Revolute:
      return "revolute";
    case JointType::Continuous:
      return "continuous";
    case JointType::Prismatic:
      return "prismatic";
    case JointType::Fixed:
      return "fixed";
  }
  return "unknown";
}

const char* toString(IkStatus s) {
  switch (s) {
    case IkStatus::Converged:
      return "converged";
    case IkStatus::NotReached:
      return "not reached";
    case IkStatus::InvalidInput:
      return "invalid input";
  }
  return "unknown";
}

int Arm::dofs() const {
  int n = 0;
  for (const auto& j : joints) n += j.moves() ? 1 : 0;
  return n;
}

Eigen::VectorXd Arm::lowerLimits() const {
  Eigen::VectorXd v(dofs());
  int k = 0;
  for (const auto& j : joints)
    if (j.moves()) v[k++] = j.lower;
  return v;
}

Eigen::VectorXd Arm::upperLimits() const {
  Eigen::VectorXd v(dofs());
  int k = 0;
  for (const auto& j : joints)
    if (j.moves()) v[k++] = j.upper;
  return v;
}

std::vector<std::string> Arm::jointNames() const {
  std::vector<std::string> n;
  for (const auto& j : joints)
    if (j.moves()) n.push_back(j.name);
  return n;
}

bool Arm::withinLimits(const Eigen::VectorXd& q, double tolerance) const {
  if (q.size() != dofs() || !q.allFinite()) return false;
  int k = 0;
  for (const auto& j : joints) {
    if (!j.moves()) continue;
    if (j.type != JointType::Continuous && (q[k] < j.lower - tolerance || q[k] > j.upper + tolerance)) return false;
    ++k;
  }
  return true;
}

void Arm::validate(const std::string& source_name) const {
  if (dofs() == 0)
    throw InputError(source_name + ": the chain " + base_link + " -> " + flange_link + " has no moving joint");
  for (const auto& j : joints) {
    const std::string where = source_name + ": joint '" + j.name + "'";
    if (!j.origin.matrix().allFinite()) throw InputError(where + ": origin is not finite");
    if (!j.moves()) continue;
    if (!j.axis.allFinite() || std::abs(j.axis.norm() - 1.0) > 1e-9)
      throw InputError(where + ": axis (" + numberText(j.axis.x()) + ", " + numberText(j.axis.y()) + ", " +
                       numberText(j.axis.z()) + ") is not a unit vector");
    if (j.type != JointType::Continuous && !(std::isfinite(j.lower) && std::isfinite(j.upper) && j.lower <= j.upper))
      throw InputError(where + ": limits [" + numberText(j.lower) + ", " + numberText(j.upper) +
                       "] must be finite and ordered (lower <= upper)");
  }
  if (!mount.matrix().allFinite()) throw InputError(source_name + ": the hand mount transform is not finite");
}

Eigen::Isometry3d flangePose(const Arm& arm, const Eigen::VectorXd& q) {
  if (q.size() != arm.dofs())
    throw InputError("arm " + arm.name + ": " + std::to_string(q.size()) + " joint values for " +
                     std::to_string(arm.dofs()) + " joints");
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  int k = 0;
  for (const ArmJoint& j : arm.joints) t = t * j.origin * motion(j, j.moves() ? q[k++] : 0.0);
  return t;
}

Eigen::Isometry3d forwardKinematics(const Arm& arm, const Eigen::VectorXd& q) {
  return flangePose(arm, q) * arm.mount;
}

Eigen::Matrix<double, 6, Eigen::Dynamic> jacobian(const Arm& arm, const Eigen::VectorXd& q) {
  const Eigen::Isometry3d tip = forwardKinematics(arm, q);
  Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, arm.dofs());
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  int k = 0;
  for (const ArmJoint& j : arm.joints) {
    t = t * j.origin;  // the joint frame before its motion: the axis is fixed in it
    if (j.moves()) {
      const Eigen::Vector3d z = t.linear() * j.axis, o = t.translation();
      if (j.type == JointType::Prismatic) {
        J.col(k).head<3>() = z;
        J.col(k).tail<3>().setZero();
      } else {
        J.col(k).head<3>() = z.cross(tip.translation() - o);
        J.col(k).tail<3>() = z;
      }
      t = t * motion(j, q[k]);
      ++k;
    }
  }
  return J;
}

IkResult solveIk(const Arm& arm, const Eigen::Isometry3d& target, const Eigen::VectorXd& seed,
                 const IkOptions& options) {
  IkResult best;
  const int n = arm.dofs();
  if (!target.matrix().allFinite() || (seed.size() != 0 && (seed.size() != n || !seed.allFinite())) ||
      options.max_iterations < 1 || options.restarts < 0) {
    best.status = IkStatus::InvalidInput;
    return best;
  }
  const Eigen::VectorXd lo = arm.lowerLimits(), hi = arm.upperLimits();
  SplitMix64 rng(options.seed);
  Eigen::Matrix<double, 6, 1> weight;
  weight << 1, 1, 1, options.rotation_weight, options.rotation_weight, options.rotation_weight;
  double best_cost = INFINITY;
  best.status = IkStatus::NotReached;
  for (int start = 0; start <= options.restarts; ++start) {
    Eigen::VectorXd q(n);
    if (start == 0) {
      q = seed.size() == n ? seed : Eigen::VectorXd(0.5 * (lo + hi));
    } else {
      for (int i = 0; i < n; ++i) q[i] = lo[i] + (hi[i] - lo[i]) * rng.uniform();
    }
    project(arm, q);
    double lambda = options.damping;
    Eigen::Matrix<double, 6, 1> e = poseError(forwardKinematics(arm, q), target);
    double cost = e.cwiseProduct(weight).squaredNorm();
    for (int it = 0; it < options.max_iterations; ++it) {
      ++best.iterations;
      if (e.head<3>().norm() <= options.position_tolerance && e.tail<3>().norm() <= options.rotation_tolerance) break;
      const Eigen::Matrix<double, 6, Eigen::Dynamic> J = weight.asDiagonal() * jacobian(arm, q);
      const Eigen::Matrix<double, 6, 1> r = e.cwiseProduct(weight);
      // Levenberg-Marquardt step on the damped normal equations, accepted only when the cost drops.
      const Eigen::MatrixXd A = J.transpose() * J + lambda * lambda * Eigen::MatrixXd::Identity(n, n);
      Eigen::VectorXd trial = q + A.ldlt().solve(J.transpose() * r);
      project(arm, trial);
      const Eigen::Matrix<double, 6, 1> e_trial = poseError(forwardKinematics(arm, trial), target);
      const double c_trial = e_trial.cwiseProduct(weight).squaredNorm();
      if (c_trial < cost) {
        q = trial;
        e = e_trial;
        cost = c_trial;
        lambda = std::max(lambda * 0.3, 1e-9);
      } else {
        lambda *= 4.0;
        if (lambda > 1e3) break;  // stuck at a limit or a local minimum: next start
      }
    }
    best.starts = start + 1;
    if (cost < best_cost) {
      best_cost = cost;
      best.q = q;
      best.position_error = e.head<3>().norm();
      best.rotation_error = e.tail<3>().norm();
    }
    if (best.position_error <= options.position_tolerance && best.rotation_error <= options.rotation_tolerance) {
      best.status = IkStatus::Converged;
      return best;
    }
  }
  return best;
}

}  // namespace graspmap::arm

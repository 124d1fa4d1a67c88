#include "graspmap/hand/kinematics.hpp"

#include <nlopt.hpp>

#include <cmath>
#include <limits>

namespace graspmap::hand {

Eigen::VectorXd expandJoints(const Finger& finger, const Eigen::VectorXd& q_act) {
  Eigen::VectorXd q(static_cast<Eigen::Index>(finger.joints.size()));
  int a = 0;
  for (std::size_t j = 0; j < finger.joints.size(); ++j) {
    const Joint& jt = finger.joints[j];
    q[static_cast<Eigen::Index>(j)] = jt.actuated() ? q_act[a++] : jt.ratio * q[jt.coupled_to] + jt.offset;
  }
  return q;
}

FingerPose forwardKinematics(const Finger& finger, const Eigen::VectorXd& q_act) {
  const Eigen::VectorXd q = expandJoints(finger, q_act);
  FingerPose pose;
  pose.frames.reserve(finger.joints.size());
  Eigen::Isometry3d T = finger.base;
  for (std::size_t j = 0; j < finger.joints.size(); ++j) {
    const Joint& jt = finger.joints[j];
    T = T * jt.origin * Eigen::AngleAxisd(q[static_cast<Eigen::Index>(j)], jt.axis);
    pose.frames.push_back(T);
  }
  pose.tip = T * finger.tip;
  return pose;
}

Eigen::Vector3d fingertipPosition(const Finger& finger, const Eigen::VectorXd& q_act) {
  return forwardKinematics(finger, q_act).tip;
}

Eigen::Matrix3Xd fingertipJacobian(const Finger& finger, const Eigen::VectorXd& q_act) {
  const FingerPose pose = forwardKinematics(finger, q_act);
  Eigen::Matrix3Xd J = Eigen::Matrix3Xd::Zero(3, finger.dofs());
  // Column of actuated joint a collects its own and its coupled joints' contributions.
  std::vector<int> act_index(finger.joints.size(), -1);
  for (int a = 0; a < finger.dofs(); ++a) act_index[finger.actuated[a]] = a;
  for (std::size_t j = 0; j < finger.joints.size(); ++j) {
    const Joint& jt = finger.joints[j];
    const Eigen::Vector3d axis = pose.frames[j].linear() * jt.axis;
    const Eigen::Vector3d col = axis.cross(pose.tip - pose.frames[j].translation());
    if (jt.actuated()) {
      J.col(act_index[j]) += col;
    } else {
      J.col(act_index[jt.coupled_to]) += jt.ratio * col;
    }
  }
  return J;
}

const char* toString(IkStatus s) {
  switch (s) {
    case IkStatus::Converged: return "converged";
    case IkStatus::Unreachable: return "unreachable";
    case IkStatus::InvalidInput: return "invalid_input";
  }
  return "unknown";
}

namespace {
struct IkProblem {
  const Finger* finger;
  Eigen::Vector3d target;
  int evaluations = 0;
};

double objective(unsigned n, const double* x, double* grad, void* data) {
  auto* p = static_cast<IkProblem*>(data);
  ++p->evaluations;
  const Eigen::Map<const Eigen::VectorXd> q(x, n);
  const Eigen::VectorXd qv = q;
  const Eigen::Vector3d e = fingertipPosition(*p->finger, qv) - p->target;
  if (grad != nullptr) {
    const Eigen::Matrix3Xd J = fingertipJacobian(*p->finger, qv);
    Eigen::Map<Eigen::VectorXd>(grad, n) = J.transpose() * e;
  }
  return 0.5 * e.squaredNorm();
}
}  // namespace

IkResult solvePositionIk(const Finger& finger, const Eigen::Vector3d& target, const IkOptions& opt) {
  IkResult best;
  const int n = finger.dofs();
  const Eigen::VectorXd lo = finger.lowerLimits(), hi = finger.upperLimits();
  best.q = 0.5 * (lo + hi);
  best.residual = std::numeric_limits<double>::infinity();
  if (!target.allFinite() || n == 0) {
    best.status = IkStatus::InvalidInput;
    return best;
  }
  IkProblem problem{&finger, target, 0};
  const int corners = 1 << n;
  const bool has_initial = opt.initial != nullptr && opt.initial->size() == n && opt.initial->allFinite();
  const int extra = has_initial ? 1 : 0;
  const int starts = std::max(1, std::min(opt.starts, 1 + corners + extra));
  for (int s = 0; s < starts; ++s) {
    Eigen::VectorXd q0 = 0.5 * (lo + hi);
    const int g = s - extra;  // index into the built-in starts
    if (g < 0) {
      q0 = opt.initial->cwiseMax(lo).cwiseMin(hi);
    } else if (g > 0) {
      for (int k = 0; k < n; ++k) q0[k] = lo[k] + (((g - 1) >> k) & 1 ? 0.75 : 0.25) * (hi[k] - lo[k]);
    }
    nlopt::opt solver(nlopt::LD_SLSQP, static_cast<unsigned>(n));
    solver.set_lower_bounds(std::vector<double>(lo.data(), lo.data() + n));
    solver.set_upper_bounds(std::vector<double>(hi.data(), hi.data() + n));
    solver.set_min_objective(objective, &problem);
    solver.set_ftol_abs(1e-22);
    solver.set_xtol_abs(1e-13);
    solver.set_maxeval(opt.max_evaluations);
    solver.set_stopval(0.5 * 1e-2 * opt.tolerance * opt.tolerance);
    std::vector<double> x(q0.data(), q0.data() + n);
    double f = 0.0;
    try {
      solver.optimize(x, f);
    } catch (const std::exception&) {
      // roundoff-limited or failed: keep whatever x holds and judge it by its residual below
    }
    Eigen::VectorXd q = Eigen::Map<Eigen::VectorXd>(x.data(), n).cwiseMax(lo).cwiseMin(hi);
    const double r = (fingertipPosition(finger, q) - target).norm();
    if (r < best.residual) {
      best.residual = r;
      best.q = q;
    }
    if (best.residual <= opt.tolerance) break;
  }
  best.evaluations = problem.evaluations;
  best.status = best.residual <= opt.tolerance ? IkStatus::Converged : IkStatus::Unreachable;
  return best;
}

}  // namespace graspmap::hand

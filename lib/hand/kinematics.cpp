#include "graspmap/hand/kinematics.hpp"

#include <Eigen/QR>
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <nlopt.hpp>
#include <stdexcept>
#include <string>

#include "small_ldlt.hpp"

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

namespace {

constexpr int kMaxJoints = 8;

/// Fingertip centre and its 3 x dofs Jacobian at actuated values q (allocation-free FK; the
/// same composition as forwardKinematics and the same column rule as fingertipJacobian).
void tipAndJacobian(const Finger& finger, const double* q_act, Eigen::Vector3d& tip,
                    Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxJoints>& J) {
  const std::size_t nj = finger.joints.size();
  double q[kMaxJoints];
  Eigen::Matrix3d R[kMaxJoints];
  Eigen::Vector3d t[kMaxJoints];
  int a = 0;
  Eigen::Matrix3d Rc = finger.base.linear();
  Eigen::Vector3d tc = finger.base.translation();
  bool about_z[kMaxJoints];
  double sin_q[kMaxJoints], cos_q[kMaxJoints];
  for (std::size_t j = 0; j < nj; ++j) {
    const Joint& jt = finger.joints[j];
    q[j] = jt.actuated() ? q_act[a++] : jt.ratio * q[jt.coupled_to] + jt.offset;
    // The common cases of the joint origins and axes (a zero offset, an identity rotation, the
    // z axis) skip the products with exact zeros and ones: the same values up to the sign of a
    // zero (AngleAxis's own formulas for the z axis, kept term for term where they are not exact).
    const Eigen::Vector3d& o = jt.origin.translation();
    if (o.x() != 0.0 || o.y() != 0.0 || o.z() != 0.0) tc += Rc * o;
    const Eigen::Matrix3d& O = jt.origin.linear();
    if (!O.isIdentity(0.0)) Rc = Rc * O;
    about_z[j] = jt.axis.x() == 0.0 && jt.axis.y() == 0.0 && jt.axis.z() == 1.0;
    if (about_z[j]) {
      // A coupled joint often has its master's very angle (ratio 1, offset 0): its sine and cosine
      // are reused when the bits agree (the same values; a -0 and a +0 differ in bits and sine).
      double sn = 0.0, c = 0.0;
      std::size_t same = j;
      for (std::size_t k = 0; k < j && same == j; ++k)
        if (about_z[k] && std::bit_cast<std::uint64_t>(q[k]) == std::bit_cast<std::uint64_t>(q[j])) same = k;
      if (same < j) {
        sn = sin_q[same];
        c = cos_q[same];
      } else {
        sn = std::sin(q[j]);
        c = std::cos(q[j]);
      }
      sin_q[j] = sn;
      cos_q[j] = c;
      const Eigen::Vector3d x = Rc.col(0), y = Rc.col(1);
      Rc.col(0) = x * c + y * sn;
      Rc.col(1) = y * c - x * sn;
      Rc.col(2) *= (1.0 - c) + c;
    } else {
      Rc = Rc * Eigen::AngleAxisd(q[j], jt.axis).toRotationMatrix();
    }
    R[j] = Rc;
    t[j] = tc;
  }
  tip = tc + Rc * finger.tip;
  J.setZero(3, finger.dofs());
  int act[kMaxJoints];
  for (int k = 0; k < finger.dofs(); ++k) act[finger.actuated[static_cast<std::size_t>(k)]] = k;
  for (std::size_t j = 0; j < nj; ++j) {
    const Joint& jt = finger.joints[j];
    const Eigen::Vector3d col =
        (about_z[j] ? Eigen::Vector3d(R[j].col(2)) : Eigen::Vector3d(R[j] * jt.axis)).cross(tip - t[j]);
    if (jt.actuated()) {
      J.col(act[j]) += col;
    } else {
      J.col(act[jt.coupled_to]) += jt.ratio * col;
    }
  }
}

}  // namespace

namespace {

using IkVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxJoints, 1>;
using IkJac = Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxJoints>;

/// refinePositionIk's start from `initial` (dofs values, finite): the joints moved 1 % of the
/// range inside the box, the fingertip there and its Jacobian.
void startFrom(const Finger& finger, const double* initial, IkVec& q, Eigen::Vector3d& tip, IkJac& J) {
  const int n = finger.dofs();
  q.resize(n);
  J.resize(3, n);
  for (int k = 0; k < n; ++k) {
    const Joint& jt = finger.joints[static_cast<std::size_t>(finger.actuated[static_cast<std::size_t>(k)])];
    // Start strictly inside the box: at a bound where the Jacobian is singular (a flexion joint
    // at 0, the finger stretched) the gradient vanishes and the step would be held there.
    const double inset = 0.01 * (jt.upper - jt.lower);
    q[k] = std::clamp(initial[k], jt.lower + inset, jt.upper - inset);
  }
  tipAndJacobian(finger, q.data(), tip, J);
}

// GCC 12 false positive: -Wmaybe-uninitialized on A.diagonal().maxCoeff() for the fixed-capacity
// dynamic matrix A = J^T J below, which is fully assigned by the product.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
/// The LM iterations of refinePositionIk from its start (q inside the box, the tip there and J).
IkResult refineFrom(const Finger& finger, const Eigen::Vector3d& target, IkVec q, Eigen::Vector3d tip, IkJac J,
                    double tolerance, int max_iterations) {
  const int n = finger.dofs();
  IkResult out;
  IkVec lo(n), hi(n), trial(n), dq(n);
  for (int k = 0; k < n; ++k) {
    const Joint& jt = finger.joints[static_cast<std::size_t>(finger.actuated[static_cast<std::size_t>(k)])];
    lo[k] = jt.lower;
    hi[k] = jt.upper;
  }
  IkJac Jt(3, n);
  double r = (target - tip).norm();
  int evaluations = 1;
  // Levenberg-Marquardt over the free joints: a joint at a bound whose descent direction (the
  // gradient J^T e) points outward is held; lambda falls after a step that reduces the residual
  // and rises tenfold after one that does not.
  // Iterates to 1 % of the tolerance (one or two more steps at quadratic convergence), so that a
  // stored q_goal rounded to float still meets the tolerance; Converged at the tolerance itself.
  const double aim = 0.01 * tolerance;
  double lambda = 1e-6;
  int failures = 0;
  for (int it = 0; it < max_iterations && r > aim && failures < 12; ++it) {
    const Eigen::Vector3d e = target - tip;
    const IkVec g = J.transpose() * e;
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxJoints, kMaxJoints> A = J.transpose() * J;
    const double scale = std::max(A.diagonal().maxCoeff(), 1e-12);
    IkVec rhs = g;
    for (int k = 0; k < n; ++k) {
      const bool held = (q[k] <= lo[k] && g[k] < 0.0) || (q[k] >= hi[k] && g[k] > 0.0);
      if (held) {
        A.row(k).setZero();
        A.col(k).setZero();
        A(k, k) = 1.0;
        rhs[k] = 0.0;
      } else {
        A(k, k) += lambda * scale;
      }
    }
    // Eigen's LDLT step for step for three joints (the same bits, small_ldlt.hpp); Eigen's own
    // otherwise and on its all-zero-diagonal path.
    bool solved = false;
    if (n == 3) {
      const double a3[3][3] = {{A(0, 0), A(0, 1), A(0, 2)}, {A(1, 0), A(1, 1), A(1, 2)}, {A(2, 0), A(2, 1), A(2, 2)}};
      const double b3[3] = {rhs[0], rhs[1], rhs[2]};
      double x3[3];
      if (detail::ldltSolve3(a3, b3, x3)) {
        dq.resize(3);
        dq << x3[0], x3[1], x3[2];
        solved = true;
      }
    }
    if (!solved) dq = A.ldlt().solve(rhs);
    for (int k = 0; k < n; ++k) trial[k] = std::clamp(q[k] + dq[k], lo[k], hi[k]);
    Eigen::Vector3d tip_t;
    tipAndJacobian(finger, trial.data(), tip_t, Jt);
    ++evaluations;
    const double rt = (target - tip_t).norm();
    if (rt < r) {
      q = trial;
      tip = tip_t;
      J = Jt;
      r = rt;
      lambda = std::max(lambda / 3.0, 1e-9);
      failures = 0;
    } else {
      lambda *= 10.0;
      ++failures;
    }
  }
  out.q = Eigen::Map<const Eigen::VectorXd>(q.data(), n);
  out.residual = r;
  out.evaluations = evaluations;
  out.status = r <= tolerance ? IkStatus::Converged : IkStatus::Unreachable;
  return out;
}
#pragma GCC diagnostic pop

IkResult invalidInput(const Finger& finger) {
  IkResult out;
  out.q = 0.5 * (finger.lowerLimits() + finger.upperLimits());
  out.residual = std::numeric_limits<double>::infinity();
  out.status = IkStatus::InvalidInput;
  return out;
}

}  // namespace

int ikStartSize(const Finger& finger) {
  return 4 * finger.dofs() + 3;
}

bool ikStart(const Finger& finger, const double* initial, double* out) {
  const int n = finger.dofs();
  if (finger.joints.size() > static_cast<std::size_t>(kMaxJoints) || n == 0) return false;
  for (int k = 0; k < n; ++k)
    if (!std::isfinite(initial[k])) return false;
  IkVec q;
  Eigen::Vector3d tip;
  IkJac J;
  startFrom(finger, initial, q, tip, J);
  for (int k = 0; k < n; ++k) out[k] = q[k];
  for (int k = 0; k < 3; ++k) out[n + k] = tip[k];
  for (int c = 0; c < n; ++c)
    for (int k = 0; k < 3; ++k) out[n + 3 + 3 * c + k] = J(k, c);
  return true;
}

IkResult refinePositionIkFrom(const Finger& finger, const Eigen::Vector3d& target, const double* start,
                              double tolerance, int max_iterations) {
  const int n = finger.dofs();
  if (finger.joints.size() > static_cast<std::size_t>(kMaxJoints) || n == 0)
    throw std::logic_error("refinePositionIkFrom: no start for a finger of " + std::to_string(finger.joints.size()) +
                           " joints and " + std::to_string(n) + " dofs (ikStart refuses it)");
  if (!target.allFinite()) return invalidInput(finger);
  IkVec q(n);
  IkJac J(3, n);
  for (int k = 0; k < n; ++k) q[k] = start[k];
  const Eigen::Vector3d tip(start[n], start[n + 1], start[n + 2]);
  for (int c = 0; c < n; ++c)
    for (int k = 0; k < 3; ++k) J(k, c) = start[n + 3 + 3 * c + k];
  return refineFrom(finger, target, q, tip, J, tolerance, max_iterations);
}

IkResult refinePositionIk(const Finger& finger, const Eigen::Vector3d& target, const Eigen::VectorXd& initial,
                          double tolerance, int max_iterations) {
  const int n = finger.dofs();
  if (finger.joints.size() > static_cast<std::size_t>(kMaxJoints) || initial.size() != n) {
    IkOptions o;
    o.tolerance = tolerance;
    o.initial = initial.size() == n ? &initial : nullptr;
    return solvePositionIk(finger, target, o);
  }
  if (!target.allFinite() || n == 0 || !initial.allFinite()) return invalidInput(finger);
  IkVec q;
  Eigen::Vector3d tip;
  IkJac J;
  startFrom(finger, initial.data(), q, tip, J);
  return refineFrom(finger, target, q, tip, J, tolerance, max_iterations);
}

}  // namespace graspmap::hand

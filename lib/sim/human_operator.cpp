#include "graspmap/sim/human_operator.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <memory>
#include <string>

#include "graspmap/core/error.hpp"
#include "graspmap/core/format.hpp"
#include "graspmap/core/random.hpp"

namespace graspmap::sim {

namespace {

void checkRange(const char* field, double v, double lo, double hi) {
  if (!(v >= lo && v <= hi)) {
    throw InputError(std::string("operator.") + field + " = " + numberText(v) + ": must be in [" + numberText(lo) +
                     ", " + numberText(hi) + "]");
  }
}

void checkDirection(const char* field, const Eigen::Vector3d& v, bool zero_allowed) {
  if (zero_allowed && v.squaredNorm() == 0.0) return;
  if (!(std::abs(v.norm() - 1.0) <= 1e-6)) {
    throw InputError(std::string("operator.") + field + " = (" + numberText(v.x()) + ", " + numberText(v.y()) + ", " +
                     numberText(v.z()) + "): must be a unit vector" + (zero_allowed ? " or zero" : ""));
  }
}

/// One trial's operator: what it has seen, the submovement under way and its generator.
class HumanOperator {
 public:
  HumanOperator(const HumanOperatorModel& m, const Eigen::Vector3d& goal) : m_(m), goal_(goal), rng_(m.seed) {
    next_plan_ = m.reaction_time;  // the first reaction
  }

  std::pair<Eigen::Vector3d, bool> step(const OperatorInput& in) {
    see(in);
    if (phase_ == Phase::Pressing) {
      if (in.t < press_end_) return {Eigen::Vector3d::Zero(), true};
      phase_ = Phase::Idle;  // the press did not end the trial: look again
      next_plan_ = in.t;
    }
    if (!m_.align && seen_green_ && in.t >= m_.reaction_time) return press(in.t);  // the fixture aligns
    if (phase_ == Phase::Moving && seen_blocked_since_ >= start_) {
      phase_ = Phase::Idle;  // seen stopped against the object: the submovement is given up
      next_plan_ = in.t;
      back_off_ = true;  // and the next one pulls the hand back
    }
    if (phase_ == Phase::Moving && in.t >= start_ + duration_) {
      phase_ = Phase::Idle;
      next_plan_ = start_ + duration_ + m_.reaction_time;  // the correction is planned from the seen end
    }
    if (phase_ == Phase::Idle && in.t >= next_plan_) plan(in.t);
    if (phase_ == Phase::Pressing) return {Eigen::Vector3d::Zero(), true};
    if (phase_ != Phase::Moving) return {Eigen::Vector3d::Zero(), false};
    Eigen::Vector3d direction = displacement_;
    if (homing_) {  // steered by the delayed view towards the subgoal, at the planned speed
      const Eigen::Vector3d e = subgoal(seen_p_) - seen_p_;
      if (e.norm() > 1e-4) direction = e.normalized() * displacement_.norm();
    }
    return {direction * minimumJerkSpeed((in.t - start_) / duration_, 1.0, duration_), false};
  }

 private:
  enum class Phase : std::uint8_t { Idle, Moving, Pressing };

  /// The view `reaction_time` s ago: the TCP, whether the object was green, whether the hand was stopped.
  void see(const OperatorInput& in) {
    seen_.push_back({in.t, in.p, in.trigger_allowed, in.blocked});
    while (seen_.size() > 1 && seen_[1].t <= in.t - m_.reaction_time) seen_.pop_front();
    seen_p_ = seen_.front().p;
    seen_green_ = seen_.front().green;
    seen_blocked_since_ = seen_.front().blocked ? seen_.front().t : -1.0;
  }

  std::pair<Eigen::Vector3d, bool> press(double t) {
    phase_ = Phase::Pressing;
    press_end_ = t + m_.press_time;
    return {Eigen::Vector3d::Zero(), true};
  }

  /// The pre-grasp point as aimed at from a seen TCP position.
  Eigen::Vector3d aimPoint(const Eigen::Vector3d& p) const {
    Eigen::Vector3d side = m_.palm_side;
    if (side.squaredNorm() == 0.0) {
      side = p - goal_;
      side = side.norm() > 1e-9 ? Eigen::Vector3d(side.normalized()) : Eigen::Vector3d::UnitX();
    }
    return goal_ + (m_.object_radius + m_.standoff) * side;
  }

  /// Where the next submovement goes: the pre-grasp point, or, when the straight way there passes
  /// the object closer than the pre-grasp distance (the hand would hit it), a via point around it,
  /// halfway between the hand's side and the aim's side.
  Eigen::Vector3d subgoal(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d aim = aimPoint(p);
    const double clear = m_.object_radius + m_.standoff;
    const Eigen::Vector3d seg = aim - p;
    const double len2 = seg.squaredNorm();
    const double s = len2 > 0.0 ? std::clamp((goal_ - p).dot(seg) / len2, 0.0, 1.0) : 0.0;
    if (s <= 0.0 || s >= 1.0 || (p + s * seg - goal_).norm() >= clear * (1.0 - 1e-9)) return aim;
    Eigen::Vector3d side = (p - goal_).normalized() + (aim - goal_).normalized();
    if (side.norm() < 1e-6) side = (p - goal_).unitOrthogonal();
    return goal_ + std::max(clear, 0.5 * ((p - goal_).norm() + clear)) * side.normalized();
  }

  /// The next submovement from what is seen now, with this plan's perception error.
  void plan(double t) {
    const double depth_error = m_.depth_sd + m_.depth_relative * (subgoal(seen_p_) - seen_p_).norm();
    const Eigen::Vector3d p = seen_p_ + m_.perception_sd * normal3() + depth_error * rng_.normal() * m_.view_axis;
    Eigen::Vector3d target = subgoal(p);
    const bool backing = back_off_;
    back_off_ = false;
    if (backing) {  // straight away from the object's centre
      const Eigen::Vector3d out = p - goal_;
      target = p + m_.back_off * (out.norm() > 1e-9 ? Eigen::Vector3d(out.normalized()) : Eigen::Vector3d::UnitX());
    }
    const Eigen::Vector3d e = target - p;
    const double d = e.norm();
    if (m_.align && !backing && d < m_.align_tolerance && seen_green_) {
      press(t);  // aligned and green: grasp
      return;
    }
    if (d < 1e-4) {  // nothing to correct: look again after a reaction time
      next_plan_ = t + m_.reaction_time;
      return;
    }
    const Eigen::Vector3d u = e / d;
    const double gain = std::max(0.05, m_.gain + m_.gain_sd * rng_.normal());
    Eigen::Vector3d across = m_.direction_sd * normal3();
    across -= across.dot(u) * u;
    displacement_ = d * (gain * u + across);  // over- or undershoot along it, a direction error across it
    duration_ = fittsDuration(m_, d);
    homing_ = !backing && d < m_.homing_radius;
    start_ = t;
    phase_ = Phase::Moving;
  }

  Eigen::Vector3d normal3() {
    const double x = rng_.normal(), y = rng_.normal(), z = rng_.normal();
    return {x, y, z};
  }

  struct Seen {
    double t;
    Eigen::Vector3d p;
    bool green;
    bool blocked;
  };
  HumanOperatorModel m_;
  Eigen::Vector3d goal_;
  SplitMix64 rng_;
  std::deque<Seen> seen_;
  Eigen::Vector3d seen_p_ = Eigen::Vector3d::Zero();
  bool seen_green_ = false;
  double seen_blocked_since_ = -1.0;  ///< the seen sample's time when it shows the hand stopped, else -1
  bool back_off_ = false;             ///< the next submovement pulls the hand back from the object
  bool homing_ = false;               ///< this submovement is steered by the view
  Phase phase_ = Phase::Idle;
  double next_plan_ = 0.0, start_ = 0.0, duration_ = 1.0, press_end_ = 0.0;
  Eigen::Vector3d displacement_ = Eigen::Vector3d::Zero();
};

}  // namespace

void HumanOperatorModel::validate() const {
  checkRange("reaction_time", reaction_time, 0.0, 5.0);
  checkRange("fitts_a", fitts_a, 0.01, 10.0);
  checkRange("fitts_b", fitts_b, 0.0, 10.0);
  checkRange("fitts_w", fitts_w, 1e-4, 1.0);
  checkRange("gain", gain, 0.05, 5.0);
  checkRange("gain_sd", gain_sd, 0.0, 5.0);
  checkRange("direction_sd", direction_sd, 0.0, 5.0);
  checkRange("perception_sd", perception_sd, 0.0, 1.0);
  checkRange("depth_sd", depth_sd, 0.0, 1.0);
  checkRange("depth_relative", depth_relative, 0.0, 5.0);
  checkDirection("view_axis", view_axis, false);
  checkRange("object_radius", object_radius, 0.0, 10.0);
  checkRange("standoff", standoff, 0.0, 10.0);
  checkRange("back_off", back_off, 0.0, 1.0);
  checkDirection("palm_side", palm_side, true);
  checkRange("align_tolerance", align_tolerance, 1e-4, 1.0);
  checkRange("homing_radius", homing_radius, 0.0, 10.0);
  checkRange("press_time", press_time, 0.001, 5.0);
}

double fittsDuration(const HumanOperatorModel& m, double amplitude) {
  return m.fitts_a + m.fitts_b * std::log2(1.0 + std::max(0.0, amplitude) / m.fitts_w);
}

double minimumJerkSpeed(double s, double amplitude, double duration) {
  if (!(s >= 0.0 && s <= 1.0)) return 0.0;
  return 30.0 * s * s * (1.0 - s) * (1.0 - s) * amplitude / duration;
}

Operator makeHumanOperator(const HumanOperatorModel& model, const Eigen::Vector3d& goal) {
  model.validate();
  auto op = std::make_shared<HumanOperator>(model, goal);
  return [op](const OperatorInput& in) { return op->step(in); };
}

}  // namespace graspmap::sim

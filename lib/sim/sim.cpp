#include "graspmap/sim/sim.hpp"

#include <cmath>
#include <deque>
#include <limits>
#include <memory>

#include "graspmap/core/random.hpp"

namespace graspmap::sim {

const char* toString(Condition c) {
  switch (c) {
    case Condition::Manual: return "manual";
    case Condition::TriggerWhenNear: return "trigger-when-near";
    case Condition::TriggerWhenFar: return "trigger-when-far";
  }
  return "unknown";
}
const char* toString(Mapping m) { return m == Mapping::Undistorted ? "undistorted" : "distorted"; }

Eigen::Vector3d distort(const Eigen::Vector3d& v, const Eigen::Vector3d& to_goal, double gamma) noexcept {
  const double n = v.norm();
  if (n < 1e-15) return v;
  Eigen::Matrix3d M = Eigen::Matrix3d::Identity();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      if (i == j) continue;
      // The term M_ij v_j on axis i points away from the goal along axis i.
      const double away = to_goal[i] >= 0 ? -1.0 : 1.0;
      const double sv = v[j] >= 0 ? 1.0 : -1.0;
      M(i, j) = gamma * away * sv;
    }
  const Eigen::Vector3d w = M * v;
  const double wn = w.norm();
  return wn > 1e-15 ? Eigen::Vector3d(w * (n / wn)) : v;
}

double surfaceDistance(const map::GraspMap& m, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  const Eigen::Vector3f pf = p.cast<float>();
  for (const auto& s : m.object.sample_points) best = std::min(best, static_cast<double>((s - pf).squaredNorm()));
  return std::isfinite(best) ? std::sqrt(best) : (p - m.object.center_of_mass).norm();
}

Metrics simulate(const map::GraspMap& map, const SimConfig& cfg, const Eigen::Vector3d& p0, const Eigen::Quaterniond& q0,
                 const Operator& op, std::vector<StepRecord>* trace) {
  Metrics out;
  cfg.fixture.validate();
  fixture::TargetSelector selector(map, cfg.fixture);
  fixture::VelocityMapper mapper(cfg.fixture);
  const bool assisted = cfg.condition != Condition::Manual;
  Eigen::Vector3d p = p0;
  Eigen::Quaterniond q = q0.normalized();
  const Eigen::Vector3d p_cm = map.object.center_of_mass;
  fixture::Target target;
  const int steps = static_cast<int>(std::llround(cfg.time_limit / cfg.dt));
  const int sel_every = std::max(1, static_cast<int>(std::llround(cfg.selector_period / cfg.dt)));
  bool triggered = false;
  double finger_progress = 0.0;
  const double trigger_dist = cfg.condition == Condition::TriggerWhenFar ? cfg.far_distance : cfg.near_distance;
  double surf = surfaceDistance(map, p);
  for (int k = 0; k <= steps; ++k) {
    const double t = k * cfg.dt;
    if (k % sel_every == 0) surf = surfaceDistance(map, p);  // the "object turns green" check, 100 Hz
    const bool allowed = surf <= trigger_dist && (!assisted || target.valid);
    const auto [v_cmd, press] = op(OperatorInput{t, p, allowed});
    const Eigen::Vector3d v_user = cfg.mapping == Mapping::Distorted ? distort(v_cmd, p_cm - p) : v_cmd;
    fixture::MapperOutput mo;
    if (!triggered && press && allowed) {
      triggered = true;
      out.triggered_at = t;
      if (!assisted) {  // manual: the trial ends with the trigger within 0.05 m of the surface
        out.success = true;
        out.time_to_complete = t;
        break;
      }
    }
    if (!triggered) {
      if (assisted) {
        if (k % sel_every == 0) target = selector.select(p, v_user, q0);
        mo = mapper.step(p, v_user, p_cm, target, q0);
      } else {
        mo.v_res = v_user;
        mo.orientation = q;
        mo.zone = fixture::zoneOf((p - p_cm).norm(), cfg.fixture);
      }
    } else {
      // Autonomous motion to the target pose, then the fingers close to q_goal.
      const Eigen::Vector3d e = target.position - p;
      const double step = cfg.auto_speed * cfg.dt;
      mo.v_res = e.norm() > step ? Eigen::Vector3d(e.normalized() * cfg.auto_speed) : Eigen::Vector3d(e / cfg.dt);
      mo.orientation = q.slerp(std::min(1.0, cfg.dt * 5.0), target.orientation);
      mo.zone = fixture::Zone::Grasp;
      mo.alpha = 1.0;
    }
    if (trace) {
      trace->push_back({t, p, q, mo.zone, mo.alpha, v_user, mo.v_res, target.valid ? static_cast<std::int64_t>(target.pose) : -1,
                        target.valid ? target.lambda : 0.0});
    }
    const Eigen::Vector3d p_next = p + cfg.dt * mo.v_res;
    if (!triggered || out.time_to_complete == 0.0) out.path_length += (p_next - p).norm();
    p = p_next;
    q = mo.orientation;
    if (triggered && out.time_to_complete == 0.0 && (p - target.position).cwiseAbs().maxCoeff() <= map.sigma / 2) {
      out.time_to_complete = t + cfg.dt;  // the target voxel is reached
    }
    if (triggered && out.time_to_complete > 0.0) {
      finger_progress += cfg.finger_speed * cfg.dt;
      if (finger_progress >= 1.0 && q.angularDistance(target.orientation) < 1e-3) {
        out.success = true;
        out.grasp_closed_at = t + cfg.dt;
        break;
      }
    }
  }
  if (!out.success) {
    out.failure = triggered ? "grasp not completed within the time limit" : "not triggered within the time limit";
    out.time_to_complete = cfg.time_limit;
  }
  if (assisted && target.valid) {
    out.epsilon = map.poses[target.pose].epsilon;
    out.target_pose = target.pose;
    out.q_goal = map.poses[target.pose].q_goal;
  }
  return out;
}

Operator makeOperator(const OperatorModel& m, const Eigen::Vector3d& goal) {
  struct State {
    std::deque<std::pair<double, Eigen::Vector3d>> seen;
    SplitMix64 rng;
    Eigen::Vector3d noise = Eigen::Vector3d::Zero();
    double next_noise = 0.0;
    double allowed_since = -1.0;
    explicit State(std::uint64_t s) : rng(s) {}
  };
  auto st = std::make_shared<State>(m.seed);
  return [m, goal, st](const OperatorInput& in) -> std::pair<Eigen::Vector3d, bool> {
    st->seen.emplace_back(in.t, in.p);
    while (st->seen.size() > 1 && st->seen[1].first <= in.t - m.delay) st->seen.pop_front();
    const Eigen::Vector3d p_seen = st->seen.front().second;
    if (in.t >= st->next_noise) {
      st->noise = Eigen::Vector3d(st->rng.normal(), st->rng.normal(), st->rng.normal()) * m.noise;
      st->next_noise = in.t + 0.1;
    }
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    const Eigen::Vector3d e = goal - p_seen;
    const double d = e.norm();
    if (d > 1e-9) {
      const Eigen::Vector3d dir = (e / d + st->noise).normalized();
      v = dir * m.v_max * std::min(1.0, d / m.slow_radius);
    }
    if (in.trigger_allowed) {
      if (st->allowed_since < 0) st->allowed_since = in.t;
    } else {
      st->allowed_since = -1.0;
    }
    const bool press = st->allowed_since >= 0 && in.t - st->allowed_since >= m.delay;
    return {v, press};
  };
}

}  // namespace graspmap::sim

#include "graspmap/sim/script.hpp"

namespace graspmap::sim {

Operator scriptedOperator(const ReplayScript& s) {
  const std::vector<TimedCommand> cmds = s.commands;
  const std::optional<double> trig = s.trigger;
  return [cmds, trig](const OperatorInput& in) -> std::pair<Eigen::Vector3d, bool> {
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    for (const auto& c : cmds)
      if (c.t <= in.t + 1e-12) v = c.v;
    return {v, trig && in.t + 1e-12 >= *trig};
  };
}

}  // namespace graspmap::sim

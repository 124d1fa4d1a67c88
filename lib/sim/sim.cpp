#include "graspmap/sim/sim.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <memory>
#include <optional>

#include "graspmap/core/error.hpp"
#include "graspmap/core/random.hpp"

namespace graspmap::sim {

const char* toString(Condition c) {
  switch (c) {
    case Condition::Manual:
      return "manual";
    case Condition::TriggerWhenNear:
      return "trigger-when-near";
    case Condition::TriggerWhenFar:
      return "trigger-when-far";
  }
  return "unknown";
}
const char* toString(Mapping m) {
  return m == Mapping::Undistorted ? "undistorted" : "distorted";
}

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

const char* toString(DistortionReading r) {
  return r == DistortionReading::PerCommand ? "per-command" : "fixed";
}

Eigen::Matrix3d fixedDistortion(const Eigen::Vector3d& to_goal, double gamma) noexcept {
  Eigen::Matrix3d M = Eigen::Matrix3d::Identity();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      if (i == j) continue;
      const double away = to_goal[i] >= 0 ? -1.0 : 1.0;     // as in distort: pushes away along axis i
      const double towards = to_goal[j] >= 0 ? 1.0 : -1.0;  // ... for a command towards the goal
      M(i, j) = gamma * away * towards;
    }
  return M;
}

double surfaceDistance(const map::GraspMap& m, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  const Eigen::Vector3f pf = p.cast<float>();
  for (const auto& s : m.object.sample_points) best = std::min(best, static_cast<double>((s - pf).squaredNorm()));
  return std::isfinite(best) ? std::sqrt(best) : (p - m.object.center_of_mass).norm();
}

Eigen::Vector3d wristFromTcp(const map::GraspMap& m, const Eigen::Vector3d& tcp, const Eigen::Quaterniond& q) {
  return tcp - q.normalized() * m.hand.tcp;
}

// ---- Hand-object contact ------------------------------------------------------------------------

HandObjectCollision::HandObjectCollision(const map::GraspMap& m, double tolerance) : map_(m), tol_(tolerance) {
  if (!(tolerance >= 0.0) || !std::isfinite(tolerance))
    throw InputError("collision tolerance must be a finite value >= 0 m");
  for (const auto& sp : m.hand.proxy_spheres) spheres_.push_back(sp.cast<double>());
  const auto& pts = m.object.sample_points;
  if (pts.empty()) return;
  for (const auto& p : pts) box_.extend(p.cast<double>());
  const Eigen::Vector3d ext = box_.sizes();
  // About 32 cells along the longest side (at least 5 mm, at most 5 cm), at most 2^21 cells: a larger
  // cell where that would give more (a long or large object), counted in floating point before any
  // conversion to an integer.
  h_ = std::clamp(ext.maxCoeff() / 32.0, 0.005, 0.05);
  constexpr double kMaxCells = 2097152.0;  // 2^21
  auto count = [&](double h) {
    return (std::floor(ext.x() / h) + 1) * (std::floor(ext.y() / h) + 1) * (std::floor(ext.z() / h) + 1);
  };
  if (!std::isfinite(ext.maxCoeff())) throw InputError("the object's surface samples are not finite");
  while (!(count(h_) <= kMaxCells)) h_ *= 1.25;
  origin_ = box_.min();
  nx_ = static_cast<int>(ext.x() / h_) + 1;
  ny_ = static_cast<int>(ext.y() / h_) + 1;
  nz_ = static_cast<int>(ext.z() / h_) + 1;
  const std::size_t cells = static_cast<std::size_t>(nx_) * ny_ * nz_;
  cell_first_.assign(cells + 1, 0);
  std::vector<std::uint32_t> cell_of(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector3d g = (pts[i].cast<double>() - origin_) / h_;
    const int a = std::clamp(static_cast<int>(g.x()), 0, nx_ - 1), b = std::clamp(static_cast<int>(g.y()), 0, ny_ - 1),
              c = std::clamp(static_cast<int>(g.z()), 0, nz_ - 1);
    cell_of[i] = static_cast<std::uint32_t>((static_cast<std::size_t>(c) * ny_ + b) * nx_ + a);
    ++cell_first_[cell_of[i] + 1];
  }
  for (std::size_t c = 0; c < cells; ++c) cell_first_[c + 1] += cell_first_[c];
  cell_samples_.resize(pts.size());
  std::vector<std::uint32_t> fill(cell_first_.begin(), cell_first_.end() - 1);
  for (std::size_t i = 0; i < pts.size(); ++i) cell_samples_[fill[cell_of[i]]++] = static_cast<std::uint32_t>(i);
}

double HandObjectCollision::nearestSample(const Eigen::Vector3d& p, double max_distance, std::size_t* index) const {
  double best2 = std::numeric_limits<double>::infinity();
  std::size_t best_i = 0;
  if (cell_samples_.empty()) return best2;
  const Eigen::Vector3f pf = p.cast<float>();
  const Eigen::Vector3d g = (p - origin_) / h_;
  const int ci = static_cast<int>(std::floor(g.x())), cj = static_cast<int>(std::floor(g.y())),
            ck = static_cast<int>(std::floor(g.z()));
  const int kmax = std::max({std::abs(ci), std::abs(nx_ - 1 - ci), std::abs(cj), std::abs(ny_ - 1 - cj), std::abs(ck),
                             std::abs(nz_ - 1 - ck)});
  const auto& pts = map_.object.sample_points;
  auto visit = [&](int i, int j, int l) {
    if (i < 0 || j < 0 || l < 0 || i >= nx_ || j >= ny_ || l >= nz_) return;
    const std::size_t c = (static_cast<std::size_t>(l) * ny_ + j) * nx_ + i;
    for (std::uint32_t s = cell_first_[c]; s < cell_first_[c + 1]; ++s) {
      const double d2 = static_cast<double>((pts[cell_samples_[s]] - pf).squaredNorm());
      if (d2 < best2 || (d2 == best2 && cell_samples_[s] < best_i)) {
        best2 = d2;
        best_i = cell_samples_[s];
      }
    }
  };
  for (int k = 0; k <= kmax; ++k) {
    for (int dx = -k; dx <= k; ++dx)
      for (int dy = -k; dy <= k; ++dy) {
        if (std::abs(dx) == k || std::abs(dy) == k) {
          for (int dz = -k; dz <= k; ++dz) visit(ci + dx, cj + dy, ck + dz);
        } else {
          visit(ci + dx, cj + dy, ck - k);
          if (k > 0) visit(ci + dx, cj + dy, ck + k);
        }
      }
    // Every sample not visited yet is at least k h away from p.
    const double reach = k * h_;
    if (best2 <= reach * reach || reach >= max_distance) break;
  }
  if (!std::isfinite(best2)) return best2;
  if (index) *index = best_i;
  return std::sqrt(best2);
}

bool HandObjectCollision::sphereCollides(const Eigen::Vector3d& c, double r) const {
  if (cell_samples_.empty()) return false;
  const bool in_box = box_.contains(c);
  if (!in_box && box_.exteriorDistance(c) >= r - tol_) return false;  // outside the object and no sample within reach
  std::size_t i = 0;
  // Outside the samples' box the centre is outside the object: only "a sample inside the sphere" counts.
  const double d = nearestSample(c, in_box ? std::numeric_limits<double>::infinity() : r, &i);
  if (!std::isfinite(d)) return false;
  if (d < r - tol_) return true;
  if (!in_box) return false;
  const Eigen::Vector3d s = map_.object.sample_points[i].cast<double>(),
                        n = map_.object.sample_normals[i].cast<double>();
  return n.dot(c - s) < 0.0;  // the centre is on the inner side of the nearest sample's tangent plane
}

bool HandObjectCollision::collides(const Eigen::Vector3d& wrist, const Eigen::Quaterniond& q,
                                   const std::vector<std::uint8_t>* ignore) const {
  if (spheres_.empty() || cell_samples_.empty()) return false;
  const Eigen::Matrix3d R = q.normalized().toRotationMatrix();
  for (std::size_t k = 0; k < spheres_.size(); ++k) {
    if (ignore && k < ignore->size() && (*ignore)[k]) continue;
    if (sphereCollides(wrist + R * spheres_[k].head<3>(), spheres_[k].w())) return true;
  }
  return false;
}

std::vector<std::uint8_t> HandObjectCollision::collidingSpheres(const Eigen::Vector3d& wrist,
                                                                const Eigen::Quaterniond& q) const {
  std::vector<std::uint8_t> out(spheres_.size(), 0);
  const Eigen::Matrix3d R = q.normalized().toRotationMatrix();
  for (std::size_t k = 0; k < spheres_.size(); ++k)
    out[k] = sphereCollides(wrist + R * spheres_[k].head<3>(), spheres_[k].w()) ? 1 : 0;
  return out;
}

// ---- Simulation -----------------------------------------------------------------------------------

namespace {

/// The arm that carries the hand in a trial (SimConfig::arm): hand poses taken to its base frame, its
/// configuration tracked by IK.
class ArmCarrier {
 public:
  explicit ArmCarrier(const ArmSetup& setup) : setup_(setup) {
    track_.restarts = 0;  // small steps from the last configuration: one start
    track_.max_iterations = 40;
    reach_.restarts = 40;  // a pose far from the current configuration: restarts
  }

  /// The selector's reach filter (when the set-up asks for it), then IK of the start pose with
  /// restarts. False when the arm cannot reach the start; otherwise the selector gets the configuration.
  bool start(fixture::TargetSelector& selector, const Eigen::Vector3d& wrist, const Eigen::Quaterniond& q) {
    fixture::ReachFilter f;
    f.reach = setup_.reach;
    f.object_in_base = setup_.object_in_base;
    f.min_fraction = setup_.min_fraction;
    if (!setup_.path_aware) f.max_path_waypoints = 0;
    if (setup_.reach_filter) selector.setReachFilter(f);
    const arm::IkResult r = arm::solveIk(setup_.reach->arm, handInBase(wrist, q), {}, reach_);
    if (r.status != arm::IkStatus::Converged) return false;
    q_ = r.q;
    selector.setArmConfiguration(q_);
    return true;
  }

  /// Whether IK with restarts from the current configuration reaches the hand pose (which it leaves).
  [[nodiscard]] bool reaches(const Eigen::Vector3d& wrist, const Eigen::Quaterniond& q) const {
    return arm::solveIk(setup_.reach->arm, handInBase(wrist, q), q_, reach_).status == arm::IkStatus::Converged;
  }

  /// One tracking step (one IK start from the current configuration): true, with the configuration
  /// moved, when the arm follows the hand there.
  bool follow(const Eigen::Vector3d& wrist, const Eigen::Quaterniond& q) {
    const arm::IkResult r = arm::solveIk(setup_.reach->arm, handInBase(wrist, q), q_, track_);
    if (r.status != arm::IkStatus::Converged) {
      ++blocked_in_a_row_;
      return false;
    }
    blocked_in_a_row_ = 0;
    q_ = r.q;
    return true;
  }

  /// After a check at which the arm could not follow the hand towards `target` (TCP p, orientation
  /// q): with the path-aware filter, once that happened ArmSetup::retarget_after times in a row the
  /// selector drops the target (remembered as unreachable from here) and falls back to the next-best
  /// one from the arm's configuration. True, with `target` replaced, when it did; with no other
  /// candidate the target stays and the arm keeps trying.
  bool fallBack(fixture::TargetSelector& selector, fixture::Target& target, const Eigen::Vector3d& p,
                const Eigen::Quaterniond& q, const Eigen::Vector3d& v_user, const Eigen::Quaterniond& q_init) {
    if (!setup_.reach_filter || !setup_.path_aware || blocked_in_a_row_ < setup_.retarget_after) return false;
    blocked_in_a_row_ = 0;
    selector.excludePose(target.pose);
    selector.setArmConfiguration(q_);
    const fixture::Target next = selector.select(p, q, v_user, q_init);
    if (!next.valid) {
      selector.includePose(target.pose);
      selector.keep(target);
      return false;
    }
    target = next;
    return true;
  }

  /// After a failed trial in which the arm stopped the hand (Metrics::arm_blocked) on the way to a
  /// target nobody verified (no reach filter): when IK with restarts does not reach that target, the
  /// trial failed because the arm cannot reach the target grasp, the paper's failure, not because the
  /// tracking stalled (docs/arm.md, "Unreachable on the way").
  void classifyStall(Metrics& out, const fixture::Target& target) const {
    if (out.success || out.arm_blocked == 0 || !target.valid || target.arm_q.size() != 0) return;
    if (reaches(target.position, target.orientation)) return;
    out.failure = std::string(kArmCannotReachTarget) + " (it stopped the hand on the way)";
    out.arm_unreachable = true;
  }

  [[nodiscard]] const Eigen::VectorXd& configuration() const { return q_; }

 private:
  [[nodiscard]] Eigen::Isometry3d handInBase(const Eigen::Vector3d& wrist, const Eigen::Quaterniond& rot) const {
    return setup_.object_in_base * (Eigen::Translation3d(wrist) * rot);
  }

  const ArmSetup& setup_;
  arm::IkOptions track_;
  arm::IkOptions reach_;
  Eigen::VectorXd q_;
  int blocked_in_a_row_ = 0;  // consecutive checks at which the arm could not follow
};

/// The command as the hand receives it: Eq. 12 in the configured reading when distorted (`fixed`:
/// the fixed reading's matrix, made once per trial from the direction to the goal at the start).
Eigen::Vector3d mappedCommand(const SimConfig& cfg, const Eigen::Vector3d& v, const Eigen::Vector3d& to_goal,
                              const Eigen::Matrix3d& fixed) {
  if (cfg.mapping != Mapping::Distorted) return v;
  if (cfg.distortion == DistortionReading::PerCommand) return distort(v, to_goal);
  const Eigen::Vector3d w = fixed * v;
  return w.norm() > 1e-15 && v.norm() > 1e-15 ? Eigen::Vector3d(w * (v.norm() / w.norm())) : v;
}

/// The autonomous motion after the trigger: the TCP to the target's TCP at auto_speed, the
/// orientation at the bounded rate.
fixture::MapperOutput graspMotion(const SimConfig& cfg, const fixture::Target& target, const Eigen::Vector3d& p,
                                  const Eigen::Quaterniond& q, double max_turn) {
  fixture::MapperOutput mo;
  const Eigen::Vector3d e = target.tcp - p;
  const double step = cfg.auto_speed * cfg.dt;
  mo.v_res = e.norm() > step ? Eigen::Vector3d(e.normalized() * cfg.auto_speed) : Eigen::Vector3d(e / cfg.dt);
  mo.orientation = fixture::turnToward(q, target.orientation, max_turn);
  mo.zone = fixture::Zone::Grasp;
  mo.alpha = 1.0;
  return mo;
}

/// The outcome of a trial that did not succeed: the failure text, the time limit as its time.
void markUnsuccessful(Metrics& out, bool triggered, double time_limit) {
  out.failure = triggered ? "grasp not completed within the time limit" : "not triggered within the time limit";
  if (out.collisions > 0) out.failure += " (the hand was stopped at contact with the object)";
  if (out.arm_blocked > 0) out.failure += " (the arm could not follow the hand)";
  out.time_to_complete = time_limit;
}

/// The "object turns green" check (run at 100 Hz, from the TCP p; DESIGN.md section 4):
/// trigger-when-far in the buffer zone or closer (|p - p_cm| <= d1 + d2, the zones themselves, never
/// a distance to the surface); manual and trigger-when-near within near_distance of the surface.
bool triggerZone(const map::GraspMap& map, const SimConfig& cfg, const fixture::FixtureConfig& zones,
                 const Eigen::Vector3d& p) {
  if (cfg.condition == Condition::TriggerWhenFar) return (p - map.object.center_of_mass).norm() <= zones.d1 + zones.d2;
  return surfaceDistance(map, p) <= cfg.near_distance;
}

/// The trial's target in its outcome: the stored pose's index, epsilon and q_goal.
void recordTarget(Metrics& out, const map::GraspMap& map, const fixture::Target& target) {
  out.epsilon = map.poses[target.pose].epsilon;
  out.target_pose = target.pose;
  out.q_goal = map.poses[target.pose].q_goal;
}

}  // namespace

Metrics simulate(const map::GraspMap& map, const SimConfig& cfg, const Eigen::Vector3d& p0,
                 const Eigen::Quaterniond& q0, const Operator& op, std::vector<StepRecord>* trace,
                 const HandObjectCollision* collision) {
  Metrics out;
  fixture::FixtureConfig fcfg = cfg.fixture;
  fcfg.period = cfg.dt;  // the mapper runs every simulation step
  fcfg.validate();
  std::unique_ptr<HandObjectCollision> own;
  if (cfg.check_collisions && !collision) {
    own = std::make_unique<HandObjectCollision>(map, cfg.collision_tolerance);
    collision = own.get();
  }
  if (!cfg.check_collisions) collision = nullptr;
  fixture::TargetSelector selector(map, fcfg);
  selector.setPoseMask(cfg.pose_mask);
  fixture::VelocityMapper mapper(fcfg);
  const bool assisted = cfg.condition != Condition::Manual;
  // The arm: the hand pose in its base frame, the configuration tracked by IK at 100 Hz.
  if (cfg.arm && cfg.arm->reach == nullptr) throw InputError("sim: an arm set-up without its reachability map");
  std::optional<ArmCarrier> arm;
  if (cfg.arm) {
    arm.emplace(*cfg.arm);
    if (!arm->start(selector, wristFromTcp(map, p0, q0.normalized()), q0.normalized())) {
      out.failure = "the arm cannot reach the start pose";
      out.arm_unreachable = true;
      out.time_to_complete = cfg.time_limit;
      return out;
    }
  }
  const double max_turn = fcfg.max_angular_rate * cfg.dt;
  Eigen::Vector3d p = p0;  // the TCP
  Eigen::Quaterniond q = q0.normalized();
  const Eigen::Vector3d p_cm = map.object.center_of_mass;
  const Eigen::Matrix3d fixed_distortion = fixedDistortion(p_cm - p0);  // Eq. 12, fixed reading
  fixture::Target target;
  Eigen::Vector3d p_arm = p;  // the last hand pose the arm reached
  Eigen::Quaterniond q_arm = q;
  double path_arm = 0.0;             // the path length when the arm last followed
  std::vector<std::uint8_t> exempt;  // proxy spheres in contact at the target pose (autonomous motion)
  const int steps = static_cast<int>(std::llround(cfg.time_limit / cfg.dt));
  const int sel_every = std::max(1, static_cast<int>(std::llround(cfg.selector_period / cfg.dt)));
  bool triggered = false;
  bool last_blocked = false;  // the operator sees the hand stopped at contact
  double finger_progress = 0.0;
  bool green = triggerZone(map, cfg, fcfg, p);
  if (collision && collision->collides(wristFromTcp(map, p, q), q, nullptr)) {
    // A start inside the object is no trial: nothing after it is physical.
    out.failure = "the hand starts in contact with the object (the start pose collides)";
    out.first_contact_time = 0.0;
    out.time_to_complete = cfg.time_limit;
    return out;
  }
  for (int k = 0; k <= steps; ++k) {
    const double t = k * cfg.dt;
    if (k % sel_every == 0) green = triggerZone(map, cfg, fcfg, p);
    const bool allowed = green && (!assisted || target.valid);
    const auto [v_cmd, press] = op(OperatorInput{t, p, allowed, last_blocked});
    const Eigen::Vector3d v_user = mappedCommand(cfg, v_cmd, p_cm - p, fixed_distortion);
    fixture::MapperOutput mo;
    if (!triggered && press && allowed) {
      triggered = true;
      out.triggered_at = t;
      if (!assisted) {  // manual: the trial ends with the trigger within 0.05 m of the surface
        out.success = true;
        out.time_to_complete = t;
        break;
      }
      // Not verified by the reach filter: the paper's failure when the arm cannot reach it.
      if (arm && target.arm_q.size() == 0 && !arm->reaches(target.position, target.orientation)) {
        out.failure = kArmCannotReachTarget;
        out.arm_unreachable = true;
        out.time_to_complete = cfg.time_limit;
        recordTarget(out, map, target);
        return out;
      }
      // The open hand's spheres that touch the object at the target pose are the ones the grasp
      // closes around (the map checked the closed hand at q_goal): exempt during the grasp motion.
      if (collision) exempt = collision->collidingSpheres(target.position, target.orientation);
    }
    if (!triggered) {
      if (assisted) {
        if (k % sel_every == 0) {
          if (arm) selector.setArmConfiguration(arm->configuration());
          target = selector.select(p, q, v_user, q0);
        }
        mo = mapper.step(p, q, v_user, p_cm, target, q0);
      } else {
        mo.v_res = v_user;
        mo.orientation = q;
        mo.zone = fixture::zoneOf((p - p_cm).norm(), fcfg);
      }
    } else {  // autonomous motion to the target; then the fingers close to q_goal
      mo = graspMotion(cfg, target, p, q, max_turn);
    }
    const Eigen::Vector3d p_next = p + cfg.dt * mo.v_res;
    const Eigen::Quaterniond q_next = mo.orientation;
    const bool moves = (p_next - p).squaredNorm() > 0.0 || q_next.angularDistance(q) > 0.0;
    const bool blocked = collision && moves &&
                         collision->collides(wristFromTcp(map, p_next, q_next), q_next, triggered ? &exempt : nullptr);
    if (trace) {
      trace->push_back({t, p, q, wristFromTcp(map, p, q), blocked, mo.zone, mo.alpha, v_user, mo.v_res,
                        target.valid ? static_cast<std::int64_t>(target.pose) : -1,
                        target.valid ? target.lambda : 0.0});
    }
    last_blocked = blocked;
    if (blocked) {  // stop at contact: the step is not taken
      ++out.collisions;
      if (out.first_contact_time < 0.0) out.first_contact_time = t;
    } else {
      if (!triggered || out.time_to_complete == 0.0) out.path_length += (p_next - p).norm();
      p = p_next;
      q = q_next;
    }
    if (arm && k % sel_every == sel_every - 1) {  // the arm follows the hand, 100 Hz
      if (arm->follow(wristFromTcp(map, p, q), q)) {
        p_arm = p;
        q_arm = q;
        path_arm = out.path_length;
      } else {  // the arm cannot follow: the hand stays where the arm last held it
        ++out.arm_blocked;
        p = p_arm;
        q = q_arm;
        out.path_length = path_arm;  // the undone steps were not travelled
        // With the path-aware filter a target the arm could not follow towards is dropped for the
        // next-best one; after the trigger the autonomous motion goes on to that one.
        if (assisted && target.valid && (triggered || mo.alpha > 0.0) &&
            arm->fallBack(selector, target, p, q, v_user, q0)) {
          ++out.arm_retargets;
          if (triggered) {
            if (collision) exempt = collision->collidingSpheres(target.position, target.orientation);
            out.time_to_complete = 0.0;
            finger_progress = 0.0;
          }
        }
      }
    }
    if (triggered && out.time_to_complete == 0.0 && (p - target.tcp).cwiseAbs().maxCoeff() <= map.sigma / 2) {
      out.time_to_complete = t + cfg.dt;  // the TCP reached the target's voxel
    }
    if (triggered && out.time_to_complete > 0.0) {
      finger_progress += cfg.finger_speed * cfg.dt;
      if (finger_progress >= 1.0 && q.angularDistance(target.orientation) < 1e-3 && (p - target.tcp).norm() < 1e-6) {
        out.success = true;
        out.grasp_closed_at = t + cfg.dt;
        break;
      }
    }
  }
  if (!out.success) markUnsuccessful(out, triggered, cfg.time_limit);
  if (assisted && target.valid) recordTarget(out, map, target);
  if (arm && assisted) arm->classifyStall(out, target);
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

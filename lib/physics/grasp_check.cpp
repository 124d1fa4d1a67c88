// The physics protocol in MuJoCo (include/graspmap/physics/grasp_check.hpp, docs/physics.md).
#include "graspmap/physics/grasp_check.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <mutex>
#include <stdexcept>

#include "graspmap/core/error.hpp"
#include "graspmap/hand/kinematics.hpp"

namespace graspmap::physics {

namespace {

// MuJoCo reports fatal errors through a global hook (default: print and exit) and warnings through
// another (default: print). Errors become exceptions; warnings are read from mjData's counters.
void throwError(const char* msg) {
  throw std::runtime_error(std::string("MuJoCo: ") + msg);
}
void ignoreWarning(const char*) {}
void installHandlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    mju_user_error = throwError;
    mju_user_warning = ignoreWarning;
  });
}

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;
using DataPtr = std::unique_ptr<mjData, DataDeleter>;

/// Compiles XML held in memory (through MuJoCo's virtual file system); null with `error` set on failure.
ModelPtr loadXml(const std::string& xml, std::string& error) {
  installHandlers();
  auto vfs = std::make_unique<mjVFS>();  // ~2 MB of name table: never on the stack
  mj_defaultVFS(vfs.get());
  const char* name = "graspmap_scene.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), name, static_cast<int>(xml.size())) != 0) {
    error = "cannot allocate MuJoCo's virtual file";
    return nullptr;
  }
  const int id = mj_findFileVFS(vfs.get(), name);
  std::memcpy(vfs->filedata[id], xml.data(), xml.size());
  char err[1024] = "";
  ModelPtr m(mj_loadXML(name, vfs.get(), err, sizeof err));
  mj_deleteVFS(vfs.get());
  if (!m) error = err[0] != '\0' ? err : "mj_loadXML failed without a message";
  return m;
}

int id(const mjModel* m, int type, const std::string& name) {
  const int i = mj_name2id(m, type, name.c_str());
  if (i < 0)
    throw InputError("physics: the MJCF has no element '" + name + "' (not built by buildMjcf for this hand?)");
  return i;
}

/// Deepest hand-object penetration among the current contacts (m, >= 0), and their count.
std::pair<double, int> handObjectContacts(const mjModel* m, const mjData* d, int object_body) {
  double deepest = 0.0;
  int n = 0;
  for (int c = 0; c < d->ncon; ++c) {
    const mjContact& con = d->contact[c];
    // The object's geoms sit on its welded block bodies: their root-ward weld is the object body.
    const bool a = m->body_weldid[m->geom_bodyid[con.geom1]] == object_body;
    const bool b = m->body_weldid[m->geom_bodyid[con.geom2]] == object_body;
    if (a == b) continue;
    ++n;
    deepest = std::max(deepest, -con.dist);
  }
  return {deepest, n};
}

bool unstable(const mjData* d) {
  return d->warning[mjWARN_BADQACC].number > 0 || d->warning[mjWARN_BADQVEL].number > 0 ||
         d->warning[mjWARN_BADQPOS].number > 0;
}
bool overflow(const mjData* d) {
  return d->warning[mjWARN_CONTACTFULL].number > 0 || d->warning[mjWARN_CNSTRFULL].number > 0;
}

std::string fmt(const char* f, double a, double b = 0.0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, f, a, b);
  return buf;
}

struct HandIndex {
  // Per finger: qpos address of every joint; actuator id of every actuated joint.
  std::vector<std::vector<int>> qpos, actuator;
};

HandIndex indexHand(const mjModel* m, const hand::HandModel& hand) {
  HandIndex h;
  for (const hand::Finger& f : hand.fingers) {
    std::vector<int> q, a;
    for (const hand::Joint& jt : f.joints) q.push_back(m->jnt_qposadr[id(m, mjOBJ_JOINT, f.name + "_" + jt.name)]);
    for (const int k : f.actuated)
      a.push_back(id(m, mjOBJ_ACTUATOR, f.name + "_" + f.joints[static_cast<std::size_t>(k)].name));
    h.qpos.push_back(q);
    h.actuator.push_back(a);
  }
  return h;
}

void setHand(const hand::HandModel& hand, const HandIndex& h, const std::vector<Eigen::VectorXd>& q_act, mjData* d,
             bool qpos, bool ctrl) {
  for (std::size_t f = 0; f < hand.fingers.size(); ++f) {
    if (qpos) {
      const Eigen::VectorXd q = hand::expandJoints(hand.fingers[f], q_act[f]);
      for (std::size_t j = 0; j < h.qpos[f].size(); ++j) d->qpos[h.qpos[f][j]] = q[static_cast<Eigen::Index>(j)];
    }
    if (ctrl) {
      for (std::size_t k = 0; k < h.actuator[f].size(); ++k)
        d->ctrl[h.actuator[f][k]] = q_act[f][static_cast<Eigen::Index>(k)];
    }
  }
}

std::vector<Eigen::VectorXd> blend(const std::vector<Eigen::VectorXd>& a, const std::vector<Eigen::VectorXd>& b,
                                   double t) {
  std::vector<Eigen::VectorXd> r(a.size());
  for (std::size_t f = 0; f < a.size(); ++f) r[f] = a[f] + t * (b[f] - a[f]);
  return r;
}

Eigen::Vector3d bodyPos(const mjData* d, int b) {
  return {d->xpos[3 * b], d->xpos[3 * b + 1], d->xpos[3 * b + 2]};
}
Eigen::Quaterniond bodyQuat(const mjData* d, int b) {
  return {d->xquat[4 * b], d->xquat[4 * b + 1], d->xquat[4 * b + 2], d->xquat[4 * b + 3]};
}

}  // namespace

MjcfSummary inspectMjcf(const std::string& mjcf) {
  MjcfSummary s;
  const ModelPtr m = loadXml(mjcf, s.error);
  if (!m) return s;
  s.bodies = m->nbody;
  s.joints = m->njnt;
  s.geoms = m->ngeom;
  s.actuators = m->nu;
  s.equalities = m->neq;
  const int ob = mj_name2id(m.get(), mjOBJ_BODY, "object");
  if (ob >= 0) s.object_mass = m->body_mass[ob];
  return s;
}

GraspCheckResult checkGrasp(const std::string& mjcf, const hand::HandModel& hand, const GraspPose& pose,
                            const PhysicsOptions& options) {
  options.validate();
  std::string error;
  const ModelPtr model = loadXml(mjcf, error);
  if (!model) throw InputError("physics: MuJoCo refused the scene: " + error);
  mjModel* m = model.get();
  const DataPtr data(mj_makeData(m));
  mjData* d = data.get();
  const int object_body = id(m, mjOBJ_BODY, "object");
  const HandIndex hi = indexHand(m, hand);
  if (pose.q_goal.size() != hand.fingers.size() || pose.closes.size() != hand.fingers.size()) {
    throw InputError("physics: the grasp pose does not match hand " + hand.name);
  }

  // Open: the actuated joints at 0 clamped into their limits (the hand files' open hand); fingers
  // that take no part hold their q_goal (rest) from the start. Squeezed: past q_goal along the
  // closing direction, the joint travelling most moving `squeeze` further, clamped to the limits.
  std::vector<Eigen::VectorXd> q_open(hand.fingers.size()), q_squeezed(hand.fingers.size());
  for (std::size_t f = 0; f < hand.fingers.size(); ++f) {
    const hand::Finger& finger = hand.fingers[f];
    if (pose.q_goal[f].size() != finger.dofs())
      throw InputError("physics: q_goal of finger " + finger.name + " has the wrong size");
    const Eigen::VectorXd lo = finger.lowerLimits(), hi_l = finger.upperLimits();
    q_open[f] = pose.closes[f] ? Eigen::VectorXd(Eigen::VectorXd::Zero(finger.dofs()).cwiseMax(lo).cwiseMin(hi_l))
                               : pose.q_goal[f];
    const Eigen::VectorXd dir = pose.q_goal[f] - q_open[f];
    const double n = dir.size() > 0 ? dir.cwiseAbs().maxCoeff() : 0.0;
    q_squeezed[f] = n > 1e-9 ? Eigen::VectorXd((pose.q_goal[f] + options.squeeze / n * dir).cwiseMax(lo).cwiseMin(hi_l))
                             : pose.q_goal[f];
  }

  GraspCheckResult r;
  // Penetration with the hand at q_goal, then open (the start).
  mj_resetData(m, d);
  setHand(hand, hi, pose.q_goal, d, true, true);
  mj_forward(m, d);
  r.penetration_goal = handObjectContacts(m, d, object_body).first;
  mj_resetData(m, d);
  setHand(hand, hi, q_open, d, true, true);
  mj_forward(m, d);
  r.penetration_open = handObjectContacts(m, d, object_body).first;
  if (r.penetration_open > options.max_penetration) {
    r.failure = fmt("penetration %.1f mm with the hand open (limit %.1f mm)", 1e3 * r.penetration_open,
                    1e3 * options.max_penetration);
    return r;
  }
  if (r.penetration_goal > options.max_penetration) {
    r.failure =
        fmt("penetration %.1f mm at q_goal (limit %.1f mm)", 1e3 * r.penetration_goal, 1e3 * options.max_penetration);
    return r;
  }
  r.simulated = true;

  // Closing: straight joint path open -> q_goal, then -> squeezed, then held.
  const Eigen::Vector3d p0 = bodyPos(d, object_body);
  const Eigen::Quaterniond r0 = bodyQuat(d, object_body);
  const auto steps = [&](double t) { return std::max(1L, std::lround(t / options.timestep)); };
  const long n_close = steps(options.close_time);
  const long n_squeeze = options.squeeze_time > 0 ? steps(options.squeeze_time) : 0;
  const long n_settle = options.settle_time > 0 ? steps(options.settle_time) : 0;
  auto track_closing = [&] {
    r.closing_displacement = std::max(r.closing_displacement, (bodyPos(d, object_body) - p0).norm());
    r.closing_rotation = std::max(r.closing_rotation, bodyQuat(d, object_body).angularDistance(r0));
  };
  for (long s = 0; s < n_close; ++s) {
    setHand(hand, hi, blend(q_open, pose.q_goal, static_cast<double>(s + 1) / static_cast<double>(n_close)), d, false,
            true);
    mj_step(m, d);
    track_closing();
  }
  for (long s = 0; s < n_squeeze; ++s) {
    setHand(hand, hi, blend(pose.q_goal, q_squeezed, static_cast<double>(s + 1) / static_cast<double>(n_squeeze)), d,
            false, true);
    mj_step(m, d);
    track_closing();
  }
  for (long s = 0; s < n_settle; ++s) {
    mj_step(m, d);
    track_closing();
  }
  if (unstable(d)) {
    r.failure = "simulation unstable while closing (MuJoCo reset the state)";
    return r;
  }
  if (overflow(d)) {
    r.failure = "more contacts than MuJoCo's buffers hold (nconmax 500, njmax 2000) while closing";
    return r;
  }
  r.contacts_closed = handObjectContacts(m, d, object_body).second;

  // Pushes, each from the closed state.
  const DataPtr closed(mj_makeData(m));
  mj_copyData(closed.get(), m, d);
  const Eigen::Vector3d pc = bodyPos(closed.get(), object_body);
  const Eigen::Quaterniond rc = bodyQuat(closed.get(), object_body);
  const double force = options.force_per_kg * m->body_mass[object_body];
  const long n_push = steps(options.push_time);
  for (int dir = 0; dir < 6; ++dir) {
    mj_copyData(d, m, closed.get());
    const Eigen::Vector3d f = rc.toRotationMatrix().col(dir / 2) * ((dir % 2 == 0) ? force : -force);
    for (int k = 0; k < 6; ++k) d->xfrc_applied[6 * object_body + k] = k < 3 ? f[k] : 0.0;
    PushResult& pr = r.pushes[static_cast<std::size_t>(dir)];
    for (long s = 0; s < n_push; ++s) {
      mj_step(m, d);
      pr.max_displacement = std::max(pr.max_displacement, (bodyPos(d, object_body) - pc).norm());
      pr.max_rotation = std::max(pr.max_rotation, bodyQuat(d, object_body).angularDistance(rc));
    }
    if (unstable(d) || overflow(d)) {
      r.failure = std::string(unstable(d) ? "simulation unstable" : "contact buffers full") + " under the push along " +
                  kDirectionNames[static_cast<std::size_t>(dir)];
      return r;
    }
  }
  for (int dir = 0; dir < 6 && r.failure.empty(); ++dir) {
    const PushResult& pr = r.pushes[static_cast<std::size_t>(dir)];
    const std::string name = kDirectionNames[static_cast<std::size_t>(dir)];
    if (pr.max_displacement >= options.max_displacement) {
      r.failure = "moved " + fmt("%.4f m under the push along ", pr.max_displacement) + name +
                  fmt(" (limit %.3f m)", options.max_displacement);
    } else if (pr.max_rotation >= options.max_rotation) {
      r.failure = "turned " + fmt("%.1f deg under the push along ", pr.max_rotation * 180.0 / M_PI) + name +
                  fmt(" (limit %.1f deg)", options.max_rotation * 180.0 / M_PI);
    }
  }
  r.pass = r.failure.empty();
  return r;
}

}  // namespace graspmap::physics

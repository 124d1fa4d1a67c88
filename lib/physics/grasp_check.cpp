// The physics protocol in MuJoCo (include/graspmap/physics/grasp_check.hpp, docs/physics.md).
#include "graspmap/physics/grasp_check.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <tuple>

#include "graspmap/core/error.hpp"
#include "graspmap/hand/kinematics.hpp"
#include "graspmap/map/physics_results.hpp"

namespace graspmap::physics {

namespace {

// MuJoCo reports fatal errors through a global hook (default: print and exit) and warnings through
// another (default: print). Errors become exceptions; warnings are read from mjData's counters.
void throwError(const char* msg) {
  throw std::runtime_error(std::string("MuJoCo: ") + msg);
}
void ignoreWarning(const char*) {}

/// Lower bound of the distance between geom `o` and box `b` is above `gap`: a conservative test
/// (never true for geoms closer than `gap`). Separating axes: the box's three axes, with the other
/// geom's extent along each (sphere: radius; capsule: half-length projected plus radius; box:
/// projected half-extents; anything else: its bounding sphere).
bool separatedFromBox(const mjModel* m, const mjData* d, int b, int o, mjtNum gap) {
  const mjtNum* R = d->geom_xmat + 9 * b;
  const mjtNum* c = d->geom_xpos + 3 * b;
  const mjtNum* p = d->geom_xpos + 3 * o;
  const mjtNum* Ro = d->geom_xmat + 9 * o;
  const mjtNum* h = m->geom_size + 3 * b;
  const mjtNum* so = m->geom_size + 3 * o;
  const mjtNum v[3] = {p[0] - c[0], p[1] - c[1], p[2] - c[2]};
  mjtNum outside2 = 0.0;  // squared distance of o's centre from the box (for the sphere bound)
  bool separated_axis = false;
  for (int a = 0; a < 3; ++a) {
    // Box axis a in world coordinates is column a of R (row-major 3x3).
    const mjtNum ax[3] = {R[a], R[3 + a], R[6 + a]};
    const mjtNum l = ax[0] * v[0] + ax[1] * v[1] + ax[2] * v[2];
    const mjtNum e = std::fabs(l) - h[a];
    if (e > 0) outside2 += e * e;
    mjtNum extent;
    switch (m->geom_type[o]) {
      case mjGEOM_SPHERE:
        extent = so[0];
        break;
      case mjGEOM_CAPSULE: {
        const mjtNum dz = std::fabs(ax[0] * Ro[2] + ax[1] * Ro[5] + ax[2] * Ro[8]);  // |axis . capsule z|
        extent = so[1] * dz + so[0];
        break;
      }
      case mjGEOM_BOX:
        extent = 0.0;
        for (int k = 0; k < 3; ++k) extent += so[k] * std::fabs(ax[0] * Ro[k] + ax[1] * Ro[3 + k] + ax[2] * Ro[6 + k]);
        break;
      default:
        extent = m->geom_rbound[o];
        break;
    }
    if (e > extent + gap) separated_axis = true;
  }
  if (separated_axis) return true;
  const mjtNum r = m->geom_rbound[o] + gap;
  return m->geom_rbound[o] > 0 && outside2 > r * r;
}

/// The contact filter: MuJoCo 2.2's own rules (bitmask, same weld body, parent weld body), then a
/// conservative separation test against box geoms (the object's pieces). A rejected pair is farther
/// apart than its margin, where the narrow phase finds no contact either: the filter only saves
/// narrow-phase calls and leaves the simulation unchanged (tested: same trajectory without it).
int contactFilter(const mjModel* m, mjData* d, int g1, int g2) {
  const int ct1 = m->geom_contype[g1], ca1 = m->geom_conaffinity[g1];
  const int ct2 = m->geom_contype[g2], ca2 = m->geom_conaffinity[g2];
  if (!(ct1 & ca2) && !(ct2 & ca1)) return 1;
  const int w1 = m->body_weldid[m->geom_bodyid[g1]], w2 = m->body_weldid[m->geom_bodyid[g2]];
  if (w1 == w2) return 1;
  const int p1 = m->body_weldid[m->body_parentid[w1]], p2 = m->body_weldid[m->body_parentid[w2]];
  if (!(m->opt.disableflags & mjDSBL_FILTERPARENT) && w1 && w2 && (w1 == p2 || w2 == p1)) return 1;
  if (m->nnumeric < 1 || m->numeric_data[0] == 0) return 0;  // custom numeric "graspmap_midphase" (buildMjcf)
  const mjtNum gap = std::max(m->geom_margin[g1], m->geom_margin[g2]) + 1e-9;
  // Bounding spheres first (MuJoCo's own next test; cheap and rejects most pairs).
  if (m->geom_rbound[g1] > 0 && m->geom_rbound[g2] > 0) {
    const mjtNum* a = d->geom_xpos + 3 * g1;
    const mjtNum* b = d->geom_xpos + 3 * g2;
    const mjtNum dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
    const mjtNum r = m->geom_rbound[g1] + m->geom_rbound[g2] + gap;
    if (dx * dx + dy * dy + dz * dz > r * r) return 1;
  }
  if (m->geom_type[g1] == mjGEOM_BOX && separatedFromBox(m, d, g1, g2, gap)) return 1;
  if (m->geom_type[g2] == mjGEOM_BOX && separatedFromBox(m, d, g2, g1, gap)) return 1;
  return 0;
}

void installHandlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    mju_user_error = throwError;
    mju_user_warning = ignoreWarning;
    mjcb_contactfilter = contactFilter;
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
  ModelPtr m;
  try {
    m.reset(mj_loadXML(name, vfs.get(), err, sizeof err));
  } catch (const std::exception& e) {
    std::snprintf(err, sizeof err, "%s", e.what());
  }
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

std::vector<Eigen::VectorXd> blend(const std::vector<Eigen::VectorXd>& a, const std::vector<Eigen::VectorXd>& b,
                                   double t) {
  std::vector<Eigen::VectorXd> r(a.size());
  for (std::size_t f = 0; f < a.size(); ++f) r[f] = a[f] + t * (b[f] - a[f]);
  return r;
}

GraspPose neutralPose(const hand::HandModel& hand) {
  GraspPose p;
  for (const auto& f : hand.fingers) {
    p.q_goal.push_back(f.restConfiguration());
    p.closes.push_back(false);
    p.contact_normal.push_back(Eigen::Vector3d::Zero());
  }
  return p;
}

}  // namespace

static_assert(kFailureCodes == map::kPhysicsFailureCodes, "physics::Failure and the results file's codes");

const char* toString(Failure f) noexcept {
  return map::failureName(static_cast<std::uint8_t>(f));
}

double GraspCheckResult::maxPregraspBackoff() const {
  double w = 0.0;
  for (const Pregrasp& p : pregrasp) w = std::max(w, p.opening > 0.0 ? 0.0 : p.backoff);
  return w;
}
double GraspCheckResult::maxPregraspOpening() const {
  double w = 0.0;
  for (const Pregrasp& p : pregrasp) w = std::max(w, p.opening);
  return w;
}
double GraspCheckResult::worstDisplacement() const {
  double w = 0.0;
  for (const PushResult& p : pushes) w = std::max(w, p.max_displacement);
  return w;
}
double GraspCheckResult::worstRotation() const {
  double w = 0.0;
  for (const PushResult& p : pushes) w = std::max(w, p.max_rotation);
  return w;
}

// ---- Scene and workspace -----------------------------------------------------------------------

struct Scene::Impl {
  ModelPtr model;
  hand::HandModel hand;
  PhysicsOptions options;
  double torque_scale = 0.0;
  double compile_seconds = 0.0;
  int object_body = -1, object_qpos = -1, object_dof = -1, mocap = -1;
  // Per finger: qpos address of every joint; actuator id of every actuated joint.
  std::vector<std::vector<int>> qpos, actuator;
  std::vector<int> hand_dofs;            // dof addresses of every hand joint
  std::vector<int> hand_qpos;            // qpos addresses of every hand joint, MJCF order
  std::vector<std::string> joint_names;  // likewise
  // Per geom: the finger whose closing moves it (a geom on one of its joint bodies), -1 otherwise
  // (the object, the palm, the finger bases).
  std::vector<int> geom_finger;
};

struct Workspace::Impl {
  const Scene::Impl* scene = nullptr;
  DataPtr data;
  // The closed state (restored before every push): what mj_step reads besides the model.
  std::vector<mjtNum> qpos, qvel, act, ctrl, warmstart;
  mjtNum time = 0.0;
};

Scene::Scene(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Scene::Scene(Scene&&) noexcept = default;
Scene& Scene::operator=(Scene&&) noexcept = default;
Scene::~Scene() = default;

Scene::Scene(const hand::HandModel& hand, const ObjectBody& object, const PhysicsOptions& options)
    : Scene(fromMjcf(buildMjcf(hand, object, neutralPose(hand), options), hand, options, object.torque_scale)) {}

Scene Scene::fromMjcf(const std::string& mjcf, const hand::HandModel& hand, const PhysicsOptions& options,
                      double torque_scale) {
  options.validate();
  auto impl = std::make_unique<Impl>();
  std::string error;
  const auto t0 = std::chrono::steady_clock::now();
  impl->model = loadXml(mjcf, error);
  impl->compile_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!impl->model) throw InputError("physics: MuJoCo refused the scene: " + error);
  const mjModel* m = impl->model.get();
  impl->hand = hand;
  impl->options = options;
  impl->torque_scale = torque_scale;
  impl->object_body = id(m, mjOBJ_BODY, "object");
  const int free_joint = m->body_jntadr[impl->object_body];
  if (free_joint < 0 || m->jnt_type[free_joint] != mjJNT_FREE)
    throw InputError("physics: body 'object' has no free joint");
  impl->object_qpos = m->jnt_qposadr[free_joint];
  impl->object_dof = m->jnt_dofadr[free_joint];
  impl->mocap = m->body_mocapid[id(m, mjOBJ_BODY, "hand")];
  if (impl->mocap < 0) throw InputError("physics: body 'hand' is not a mocap body");
  for (const hand::Finger& f : hand.fingers) {
    std::vector<int> q, a;
    for (const hand::Joint& jt : f.joints) {
      const int j = id(m, mjOBJ_JOINT, f.name + "_" + jt.name);
      q.push_back(m->jnt_qposadr[j]);
      impl->hand_qpos.push_back(m->jnt_qposadr[j]);
      impl->hand_dofs.push_back(m->jnt_dofadr[j]);
      impl->joint_names.push_back(f.name + "_" + jt.name);
    }
    for (const int k : f.actuated)
      a.push_back(id(m, mjOBJ_ACTUATOR, f.name + "_" + f.joints[static_cast<std::size_t>(k)].name));
    impl->qpos.push_back(q);
    impl->actuator.push_back(a);
  }
  impl->geom_finger.assign(static_cast<std::size_t>(m->ngeom), -1);
  for (std::size_t f = 0; f < hand.fingers.size(); ++f) {
    for (const hand::Joint& jt : hand.fingers[f].joints) {
      const int body = id(m, mjOBJ_BODY, hand.fingers[f].name + "_" + jt.name);
      for (int g = m->body_geomadr[body]; g >= 0 && g < m->body_geomadr[body] + m->body_geomnum[body]; ++g)
        impl->geom_finger[static_cast<std::size_t>(g)] = static_cast<int>(f);
    }
  }
  // The trajectory CSV's columns are the qpos layout (docs/physics.md "Replay"): the object's free
  // joint (7 values), then the hand joints finger by finger in chain order.
  for (std::size_t j = 0; j < impl->hand_qpos.size(); ++j) {
    if (impl->object_qpos != 0 || impl->hand_qpos[j] != static_cast<int>(7 + j) ||
        m->nq != static_cast<int>(7 + impl->hand_qpos.size())) {
      throw InputError("physics: the MJCF's joints are not in buildMjcf's order (object free joint, then the hand's)");
    }
  }
  return Scene(std::move(impl));
}

const hand::HandModel& Scene::hand() const {
  return impl_->hand;
}
const PhysicsOptions& Scene::options() const {
  return impl_->options;
}
double Scene::objectMass() const {
  return impl_->model->body_subtreemass[impl_->object_body];
}
int Scene::geoms() const {
  return impl_->model->ngeom;
}
int Scene::bodies() const {
  return impl_->model->nbody;
}
double Scene::compileSeconds() const {
  return impl_->compile_seconds;
}

Workspace::Workspace(const Scene& scene) : impl_(std::make_unique<Impl>()) {
  impl_->scene = &scene.impl();
  impl_->data.reset(mj_makeData(scene.impl().model.get()));
  if (!impl_->data) throw std::runtime_error("MuJoCo: mj_makeData failed");
}
Workspace::Workspace(Workspace&&) noexcept = default;
Workspace& Workspace::operator=(Workspace&&) noexcept = default;
Workspace::~Workspace() = default;

// ---- The protocol --------------------------------------------------------------------------------

namespace {

class Run {
 public:
  Run(const Scene::Impl& s, Workspace::Impl& w, Trajectory* t)
      : s_(s), w_(w), m_(s.model.get()), d_(w.data.get()), traj_(t) {}

  void reset(const GraspPose& pose) {
    mj_resetData(m_, d_);
    for (int k = 0; k < 3; ++k) d_->mocap_pos[3 * s_.mocap + k] = pose.hand_pose.translation()[k];
    Eigen::Quaterniond q(pose.hand_pose.linear());
    q.normalize();
    if (q.w() < 0) q.coeffs() = -q.coeffs();
    const mjtNum wxyz[4] = {q.w(), q.x(), q.y(), q.z()};
    std::copy(wxyz, wxyz + 4, d_->mocap_quat + 4 * s_.mocap);
  }
  void setHand(const std::vector<Eigen::VectorXd>& q_act, bool qpos) {
    for (std::size_t f = 0; f < s_.hand.fingers.size(); ++f) {
      if (qpos) {
        const Eigen::VectorXd q = hand::expandJoints(s_.hand.fingers[f], q_act[f]);
        for (std::size_t j = 0; j < s_.qpos[f].size(); ++j) d_->qpos[s_.qpos[f][j]] = q[static_cast<Eigen::Index>(j)];
      }
      for (std::size_t k = 0; k < s_.actuator[f].size(); ++k)
        d_->ctrl[s_.actuator[f][k]] = q_act[f][static_cast<Eigen::Index>(k)];
    }
  }
  /// Deepest hand-object penetration among the current contacts (m, >= 0), and their count.
  [[nodiscard]] std::pair<double, int> contacts() const {
    double deepest = 0.0;
    int n = 0;
    for (int c = 0; c < d_->ncon; ++c) {
      const mjContact& con = d_->contact[c];
      // The object's geoms sit on its welded block bodies: their weld body is the object body.
      const bool a = m_->body_weldid[m_->geom_bodyid[con.geom1]] == s_.object_body;
      const bool b = m_->body_weldid[m_->geom_bodyid[con.geom2]] == s_.object_body;
      if (a == b) continue;
      ++n;
      deepest = std::max(deepest, -con.dist);
    }
    return {deepest, n};
  }
  /// Per finger: the deepest contact of the object with a link its closing moves (m; -1: none).
  [[nodiscard]] std::vector<double> fingerContacts() const {
    std::vector<double> deepest(s_.hand.fingers.size(), -1.0);
    for (int c = 0; c < d_->ncon; ++c) {
      const mjContact& con = d_->contact[c];
      const bool a = m_->body_weldid[m_->geom_bodyid[con.geom1]] == s_.object_body;
      const bool b = m_->body_weldid[m_->geom_bodyid[con.geom2]] == s_.object_body;
      if (a == b) continue;
      const int f = s_.geom_finger[static_cast<std::size_t>(a ? con.geom2 : con.geom1)];
      if (f >= 0) deepest[static_cast<std::size_t>(f)] = std::max(deepest[static_cast<std::size_t>(f)], -con.dist);
    }
    return deepest;
  }
  [[nodiscard]] Eigen::Vector3d objectPosition() const {
    const mjtNum* p = d_->xpos + 3 * s_.object_body;
    return {p[0], p[1], p[2]};
  }
  [[nodiscard]] Eigen::Quaterniond objectOrientation() const {
    const mjtNum* q = d_->xquat + 4 * s_.object_body;
    return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized();
  }
  /// Displacement and rotation from the start (the object frame at the origin, unrotated).
  [[nodiscard]] std::pair<double, double> motion() const {
    return {objectPosition().norm(), objectOrientation().angularDistance(Eigen::Quaterniond::Identity())};
  }
  /// Object and hand joints slower than the settle speeds.
  [[nodiscard]] bool quiet() const {
    const PhysicsOptions& o = s_.options;
    const mjtNum* v = d_->qvel + s_.object_dof;
    if (v[0] * v[0] + v[1] * v[1] + v[2] * v[2] > o.settle_speed * o.settle_speed) return false;
    if (v[3] * v[3] + v[4] * v[4] + v[5] * v[5] > o.settle_angular_speed * o.settle_angular_speed) return false;
    return std::all_of(s_.hand_dofs.begin(), s_.hand_dofs.end(),
                       [&](int dof) { return std::fabs(d_->qvel[dof]) <= o.settle_angular_speed; });
  }
  void step(const char* phase) {
    mj_step(m_, d_);
    ++steps_;
    if (traj_) record(phase);
  }
  void record(const char* phase) {
    TrajectorySample t;
    t.phase = phase;
    t.time = d_->time;
    t.object_position = objectPosition();
    t.object_orientation = objectOrientation();
    t.q.resize(static_cast<Eigen::Index>(s_.hand_qpos.size()));
    for (std::size_t j = 0; j < s_.hand_qpos.size(); ++j) t.q[static_cast<Eigen::Index>(j)] = d_->qpos[s_.hand_qpos[j]];
    t.contacts = contacts().second;
    traj_->samples.push_back(std::move(t));
  }
  void save() {
    auto copy = [](std::vector<mjtNum>& to, const mjtNum* from, int n) { to.assign(from, from + n); };
    copy(w_.qpos, d_->qpos, m_->nq);
    copy(w_.qvel, d_->qvel, m_->nv);
    copy(w_.act, d_->act, m_->na);
    copy(w_.ctrl, d_->ctrl, m_->nu);
    copy(w_.warmstart, d_->qacc_warmstart, m_->nv);
    w_.time = d_->time;
  }
  /// Back to the closed state: the same arrays mj_step reads (mocap is unchanged by stepping).
  void restore() {
    std::copy(w_.qpos.begin(), w_.qpos.end(), d_->qpos);
    std::copy(w_.qvel.begin(), w_.qvel.end(), d_->qvel);
    std::copy(w_.act.begin(), w_.act.end(), d_->act);
    std::copy(w_.ctrl.begin(), w_.ctrl.end(), d_->ctrl);
    std::copy(w_.warmstart.begin(), w_.warmstart.end(), d_->qacc_warmstart);
    d_->time = w_.time;
    std::fill(d_->xfrc_applied, d_->xfrc_applied + 6 * m_->nbody, 0.0);
    std::fill(d_->qfrc_applied, d_->qfrc_applied + m_->nv, 0.0);
    for (auto& w : d_->warning) w = mjWarningStat{};
  }
  /// One push (force along or torque about a closed-state object axis) from the closed state.
  PushResult push(int dir, bool torque, double magnitude, const Eigen::Matrix3d& axes, const char* phase) {
    const PhysicsOptions& o = s_.options;
    restore();
    const Eigen::Vector3d f = axes.col(dir / 2) * ((dir % 2 == 0) ? magnitude : -magnitude);
    for (int k = 0; k < 3; ++k) d_->xfrc_applied[6 * s_.object_body + (torque ? 3 : 0) + k] = f[k];
    PushResult pr;
    const long n = std::max(1L, std::lround(o.push_time / o.timestep));
    const long window = std::max(1L, std::lround(o.settle_window / o.timestep));
    long quiet_steps = 0;
    for (long st = 0; st < n; ++st) {
      step(phase);
      const auto [disp, rot] = motion();
      pr.max_displacement = std::max(pr.max_displacement, disp);
      pr.max_rotation = std::max(pr.max_rotation, rot);
      pr.settle_time = static_cast<double>(st + 1) * o.timestep;
      if (unstable(d_) || overflow(d_) || disp >= o.max_displacement || rot >= o.max_rotation) {
        pr.failed = true;
        break;
      }
      quiet_steps = quiet() ? quiet_steps + 1 : 0;
      if (quiet_steps >= window) {
        pr.settled = true;
        pr.settle_time = static_cast<double>(st + 1 - window) * o.timestep;
        break;
      }
    }
    return pr;
  }
  [[nodiscard]] long steps() const { return steps_; }
  [[nodiscard]] const mjData* data() const { return d_; }

 private:
  const Scene::Impl& s_;
  Workspace::Impl& w_;
  const mjModel* m_;
  mjData* d_;
  Trajectory* traj_;
  long steps_ = 0;
};

bool hasNormal(const GraspPose& pose, std::size_t f) {
  return !pose.contact_normal.empty() && pose.contact_normal[f].squaredNorm() > 0.25;  // as closingPath
}

/// The start gate, before any step: the hand at q_goal no deeper in the object than max_penetration;
/// then the pre-grasp, backed off along the contact normal and then opened towards the open hand until
/// every closing finger's moving links clear the object (or NoClearPregrasp); then the whole hand at
/// the start no deeper than max_penetration.
/// Leaves the state at the start configuration when the gate passes; returns the path to close along.
ClosingPath startGate(const Scene::Impl& s, Workspace::Impl& w, Run& run, const GraspPose& pose, GraspCheckResult& r) {
  const PhysicsOptions& o = s.options;
  const mjModel* m = s.model.get();
  mjData* d = w.data.get();
  ClosingPath path = closingPath(s.hand, pose, o);  // throws InputError when the pose does not fit
  r.pregrasp = path.pregrasp;
  run.reset(pose);
  run.setHand(path.goal, true);
  mj_forward(m, d);
  r.penetration_goal = run.contacts().first;
  if (pose.gate_goal && r.penetration_goal > o.max_penetration) {
    r.failure = Failure::PenetrationGoal;
    r.reason = fmt("penetration %.2f mm at q_goal (limit %.2f mm)", 1e3 * r.penetration_goal, 1e3 * o.max_penetration);
    return path;
  }
  std::vector<Pregrasp> pregrasp = path.pregrasp;
  for (;;) {
    run.reset(pose);
    run.setHand(path.start, true);
    mj_forward(m, d);
    if (o.open_start) break;  // the open hand: gated as a whole below, never moved
    const std::vector<double> touching = run.fingerContacts();
    bool clear = true;
    for (std::size_t f = 0; f < touching.size(); ++f) {
      if (!pose.closes[f] || touching[f] < 0.0) continue;
      clear = false;
      Pregrasp& p = pregrasp[f];
      if (p.opening == 0.0 && hasNormal(pose, f) && p.backoff + o.approach_step <= o.max_approach + 1e-12) {
        p.backoff += o.approach_step;
      } else if (p.opening < 1.0) {
        p.opening = std::min(1.0, p.opening + o.opening_step);
      } else {
        r.failure = Failure::NoClearPregrasp;
        r.reason = "no clear pre-grasp: the " + s.hand.fingers[f].name + " touches the object " +
                   fmt("%.2f mm deep backed off up to %.0f mm", 1e3 * touching[f], 1e3 * p.backoff) +
                   " and opened to the open hand";
        r.penetration_start = run.contacts().first;
        return path;
      }
    }
    if (clear) break;
    path = closingPath(s.hand, pose, o, pregrasp);
    r.pregrasp = path.pregrasp;
  }
  r.penetration_start = run.contacts().first;
  if (r.penetration_start > o.max_penetration) {
    r.failure = Failure::PenetrationStart;
    r.reason =
        fmt("penetration %.2f mm at the start (limit %.2f mm)", 1e3 * r.penetration_start, 1e3 * o.max_penetration);
  }
  return path;
}

/// Closing: the straight joint path start -> q_goal, then -> squeezed, then held until settled.
/// Sets Unstable or BuffersFull on r when MuJoCo gave up or ran out of room.
void closeFingers(const PhysicsOptions& o, Run& run, const ClosingPath& path, GraspCheckResult& r) {
  const auto steps = [&](double t) { return t > 0 ? std::max(1L, std::lround(t / o.timestep)) : 0L; };
  auto track = [&] {
    const auto [disp, rot] = run.motion();
    r.closing_displacement = std::max(r.closing_displacement, disp);
    r.closing_rotation = std::max(r.closing_rotation, rot);
  };
  const long n_close = steps(o.close_time), n_squeeze = steps(o.squeeze_time), n_settle = steps(o.settle_time);
  for (long st = 0; st < n_close; ++st) {
    run.setHand(blend(path.start, path.goal, static_cast<double>(st + 1) / static_cast<double>(n_close)), false);
    run.step("close");
    track();
  }
  for (long st = 0; st < n_squeeze; ++st) {
    run.setHand(blend(path.goal, path.squeezed, static_cast<double>(st + 1) / static_cast<double>(n_squeeze)), false);
    run.step("squeeze");
    track();
  }
  const long window = std::max(1L, std::lround(o.settle_window / o.timestep));
  long quiet_steps = 0;
  r.closing_settle_time = o.settle_time;
  for (long st = 0; st < n_settle; ++st) {
    run.step("settle");
    track();
    quiet_steps = run.quiet() ? quiet_steps + 1 : 0;
    if (quiet_steps >= window) {
      r.closing_settle_time = static_cast<double>(st + 1 - window) * o.timestep;
      break;
    }
  }
  if (unstable(run.data())) {
    r.failure = Failure::Unstable;
    r.reason = "simulation unstable while closing (MuJoCo reset the state)";
  } else if (overflow(run.data())) {
    r.failure = Failure::BuffersFull;
    r.reason = "more contacts than MuJoCo's buffers hold (nconmax 500, njmax 1000) while closing";
  }
}

/// The six pushes (or torques) from the closed state along the object's closed-state axes: the first
/// failure's code, direction and reason (Failure::None, -1, "" when all hold).
std::tuple<Failure, int, std::string> pushAll(const PhysicsOptions& o, Run& run, std::array<PushResult, 6>& results,
                                              bool torque, double magnitude, const Eigen::Matrix3d& axes,
                                              const char* prefix) {
  Failure failure = Failure::None;
  int direction = -1;
  std::string reason;
  for (int dir = 0; dir < 6; ++dir) {
    const std::string phase = std::string(prefix) + kDirectionNames[static_cast<std::size_t>(dir)];
    PushResult& pr = results[static_cast<std::size_t>(dir)];
    pr = run.push(dir, torque, magnitude, axes, phase.c_str());
    if (!pr.failed || failure != Failure::None) continue;
    direction = dir;
    const std::string under = std::string(torque ? " under the torque about " : " under the push along ") +
                              kDirectionNames[static_cast<std::size_t>(dir)];
    if (unstable(run.data())) {
      failure = Failure::Unstable;
      reason = "simulation unstable" + under;
    } else if (overflow(run.data())) {
      failure = Failure::BuffersFull;
      reason = "contact buffers full" + under;
    } else if (pr.max_displacement >= o.max_displacement) {
      failure = torque ? Failure::MovedByTorque : Failure::Moved;
      reason = "moved " + fmt("%.4f m", pr.max_displacement) + under + fmt(" (limit %.3f m)", o.max_displacement);
    } else {
      failure = torque ? Failure::TurnedByTorque : Failure::Turned;
      reason = "turned " + fmt("%.1f deg", pr.max_rotation * 180.0 / M_PI) + under +
               fmt(" (limit %.1f deg)", o.max_rotation * 180.0 / M_PI);
    }
  }
  return {failure, direction, reason};
}

}  // namespace

GraspCheckResult checkGrasp(const Scene& scene, Workspace& workspace, const GraspPose& pose, Trajectory* trajectory) {
  const Scene::Impl& s = scene.impl();
  Workspace::Impl& w = workspace.impl();
  if (w.scene != &s) throw std::logic_error("physics: the workspace was made for another scene");
  const PhysicsOptions& o = s.options;
  if (trajectory) {
    trajectory->joint_names = s.joint_names;
    trajectory->samples.clear();
  }
  Run run(s, w, trajectory);
  GraspCheckResult r;
  auto finish = [&] {
    r.pass = r.failure == Failure::None;
    r.steps = run.steps();
    return r;
  };
  const ClosingPath path = startGate(s, w, run, pose, r);
  if (r.failure != Failure::None) return finish();
  if (trajectory) run.record("start");
  r.simulated = true;
  closeFingers(o, run, path, r);
  if (r.failure != Failure::None) return finish();
  r.contacts_closed = run.contacts().second;
  run.save();

  // Pushes (and torques), each from the closed state, along the object's axes as they are there.
  const Eigen::Matrix3d axes = run.objectOrientation().toRotationMatrix();
  const double mass = s.model->body_subtreemass[s.object_body];
  std::tie(r.failure, r.failure_direction, r.reason) =
      pushAll(o, run, r.pushes, false, o.force_per_kg * mass, axes, "push");
  if (o.torque_test) {
    const double lever = o.torque_lever > 0 ? o.torque_lever : s.torque_scale;
    const auto [failure, direction, reason] =
        pushAll(o, run, r.torques, true, o.torque_per_kg * mass * lever, axes, "torque");
    r.torque_tested = true;
    r.torque_pass = failure == Failure::None;  // reported; the pass verdict is the force test's alone
    r.torque_failure = failure;
    r.torque_failure_direction = direction;
    r.torque_reason = reason;
  }
  return finish();
}

GraspCheckResult checkGrasp(const Scene& scene, const GraspPose& pose, Trajectory* trajectory) {
  Workspace w(scene);
  return checkGrasp(scene, w, pose, trajectory);
}

std::vector<GraspCheckResult> checkGrasps(const Scene& scene, const std::vector<GraspPose>& poses, int threads,
                                          const std::function<void(std::size_t, std::size_t)>& progress) {
  if (threads < 1) throw InputError("--threads = " + std::to_string(threads) + ": must be >= 1");
  std::vector<GraspCheckResult> results(poses.size());
  std::atomic<std::size_t> next{0};
  std::size_t done = 0;
  std::mutex mutex;
  std::exception_ptr error;
  auto worker = [&] {
    try {
      Workspace w(scene);
      for (std::size_t i = next++; i < poses.size(); i = next++) {
        results[i] = checkGrasp(scene, w, poses[i]);
        const std::lock_guard<std::mutex> lock(mutex);
        ++done;
        if (progress && !error) progress(done, poses.size());
      }
    } catch (...) {
      const std::lock_guard<std::mutex> lock(mutex);
      if (!error) error = std::current_exception();
      next = poses.size();  // the others stop after their current pose
    }
  };
  const int n = static_cast<int>(
      std::min<std::size_t>(static_cast<std::size_t>(threads), std::max<std::size_t>(1, poses.size())));
  std::vector<std::thread> pool;
  for (int t = 1; t < n; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  return results;
}

std::string trajectoryCsv(const Trajectory& t) {
  std::string out = "phase,time,object_x,object_y,object_z,object_qw,object_qx,object_qy,object_qz,contacts";
  for (const std::string& j : t.joint_names) {
    out += ',';
    out += j;
  }
  out += "\n";
  char b[40];
  auto add = [&](double v) {
    std::snprintf(b, sizeof b, ",%.9g", v == 0.0 ? 0.0 : v);
    out += b;
  };
  for (const TrajectorySample& s : t.samples) {
    out += s.phase;
    add(s.time);
    for (int k = 0; k < 3; ++k) add(s.object_position[k]);
    add(s.object_orientation.w());
    add(s.object_orientation.x());
    add(s.object_orientation.y());
    add(s.object_orientation.z());
    out += ',';
    out += std::to_string(s.contacts);
    for (Eigen::Index j = 0; j < s.q.size(); ++j) add(s.q[j]);
    out += "\n";
  }
  return out;
}

MjcfSummary inspectMjcf(const std::string& mjcf) {
  MjcfSummary s;
  const ModelPtr m = loadXml(mjcf, s.error);
  if (!m) return s;
  s.bodies = m->nbody;
  s.joints = m->njnt;
  s.geoms = m->ngeom;
  s.actuators = m->nu;
  s.equalities = m->neq;
  s.excludes = m->nexclude;
  s.keyframes = m->nkey;
  s.mocap = m->nmocap;
  const int ob = mj_name2id(m.get(), mjOBJ_BODY, "object");
  if (ob >= 0) s.object_mass = m->body_mass[ob];
  return s;
}

}  // namespace graspmap::physics

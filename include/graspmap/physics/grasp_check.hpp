#pragma once
/// Physics check of a stored grasp with MuJoCo (docs/physics.md), after DexGraspBench's protocol:
/// gravity off, the hand fixed at the stored pose, position actuators close the fingers along the
/// straight joint path from a pre-grasp to q_goal and squeeze on; then, each from the same closed
/// state, a force of force_per_kg * m newtons along +x, -x, +y, -y, +z, -z of the object frame for
/// up to push_time seconds (optionally also torques about those axes). Pass: in every direction the
/// object stays within max_displacement and max_rotation of where it was before the fingers closed.
///
/// Model / data split (Pinocchio style): a Scene is the compiled MuJoCo model of one hand and one
/// object (compiled once per run, read-only, shared by threads); a Workspace holds one thread's
/// MuJoCo data. checkGrasp(scene, workspace, pose) resets the workspace and places the hand (a mocap
/// body), so a result depends on the pose only: the same for any thread count and any order.
/// MuJoCo's headers stay in lib/physics.

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "graspmap/hand/hand_model.hpp"
#include "graspmap/object/object_model.hpp"
#include "graspmap/physics/decomposition.hpp"

namespace graspmap::map {
struct GraspMap;
}

namespace graspmap::physics {

/// The settings of the protocol and of the engine; every value has a physical argument in
/// docs/physics.md ("Parameters").
struct PhysicsOptions {
  double mu = 0.5;                    ///< Coulomb friction (sliding), hand and object geoms
  double torsional_friction = 0.005;  ///< condim 4 torsional coefficient (m: torque = it * normal force)
  double density = 500.0;             ///< object, kg/m^3
  /// Start of the closing (the pre-grasp): each closing fingertip backed off from its contact along
  /// the contact's outward normal (IK from q_goal within the joint limits), first by `approach` (m),
  /// then, for every finger whose moving links still touch the object, by approach_step more, until
  /// it clears the object or would exceed max_approach; then that finger is opened instead, along
  /// its straight joint path from q_goal towards the open hand, by opening_step of the way at a time;
  /// opened all the way and still touching: the pose's outcome is Failure::NoClearPregrasp (the
  /// pre-grasp is collision-free by construction or there is none).
  double approach = 0.01;
  double approach_step = 0.005;  ///< m
  double max_approach = 0.04;    ///< m, the farthest back-off tried
  double opening_step = 0.25;    ///< fraction of the joint path q_goal -> open hand, in (0, 1]
  /// Apply the hand file's joint torque limits (hand::Joint::torque_limit) on the position actuators
  /// (MuJoCo forcerange); false: unlimited servos.
  bool torque_limits = true;
  /// Close from the open hand (actuated joints at 0 clamped into the limits) instead of the pre-grasp.
  bool open_start = false;
  /// Squeeze: each closing finger's targets move past q_goal by dq = (F / kp) J^T (-n) (J the
  /// fingertip Jacobian at q_goal, n the contact's outward normal in the hand frame), so that its
  /// servo pushes the fingertip along -n with F newtons while the tip stays at the contact.
  double squeeze_force = 10.0;                      ///< N per finger
  double kp = 20.0;                                 ///< position actuator gain, N m / rad
  double joint_damping = 0.22;                      ///< N m s / rad
  double armature = 0.001;                          ///< kg m^2, reflected motor inertia per joint
  double timestep = 0.002;                          ///< s
  double contact_timeconst = 0.005;                 ///< s, solref[0] of every geom (>= 2 timestep)
  double contact_dampratio = 1.0;                   ///< solref[1]
  std::array<double, 3> solimp{0.95, 0.99, 0.001};  ///< dmin, dmax, width (m)
  double close_time = 0.2;                          ///< s, start -> q_goal
  double squeeze_time = 0.2;                        ///< s, q_goal -> squeezed targets
  double settle_time = 0.2;                         ///< s, at most, held at the squeezed targets (ends when settled)
  double push_time = 2.0;                           ///< s per direction, at most (ends when settled or failed)
  double force_per_kg = 10.0;                       ///< push: N per kg of object mass
  /// Torque test: also six torques about +-x, +-y, +-z of torque_per_kg * m * torque_lever N m.
  bool torque_test = false;
  double torque_per_kg = 10.0;         ///< N per kg: the torque is that force at the lever below
  double torque_lever = 0.0;           ///< m; 0: the object's torque scale L (DESIGN.md section 2)
  double max_displacement = 0.05;      ///< m
  double max_rotation = 0.2617993878;  ///< rad (15 deg)
  /// The start gate (m): the hand at q_goal (and at the start) may touch the object no deeper than
  /// this; 1 mm is just above the decomposition's bound (h sqrt(3) / 2 = 0.87 mm at h = 1 mm), within
  /// which a stored grasp's exact contacts can appear as penetration.
  double max_penetration = 0.001;
  /// Settled: the object's speed below settle_speed and its angular speed below
  /// settle_angular_speed for settle_window seconds; a push stops then (the remaining motion is
  /// bounded by the speeds times the remaining time, documented).
  double settle_speed = 0.001;         ///< m/s
  double settle_angular_speed = 0.01;  ///< rad/s
  double settle_window = 0.05;         ///< s
  int noslip_iterations = 10;
  /// The mid-phase test in the contact filter (grasp_check.cpp): rejects geom pairs that are
  /// provably apart before MuJoCo's narrow phase. Changes nothing but the time (tested); false runs
  /// MuJoCo's own filter only.
  bool midphase_filter = true;
  DecompositionOptions decomposition = [] {
    DecompositionOptions d;
    d.block_cells = 32;
    return d;
  }();
  /// Throws InputError naming the option, its value and the rule (physics.density = -1: must be > 0).
  void validate() const;
};

/// The object as the engine sees it: boxes, mass and inertia of the uniform solid.
struct ObjectBody {
  std::string name;
  Decomposition decomposition;
  double mass = 0.0;                                         ///< kg = density * mesh volume
  Eigen::Vector3d center_of_mass = Eigen::Vector3d::Zero();  ///< m, object frame
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();         ///< kg m^2 about the centre of mass
  double torque_scale = 0.0;  ///< m: largest distance from the centre of mass to a mesh vertex
};
/// Needs a watertight mesh (InputError naming the object otherwise).
[[nodiscard]] ObjectBody makeObjectBody(const object::ObjectModel& object, const PhysicsOptions& options);

/// One grasp to check: the hand frame in the object frame and the target joint values.
struct GraspPose {
  Eigen::Isometry3d hand_pose = Eigen::Isometry3d::Identity();
  /// Per finger of the hand model, its actuated joint values at the grasp (rad); fingers that take
  /// no part hold their rest configuration here.
  std::vector<Eigen::VectorXd> q_goal;
  /// Per finger of the hand model: closes (true) or stays at q_goal throughout (false).
  std::vector<bool> closes;
  /// Per finger: the outward surface normal at its contact (object frame, unit); zero when unknown
  /// (then no approach and no squeeze for that finger).
  std::vector<Eigen::Vector3d> contact_normal;
  /// The start gate at q_goal (max_penetration); false for an execution of the stored plan from a
  /// perturbed hand pose (physics/robustness.hpp), whose fingers stop where they meet the object.
  bool gate_goal = true;
};

/// Builds the pose from a map's pose record `pose`: its fingers and q_goal, its contacts' stored
/// normals. Throws InputError for unknown fingers, sizes or an index out of range.
[[nodiscard]] GraspPose graspPoseFromMap(const hand::HandModel& hand, const map::GraspMap& map, std::size_t pose);

/// One finger's pre-grasp: its fingertip `backoff` metres out along the contact normal, or, when
/// `opening` > 0, that fraction of the way from q_goal to the open hand (joint space).
struct Pregrasp {
  double backoff = 0.0;  ///< m
  double opening = 0.0;  ///< in [0, 1]
  bool operator==(const Pregrasp&) const = default;
};
/// The joint targets of the protocol per finger (actuated joints, rad): start (pre-grasp or open),
/// q_goal, squeezed; and per finger its pre-grasp (zero when it does not back off).
struct ClosingPath {
  std::vector<Eigen::VectorXd> start, goal, squeezed;
  std::vector<Pregrasp> pregrasp;
};
/// `pregrasp`: per finger (empty: a back-off of options.approach for every closing finger with a
/// contact normal). checkGrasp searches the pre-grasps that clear the object
/// (GraspCheckResult::pregrasp); this function only places the fingers.
[[nodiscard]] ClosingPath closingPath(const hand::HandModel& hand, const GraspPose& pose, const PhysicsOptions& options,
                                      const std::vector<Pregrasp>& pregrasp = {});

/// MJCF (MuJoCo 2.2 XML) of the scene: the object as a free body at the origin of the world (= the
/// object frame), the hand on a mocap body at pose.hand_pose with hinge joints, joint equality
/// constraints for the couplings, position actuators on the actuated joints, and a keyframe "start"
/// (the fingers at the start of the closing) for MuJoCo's viewer. Names: body "object", mocap body
/// "hand", joint and actuator "<finger>_<joint>".
/// `pregrasp`: per finger for the keyframe (closingPath's; pass a result's pregrasp to write the
/// start that run simulated).
[[nodiscard]] std::string buildMjcf(const hand::HandModel& hand, const ObjectBody& object, const GraspPose& pose,
                                    const PhysicsOptions& options, const std::vector<Pregrasp>& pregrasp = {});

enum class Direction { PlusX, MinusX, PlusY, MinusY, PlusZ, MinusZ };
inline constexpr std::array<const char*, 6> kDirectionNames{"+x", "-x", "+y", "-y", "+z", "-z"};

/// Why a grasp failed (stored in the results file: the values are part of its format).
enum class Failure : std::uint8_t {
  None = 0,
  PenetrationStart = 1,  ///< the hand penetrates deeper than max_penetration at the start
  PenetrationGoal = 2,   ///< ... at q_goal
  Unstable = 3,          ///< MuJoCo reset the state (bad acceleration, velocity or position)
  BuffersFull = 4,       ///< more contacts than MuJoCo's buffers hold
  Moved = 5,             ///< moved max_displacement or more under a push
  Turned = 6,            ///< turned max_rotation or more under a push
  MovedByTorque = 7,     ///< ... under a torque (torque test)
  TurnedByTorque = 8,
  NoClearPregrasp = 9,  ///< no back-off up to max_approach clears the closing fingers of the object
};
inline constexpr std::uint8_t kFailureCodes = 10;  ///< codes 0 .. kFailureCodes - 1
[[nodiscard]] const char* toString(Failure f) noexcept;

struct PushResult {
  double max_displacement = 0.0;  ///< m, of the object origin from its pose before the closing
  double max_rotation = 0.0;      ///< rad, likewise
  double settle_time = 0.0;       ///< s: when the object was settled, or when the push ended
  bool settled = false;           ///< stopped because settled (else failed or ran push_time)
  bool failed = false;
};

struct GraspCheckResult {
  bool pass = false;
  Failure failure = Failure::None;
  int failure_direction = -1;  ///< Direction of the first failing push (or torque), -1 otherwise
  /// Empty when passed; otherwise e.g. "penetration 12.3 mm at the start (limit 10.0 mm)",
  /// "moved 0.0502 m under the push along +x (limit 0.050 m)".
  std::string reason;
  double penetration_start = 0.0;  ///< m, deepest hand-object penetration at the start configuration
  double penetration_goal = 0.0;   ///< m, at q_goal
  /// Per finger: its pre-grasp (zero for fingers that do not back off; with NoClearPregrasp the
  /// last one tried).
  std::vector<Pregrasp> pregrasp;
  [[nodiscard]] double maxPregraspBackoff() const;  ///< m, over the fingers that were not opened
  [[nodiscard]] double maxPregraspOpening() const;  ///< over the fingers
  double closing_displacement = 0.0;                ///< m, object origin moved by the closing fingers
  double closing_rotation = 0.0;                    ///< rad
  double closing_settle_time = 0.0;                 ///< s after the squeeze until settled (settle_time if never)
  int contacts_closed = 0;                          ///< hand-object contacts in the closed state
  bool simulated = false;                           ///< false when refused before simulating (penetration)
  std::array<PushResult, 6> pushes{};               ///< in Direction order
  std::array<PushResult, 6> torques{};              ///< torque test (when run), about +x, -x, ...
  bool torque_tested = false;
  bool torque_pass = false;                ///< the torque test alone (not part of `pass`)
  Failure torque_failure = Failure::None;  ///< MovedByTorque, TurnedByTorque, Unstable, BuffersFull
  int torque_failure_direction = -1;
  std::string torque_reason;
  long steps = 0;  ///< MuJoCo steps taken (cost)
  /// Worst over the pushes: max displacement / max_displacement and max rotation / max_rotation
  /// (>= 1 for a failed push).
  [[nodiscard]] double worstDisplacement() const;
  [[nodiscard]] double worstRotation() const;
};

/// One recorded state of the simulation (for replay).
struct TrajectorySample {
  std::string phase;  ///< "close", "squeeze", "settle", "push+x", ..., "torque+x", ...
  double time = 0.0;  ///< s, MuJoCo's time (each push restarts from the closed state's time)
  Eigen::Vector3d object_position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond object_orientation = Eigen::Quaterniond::Identity();
  Eigen::VectorXd q;  ///< every hand joint, in MJCF order (finger by finger, chain order)
  int contacts = 0;   ///< hand-object contacts
};
struct Trajectory {
  std::vector<std::string> joint_names;  ///< "<finger>_<joint>", the order of TrajectorySample::q
  std::vector<TrajectorySample> samples;
};
/// CSV: phase,time,object_x,object_y,object_z,object_qw,object_qx,object_qy,object_qz,contacts, then
/// one column per joint (rad). %.9g, deterministic.
[[nodiscard]] std::string trajectoryCsv(const Trajectory& t);

/// The compiled MuJoCo model of one hand and one object with the options (friction, contacts,
/// actuators): immutable after construction and safe to share between threads.
class Scene {
 public:
  /// Compiles buildMjcf(hand, object, a neutral pose, options). Throws InputError when MuJoCo
  /// refuses it (its message included).
  Scene(const hand::HandModel& hand, const ObjectBody& object, const PhysicsOptions& options);
  /// From MJCF text (from buildMjcf for this hand): throws InputError "physics: MuJoCo refused the
  /// scene: ..." with MuJoCo's message.
  [[nodiscard]] static Scene fromMjcf(const std::string& mjcf, const hand::HandModel& hand,
                                      const PhysicsOptions& options, double torque_scale = 0.0);
  Scene(Scene&&) noexcept;
  Scene& operator=(Scene&&) noexcept;
  ~Scene();
  [[nodiscard]] const hand::HandModel& hand() const;
  [[nodiscard]] const PhysicsOptions& options() const;
  [[nodiscard]] double objectMass() const;  ///< kg, as MuJoCo compiled it
  [[nodiscard]] int geoms() const;
  [[nodiscard]] int bodies() const;
  /// Seconds spent in mj_loadXML (parsing and compiling).
  [[nodiscard]] double compileSeconds() const;

  struct Impl;
  [[nodiscard]] const Impl& impl() const { return *impl_; }

 private:
  explicit Scene(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// One thread's MuJoCo data for a Scene (not shareable; the Scene must outlive it).
class Workspace {
 public:
  explicit Workspace(const Scene& scene);
  Workspace(Workspace&&) noexcept;
  Workspace& operator=(Workspace&&) noexcept;
  ~Workspace();

  struct Impl;
  [[nodiscard]] Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

/// Runs the protocol for one pose (docs/physics.md "Protocol"). `trajectory`: when given, every
/// step's state is recorded. Throws InputError when the pose does not fit the scene's hand.
[[nodiscard]] GraspCheckResult checkGrasp(const Scene& scene, Workspace& workspace, const GraspPose& pose,
                                          Trajectory* trajectory = nullptr);
/// The same with a workspace of its own.
[[nodiscard]] GraspCheckResult checkGrasp(const Scene& scene, const GraspPose& pose, Trajectory* trajectory = nullptr);

/// Checks poses[i] for every i with `threads` threads (>= 1), each with its own Workspace; the
/// results are in the order of `poses` and the same for any thread count. `progress(done, total)` is
/// called from the workers (serialised) after each pose.
[[nodiscard]] std::vector<GraspCheckResult> checkGrasps(
    const Scene& scene, const std::vector<GraspPose>& poses, int threads,
    const std::function<void(std::size_t, std::size_t)>& progress = {});

/// Loads the XML in MuJoCo and returns its error text, empty when it loads; with the counts.
struct MjcfSummary {
  std::string error;
  int bodies = 0, joints = 0, geoms = 0, actuators = 0, equalities = 0, excludes = 0, keyframes = 0, mocap = 0;
  double object_mass = 0.0;  ///< kg, of body "object" as MuJoCo compiled it
};
[[nodiscard]] MjcfSummary inspectMjcf(const std::string& mjcf);

}  // namespace graspmap::physics

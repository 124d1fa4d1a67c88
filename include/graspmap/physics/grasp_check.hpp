#pragma once
/// Physics check of a stored grasp with MuJoCo (docs/physics.md), after DexGraspBench's protocol:
/// gravity off, the hand welded at the stored pose, position actuators close the fingers along the
/// straight joint path from open to q_goal and squeeze a little further; then, each from the same
/// closed state, a force of force_per_kg * m newtons along +x, -x, +y, -y, +z, -z of the object
/// frame for push_time seconds. Pass: in every direction the object moves less than
/// max_displacement and turns less than max_rotation. Deterministic (single-threaded MuJoCo, fixed
/// step). MuJoCo's headers stay in lib/physics.

#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

#include "graspmap/hand/hand_model.hpp"
#include "graspmap/object/object_model.hpp"
#include "graspmap/physics/decomposition.hpp"

namespace graspmap::physics {

struct PhysicsOptions {
  double mu = 0.5;                     ///< Coulomb friction (sliding), hand and object geoms
  double torsional_friction = 0.005;   ///< condim 4 torsional coefficient (m: torque = it * normal force)
  double density = 500.0;              ///< object, kg/m^3
  double squeeze = 0.0872664626;       ///< rad (5 deg): the largest joint's travel past q_goal
  double kp = 5.0;                     ///< position actuator gain, N m / rad
  double joint_damping = 0.1;          ///< N m s / rad
  double timestep = 0.002;             ///< s
  double close_time = 0.5;             ///< s, open -> q_goal
  double squeeze_time = 0.25;          ///< s, q_goal -> squeezed
  double settle_time = 0.25;           ///< s, held at the squeezed targets
  double push_time = 2.0;              ///< s per direction
  double force_per_kg = 10.0;          ///< N per kg of object mass
  double max_displacement = 0.05;      ///< m
  double max_rotation = 0.2617993878;  ///< rad (15 deg)
  double max_penetration = 0.01;       ///< m, at the start (open hand) or at q_goal
  int noslip_iterations = 10;
  DecompositionOptions decomposition;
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
};
/// Needs a watertight mesh (InputError naming the object otherwise).
[[nodiscard]] ObjectBody makeObjectBody(const object::ObjectModel& object, const PhysicsOptions& options);

/// One grasp to check: the hand frame in the object frame and the target joint values.
struct GraspPose {
  Eigen::Isometry3d hand_pose = Eigen::Isometry3d::Identity();
  /// Per finger of the hand model, its actuated joint values at the grasp (rad); fingers that take
  /// no part hold their rest configuration here.
  std::vector<Eigen::VectorXd> q_goal;
  /// Per finger of the hand model: closes from open (true) or stays at q_goal throughout (false).
  std::vector<bool> closes;
};

/// Builds the pose from a map's pose record: `fingers` are the map's finger names, `q_goal` their
/// actuated joints in that order (map::PoseRecord). Throws InputError for unknown fingers or sizes.
[[nodiscard]] GraspPose graspPoseFromRecord(const hand::HandModel& hand, const std::vector<std::string>& fingers,
                                            const Eigen::Quaterniond& orientation, const Eigen::Vector3d& position,
                                            const std::vector<float>& q_goal);

/// MJCF (MuJoCo 2.2 XML) of the scene: the object as a free body at the origin of the world (= the
/// object frame), the hand welded at pose.hand_pose with hinge joints, joint equality constraints for
/// the couplings, position actuators on the actuated joints. Names: body "object", joint
/// "<finger>_<joint>", actuator "<finger>_<joint>".
[[nodiscard]] std::string buildMjcf(const hand::HandModel& hand, const ObjectBody& object, const GraspPose& pose,
                                    const PhysicsOptions& options);

enum class Direction { PlusX, MinusX, PlusY, MinusY, PlusZ, MinusZ };
inline constexpr std::array<const char*, 6> kDirectionNames{"+x", "-x", "+y", "-y", "+z", "-z"};

struct PushResult {
  double max_displacement = 0.0;  ///< m, of the object origin from the closed state
  double max_rotation = 0.0;      ///< rad, from the closed state
};

struct GraspCheckResult {
  bool pass = false;
  /// Empty when passed; otherwise "penetration ...", "slipped along +x ...", "simulation unstable".
  std::string failure;
  double penetration_open = 0.0;       ///< m, deepest hand-object penetration with the hand open
  double penetration_goal = 0.0;       ///< m, at q_goal
  double closing_displacement = 0.0;   ///< m, object origin moved by the closing fingers
  double closing_rotation = 0.0;       ///< rad
  int contacts_closed = 0;             ///< hand-object contacts in the closed state
  bool simulated = false;              ///< false when refused before simulating (penetration)
  std::array<PushResult, 6> pushes{};  ///< in Direction order
};

/// Loads `mjcf` (from buildMjcf with the same hand and pose) and runs the protocol. Throws
/// InputError when MuJoCo refuses the XML (its message included).
[[nodiscard]] GraspCheckResult checkGrasp(const std::string& mjcf, const hand::HandModel& hand, const GraspPose& pose,
                                          const PhysicsOptions& options);

/// Loads the XML in MuJoCo and returns its error text, empty when it loads; with the counts.
struct MjcfSummary {
  std::string error;
  int bodies = 0, joints = 0, geoms = 0, actuators = 0, equalities = 0;
  double object_mass = 0.0;  ///< kg, of body "object" as MuJoCo compiled it
};
[[nodiscard]] MjcfSummary inspectMjcf(const std::string& mjcf);

}  // namespace graspmap::physics

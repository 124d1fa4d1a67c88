// MJCF generation for the physics check (MuJoCo 2.2 has no model-editing API: the scene is XML).
#include <cmath>
#include <cstdio>
#include <sstream>

#include "graspmap/core/error.hpp"
#include "graspmap/physics/grasp_check.hpp"

namespace graspmap::physics {

namespace {

void checkPositive(const char* name, double v) {
  if (!(v > 0.0) || !std::isfinite(v))
    throw InputError(std::string("physics.") + name + " = " + std::to_string(v) + ": must be > 0");
}
void checkNonNegative(const char* name, double v) {
  if (!(v >= 0.0) || !std::isfinite(v))
    throw InputError(std::string("physics.") + name + " = " + std::to_string(v) + ": must be >= 0");
}

/// Shortest round-trip text of a double (locale-independent for the C locale the tools run in).
std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", v == 0.0 ? 0.0 : v);  // no "-0"
  return b;
}
std::string vec(const Eigen::Vector3d& v) {
  return num(v.x()) + " " + num(v.y()) + " " + num(v.z());
}
std::string quat(const Eigen::Matrix3d& R) {
  Eigen::Quaterniond q(R);
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  return num(q.w()) + " " + num(q.x()) + " " + num(q.y()) + " " + num(q.z());
}
std::string frame(const Eigen::Isometry3d& T) {
  return "pos=\"" + vec(T.translation()) + "\" quat=\"" + quat(T.linear()) + "\"";
}

}  // namespace

void PhysicsOptions::validate() const {
  checkPositive("mu", mu);
  checkNonNegative("torsional_friction", torsional_friction);
  checkPositive("density", density);
  checkNonNegative("squeeze", squeeze);
  checkPositive("kp", kp);
  checkNonNegative("joint_damping", joint_damping);
  checkPositive("timestep", timestep);
  checkPositive("close_time", close_time);
  checkNonNegative("squeeze_time", squeeze_time);
  checkNonNegative("settle_time", settle_time);
  checkPositive("push_time", push_time);
  checkPositive("force_per_kg", force_per_kg);
  checkPositive("max_displacement", max_displacement);
  checkPositive("max_rotation", max_rotation);
  checkPositive("max_penetration", max_penetration);
  if (noslip_iterations < 0)
    throw InputError("physics.noslip_iterations = " + std::to_string(noslip_iterations) + ": must be >= 0");
  decomposition.validate();
}

ObjectBody makeObjectBody(const object::ObjectModel& object, const PhysicsOptions& options) {
  options.validate();
  if (!object.mesh || !object.watertight) {
    throw InputError(object.name +
                     ": the physics check needs a closed (watertight) mesh (mass and inertia of the solid)");
  }
  ObjectBody body;
  body.name = object.name;
  const SolidInertia si = solidInertia(*object.mesh);
  if (!(si.volume > 0.0))
    throw InputError(object.name + ": solid volume " + std::to_string(si.volume) + " m^3: must be > 0");
  body.mass = options.density * si.volume;
  body.center_of_mass = si.center_of_mass;
  body.inertia = options.density * si.inertia_per_density;
  body.decomposition = decomposeIntoBoxes(object, options.decomposition);
  return body;
}

GraspPose graspPoseFromRecord(const hand::HandModel& hand, const std::vector<std::string>& fingers,
                              const Eigen::Quaterniond& orientation, const Eigen::Vector3d& position,
                              const std::vector<float>& q_goal) {
  GraspPose pose;
  pose.hand_pose = Eigen::Isometry3d::Identity();
  pose.hand_pose.linear() = orientation.normalized().toRotationMatrix();
  pose.hand_pose.translation() = position;
  pose.q_goal.resize(hand.fingers.size());
  pose.closes.assign(hand.fingers.size(), false);
  for (std::size_t f = 0; f < hand.fingers.size(); ++f) pose.q_goal[f] = hand.fingers[f].restConfiguration();
  std::size_t at = 0;
  for (const std::string& name : fingers) {
    const int f = hand.fingerIndex(name);
    if (f < 0) throw InputError("map finger '" + name + "': not a finger of hand " + hand.name);
    const auto fi = static_cast<std::size_t>(f);
    const int dofs = hand.fingers[fi].dofs();
    if (at + static_cast<std::size_t>(dofs) > q_goal.size()) {
      throw InputError("q_goal holds " + std::to_string(q_goal.size()) + " values, fewer than the fingers' " +
                       "actuated joints need");
    }
    Eigen::VectorXd q(dofs);
    for (int k = 0; k < dofs; ++k) q[k] = q_goal[at + static_cast<std::size_t>(k)];
    at += static_cast<std::size_t>(dofs);
    pose.q_goal[fi] = q;
    pose.closes[fi] = true;
  }
  if (at != q_goal.size()) {
    throw InputError("q_goal holds " + std::to_string(q_goal.size()) + " values, the fingers' actuated joints " +
                     std::to_string(at));
  }
  return pose;
}

std::string buildMjcf(const hand::HandModel& hand, const ObjectBody& object, const GraspPose& pose,
                      const PhysicsOptions& options) {
  options.validate();
  if (pose.q_goal.size() != hand.fingers.size() || pose.closes.size() != hand.fingers.size()) {
    throw InputError("physics: the grasp pose has " + std::to_string(pose.q_goal.size()) + " fingers, hand " +
                     hand.name + " " + std::to_string(hand.fingers.size()));
  }
  std::ostringstream x;
  const std::string friction = num(options.mu) + " " + num(options.torsional_friction) + " 0.0001";
  x << "<!-- graspmap physics check: hand " << hand.name << ", object " << object.name << " ("
    << object.decomposition.boxes.size() << " boxes of the " << num(object.decomposition.resolution)
    << " m voxel decomposition). World frame = object frame. docs/physics.md -->\n";
  x << "<mujoco model=\"graspmap_physics\">\n";
  x << "  <compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n";
  x << "  <option timestep=\"" << num(options.timestep) << "\" gravity=\"0 0 0\" cone=\"elliptic\" noslip_iterations=\""
    << options.noslip_iterations << "\"/>\n";
  // MuJoCo 2.2 allocates fixed contact and constraint buffers (dense njmax^2 matrices among them):
  // room for 500 contacts of 4 rows each; running out is reported (grasp_check.cpp).
  x << "  <size nconmax=\"500\" njmax=\"2000\"/>\n";
  x << "  <default>\n    <geom condim=\"4\" friction=\"" << friction << "\"/>\n"
    << "    <joint type=\"hinge\" limited=\"true\" damping=\"" << num(options.joint_damping)
    << "\" armature=\"0.001\"/>\n"
    << "  </default>\n";
  x << "  <worldbody>\n";
  // The object: contype 0 / conaffinity 1 (collides with the hand only, never with itself).
  x << "    <body name=\"object\" pos=\"0 0 0\">\n";
  x << "      <freejoint name=\"object_free\"/>\n";
  const Eigen::Matrix3d& I = object.inertia;
  x << "      <inertial pos=\"" << vec(object.center_of_mass) << "\" mass=\"" << num(object.mass) << "\" fullinertia=\""
    << num(I(0, 0)) << " " << num(I(1, 1)) << " " << num(I(2, 2)) << " " << num(I(0, 1)) << " " << num(I(0, 2)) << " "
    << num(I(1, 2)) << "\"/>\n";
  // One welded child body per merging block (no joint, no mass: the inertial above is the whole
  // solid's), so that the broad phase prunes by block.
  const auto& boxes = object.decomposition.boxes;
  for (std::size_t first = 0; first < boxes.size();) {
    std::size_t end = first;
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    while (end < boxes.size() && boxes[end].block == boxes[first].block) centre += boxes[end++].center;
    centre /= static_cast<double>(end - first);
    x << "      <body name=\"object_block_" << boxes[first].block << "\" pos=\"" << vec(centre) << "\">\n";
    for (std::size_t i = first; i < end; ++i) {
      x << "        <geom type=\"box\" pos=\"" << vec(boxes[i].center - centre) << "\" size=\""
        << vec(boxes[i].half_extents) << "\" contype=\"0\" conaffinity=\"1\" rgba=\"0.8 0.6 0.3 1\"/>\n";
    }
    x << "      </body>\n";
    first = end;
  }
  x << "    </body>\n";
  // The hand, welded (no joint): contype 1 / conaffinity 0 (no self-collision).
  const std::string hand_geom = "contype=\"1\" conaffinity=\"0\" rgba=\"0.5 0.5 0.6 1\"";
  x << "    <body name=\"hand\" " << frame(pose.hand_pose) << ">\n";
  for (std::size_t p = 0; p < hand.palm.size(); ++p) {
    x << "      <geom name=\"palm_" << p << "\" type=\"box\" " << frame(hand.palm[p].pose) << " size=\""
      << vec(hand.palm[p].half_extents) << "\" " << hand_geom << "/>\n";
  }
  auto capsules = [&](const hand::Finger& finger, int frame_index, const std::string& indent) {
    for (std::size_t c = 0; c < finger.links.size(); ++c) {
      const hand::Capsule& cap = finger.links[c];
      if (cap.frame != frame_index) continue;
      if ((cap.b - cap.a).norm() < 1e-9) {
        x << indent << "<geom type=\"sphere\" pos=\"" << vec(cap.a) << "\" size=\"" << num(cap.radius) << "\" "
          << hand_geom << "/>\n";
      } else {
        x << indent << "<geom type=\"capsule\" fromto=\"" << vec(cap.a) << " " << vec(cap.b) << "\" size=\""
          << num(cap.radius) << "\" " << hand_geom << "/>\n";
      }
    }
  };
  for (const hand::Finger& finger : hand.fingers) {
    x << "      <body name=\"" << finger.name << "_base\" " << frame(finger.base) << ">\n";
    capsules(finger, -1, "        ");
    std::string indent = "        ";
    for (std::size_t j = 0; j < finger.joints.size(); ++j) {
      const hand::Joint& jt = finger.joints[j];
      const std::string name = finger.name + "_" + jt.name;
      x << indent << "<body name=\"" << name << "\" " << frame(jt.origin) << ">\n";
      indent += "  ";
      x << indent << "<inertial pos=\"0 0 0\" mass=\"0.02\" diaginertia=\"2e-06 2e-06 2e-06\"/>\n";
      x << indent << "<joint name=\"" << name << "\" axis=\"" << vec(jt.axis) << "\" range=\"" << num(jt.lower) << " "
        << num(jt.upper) << "\"/>\n";
      capsules(finger, static_cast<int>(j), indent);
      if (j + 1 == finger.joints.size()) {
        x << indent << "<geom name=\"" << finger.name << "_tip\" type=\"sphere\" pos=\"" << vec(finger.tip)
          << "\" size=\"" << num(hand.fingertip_radius) << "\" " << hand_geom << "/>\n";
      }
    }
    for (std::size_t j = finger.joints.size(); j-- > 0;) {
      indent.resize(indent.size() - 2);
      x << indent << "</body>\n";
    }
    x << "      </body>\n";
  }
  x << "    </body>\n  </worldbody>\n";
  // Couplings q_j = ratio q_k + offset as joint equalities (MuJoCo: q1 - q1_0 = a0 + a1 (q2 - q2_0); qpos0 = 0).
  std::ostringstream eq;
  for (const hand::Finger& finger : hand.fingers) {
    for (const hand::Joint& jt : finger.joints) {
      if (jt.actuated()) continue;
      eq << "    <joint joint1=\"" << finger.name << "_" << jt.name << "\" joint2=\"" << finger.name << "_"
         << finger.joints[static_cast<std::size_t>(jt.coupled_to)].name << "\" polycoef=\"" << num(jt.offset) << " "
         << num(jt.ratio) << " 0 0 0\"/>\n";
    }
  }
  if (!eq.str().empty()) x << "  <equality>\n" << eq.str() << "  </equality>\n";
  x << "  <actuator>\n";
  for (const hand::Finger& finger : hand.fingers) {
    for (const int a : finger.actuated) {
      const hand::Joint& jt = finger.joints[static_cast<std::size_t>(a)];
      const std::string name = finger.name + "_" + jt.name;
      x << "    <position name=\"" << name << "\" joint=\"" << name << "\" kp=\"" << num(options.kp)
        << "\" ctrllimited=\"true\" ctrlrange=\"" << num(jt.lower) << " " << num(jt.upper) << "\"/>\n";
    }
  }
  x << "  </actuator>\n</mujoco>\n";
  return x.str();
}

}  // namespace graspmap::physics

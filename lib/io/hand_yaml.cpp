#include "graspmap/io/hand_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <numbers>
#include <set>

#include "graspmap/core/error.hpp"
#include "graspmap/core/files.hpp"
#include "graspmap/core/format.hpp"
#include "yaml_fields.hpp"

namespace graspmap::io {

Eigen::Matrix3d rpyToMatrix(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

namespace {

struct Ctx : detail::YamlFields {
  Eigen::Isometry3d pose(const YAML::Node& n, const std::string& path) const {
    keys(n, path, {"xyz", "rpy"});
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    if (n["xyz"]) T.translation() = vec3(n["xyz"], path + ".xyz");
    if (n["rpy"]) {
      const Eigen::Vector3d r = vec3(n["rpy"], path + ".rpy");
      T.linear() = rpyToMatrix(r[0], r[1], r[2]);
    }
    return T;
  }
};

hand::Finger parseFinger(const Ctx& c, const YAML::Node& n, const std::string& path) {
  c.keys(n, path, {"name", "base", "joints", "tip", "rest", "links"});
  hand::Finger f;
  f.name = c.text(c.required(n, "name", path), path + ".name");
  f.base = c.pose(c.required(n, "base", path), path + ".base");
  f.tip = c.vec3(c.required(n, "tip", path), path + ".tip");
  const YAML::Node joints = c.required(n, "joints", path);
  if (!joints.IsSequence() || joints.size() == 0) c.fail(joints, path + ".joints", "must be a non-empty list");
  for (std::size_t j = 0; j < joints.size(); ++j) {
    const std::string jp = path + ".joints[" + std::to_string(j) + "]";
    const YAML::Node jn = joints[j];
    c.keys(jn, jp, {"name", "origin", "axis", "limits", "coupling", "torque_limit"});
    hand::Joint jt;
    jt.name = c.text(c.required(jn, "name", jp), jp + ".name");
    for (const auto& prev : f.joints)
      if (prev.name == jt.name) c.fail(jn, jp + ".name", "duplicate joint name '" + jt.name + "'");
    if (jn["origin"]) jt.origin = c.pose(jn["origin"], jp + ".origin");
    if (jn["axis"]) {
      const Eigen::Vector3d a = c.vec3(jn["axis"], jp + ".axis");
      if (a.norm() < 1e-9) c.fail(jn["axis"], jp + ".axis", "must not be zero");
      jt.axis = a.normalized();
    }
    if (jn["coupling"]) {
      const YAML::Node cn = jn["coupling"];
      const std::string cp = jp + ".coupling";
      c.keys(cn, cp, {"joint", "ratio", "offset"});
      const std::string master = c.text(c.required(cn, "joint", cp), cp + ".joint");
      int mi = -1;
      for (std::size_t k = 0; k < f.joints.size(); ++k)
        if (f.joints[k].name == master) mi = static_cast<int>(k);
      if (mi < 0) c.fail(cn, cp + ".joint", "'" + master + "' is not an earlier joint of this finger");
      if (!f.joints[mi].actuated()) c.fail(cn, cp + ".joint", "'" + master + "' is itself coupled");
      jt.coupled_to = mi;
      if (cn["ratio"]) jt.ratio = c.number(cn["ratio"], cp + ".ratio");
      if (cn["offset"]) jt.offset = c.number(cn["offset"], cp + ".offset");
      const hand::Joint& m = f.joints[mi];
      const double a = jt.ratio * m.lower + jt.offset, b = jt.ratio * m.upper + jt.offset;
      jt.lower = std::min(a, b);
      jt.upper = std::max(a, b);
      if (jn["limits"]) c.fail(jn["limits"], jp + ".limits", "a coupled joint takes its limits from the coupling");
      if (jn["torque_limit"]) {
        c.fail(jn["torque_limit"], jp + ".torque_limit",
               "a coupled joint has no actuator (give it to the joint it follows)");
      }
    } else {
      const YAML::Node ln = c.required(jn, "limits", jp);
      if (!ln.IsSequence() || ln.size() != 2) c.fail(ln, jp + ".limits", "must be [lower, upper] in radians");
      jt.lower = c.number(ln[0], jp + ".limits[0]");
      jt.upper = c.number(ln[1], jp + ".limits[1]");
      if (jt.lower > jt.upper) {
        c.fail(ln, jp + ".limits", "lower " + numberText(jt.lower) + " > upper " + numberText(jt.upper));
      }
      if (jt.upper - jt.lower > 2.0 * std::numbers::pi)
        c.fail(ln, jp + ".limits", "range exceeds 2 pi (radians expected)");
      if (jn["torque_limit"]) {
        jt.torque_limit = c.number(jn["torque_limit"], jp + ".torque_limit");
        if (!(jt.torque_limit > 0.0) || jt.torque_limit > 1000.0) {
          c.fail(jn["torque_limit"], jp + ".torque_limit",
                 numberText(jt.torque_limit) + ": must be > 0 and <= 1000 (N m)");
        }
      }
      f.actuated.push_back(static_cast<int>(f.joints.size()));
    }
    f.joints.push_back(jt);
  }
  if (n["rest"]) {
    const YAML::Node rn = n["rest"];
    if (!rn.IsSequence() || rn.size() != f.actuated.size()) {
      c.fail(rn, path + ".rest", "must list one value per actuated joint (" + std::to_string(f.actuated.size()) + ")");
    }
    f.rest.resize(static_cast<Eigen::Index>(rn.size()));
    for (std::size_t k = 0; k < rn.size(); ++k) {
      const hand::Joint& jt = f.joints[static_cast<std::size_t>(f.actuated[k])];
      const double q = c.number(rn[k], path + ".rest[" + std::to_string(k) + "]");
      if (q < jt.lower - 1e-12 || q > jt.upper + 1e-12) {
        c.fail(rn[k], path + ".rest[" + std::to_string(k) + "]", "outside the limits of joint '" + jt.name + "'");
      }
      f.rest[static_cast<Eigen::Index>(k)] = q;
    }
  }
  if (n["links"]) {
    const YAML::Node links = n["links"];
    if (!links.IsSequence()) c.fail(links, path + ".links", "must be a list");
    for (std::size_t l = 0; l < links.size(); ++l) {
      const std::string lp = path + ".links[" + std::to_string(l) + "]";
      const YAML::Node ln = links[l];
      c.keys(ln, lp, {"frame", "from", "to", "radius"});
      hand::Capsule cap;
      const std::string frame = c.text(c.required(ln, "frame", lp), lp + ".frame");
      cap.frame = -2;
      if (frame == "base") cap.frame = -1;
      for (std::size_t k = 0; k < f.joints.size(); ++k)
        if (f.joints[k].name == frame) cap.frame = static_cast<int>(k);
      if (cap.frame == -2) c.fail(ln, lp + ".frame", "'" + frame + "' is neither 'base' nor a joint of this finger");
      cap.a = c.vec3(c.required(ln, "from", lp), lp + ".from");
      cap.b = c.vec3(c.required(ln, "to", lp), lp + ".to");
      cap.radius = c.number(c.required(ln, "radius", lp), lp + ".radius");
      if (!(cap.radius > 0.0) || cap.radius > 0.5) c.fail(ln["radius"], lp + ".radius", "must be in (0, 0.5] m");
      f.links.push_back(cap);
    }
  }
  return f;
}

}  // namespace

hand::HandModel parseHandYaml(const std::string& text, const std::string& source) {
  Ctx c;
  c.source = source;
  const YAML::Node root = detail::loadSingleDocument(text, source);
  if (!root || !root.IsMap()) throw InputError(source + ": a hand description must be a YAML mapping");
  hand::HandModel h;
  try {
    c.keys(root, "hand", {"name", "source", "fingertip_radius", "tcp", "palm", "fingers"});
    h.name = c.text(c.required(root, "name", "hand"), "hand.name");
    if (root["source"]) h.source = c.text(root["source"], "hand.source");
    h.fingertip_radius = c.number(c.required(root, "fingertip_radius", "hand"), "hand.fingertip_radius");
    if (h.fingertip_radius < 0.0 || h.fingertip_radius > 0.1) {
      c.fail(root["fingertip_radius"], "hand.fingertip_radius",
             numberText(h.fingertip_radius) + ": must be in [0, 0.1] m");
    }
    if (root["palm"]) {
      const YAML::Node palm = root["palm"];
      if (!palm.IsSequence()) c.fail(palm, "hand.palm", "must be a list of boxes");
      for (std::size_t b = 0; b < palm.size(); ++b) {
        const std::string bp = "hand.palm[" + std::to_string(b) + "]";
        c.keys(palm[b], bp, {"center", "size", "rpy"});
        hand::Box box;
        box.pose.translation() = c.vec3(c.required(palm[b], "center", bp), bp + ".center");
        if (palm[b]["rpy"]) {
          const Eigen::Vector3d r = c.vec3(palm[b]["rpy"], bp + ".rpy");
          box.pose.linear() = rpyToMatrix(r[0], r[1], r[2]);
        }
        const Eigen::Vector3d size = c.vec3(c.required(palm[b], "size", bp), bp + ".size");
        if (!(size.minCoeff() > 0.0) || size.maxCoeff() > 2.0)
          c.fail(palm[b]["size"], bp + ".size", "every extent must be in (0, 2] m");
        box.half_extents = 0.5 * size;
        h.palm.push_back(box);
      }
    }
    const YAML::Node fingers = c.required(root, "fingers", "hand");
    if (!fingers.IsSequence() || fingers.size() == 0) c.fail(fingers, "hand.fingers", "must be a non-empty list");
    for (std::size_t f = 0; f < fingers.size(); ++f) {
      h.fingers.push_back(parseFinger(c, fingers[f], "hand.fingers[" + std::to_string(f) + "]"));
    }
    if (root["tcp"]) {
      h.tcp = c.vec3(root["tcp"], "hand.tcp");
      if (h.tcp.norm() > 1.0) c.fail(root["tcp"], "hand.tcp", "more than 1 m from the hand origin (metres expected)");
    } else {
      // Default: the centroid of the finger base origins (docs/hand-format.md).
      h.tcp.setZero();
      for (const auto& fg : h.fingers) h.tcp += fg.base.translation();
      h.tcp /= static_cast<double>(h.fingers.size());
    }
  } catch (const YAML::Exception& e) {
    throw InputError(source + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  h.validate(source);
  return h;
}

hand::HandModel loadHandYaml(const std::string& path) {
  return parseHandYaml(readFile(path, std::size_t{16} << 20), path);
}

}  // namespace graspmap::io

#include "graspmap/hand/hand_model.hpp"

#include <cmath>
#include <numbers>
#include <set>
#include <sstream>

#include "graspmap/core/error.hpp"
#include "graspmap/core/format.hpp"

namespace graspmap::hand {

Eigen::VectorXd Finger::lowerLimits() const {
  Eigen::VectorXd v(dofs());
  for (int i = 0; i < dofs(); ++i) v[i] = joints[actuated[i]].lower;
  return v;
}

Eigen::VectorXd Finger::upperLimits() const {
  Eigen::VectorXd v(dofs());
  for (int i = 0; i < dofs(); ++i) v[i] = joints[actuated[i]].upper;
  return v;
}

int HandModel::fingerIndex(const std::string& finger_name) const {
  for (std::size_t i = 0; i < fingers.size(); ++i)
    if (fingers[i].name == finger_name) return static_cast<int>(i);
  return -1;
}

double HandModel::reach() const {
  double r = 0.0;
  for (const auto& f : fingers) {
    double len = f.base.translation().norm() + f.tip.norm();
    for (const auto& j : f.joints) len += j.origin.translation().norm();
    r = std::max(r, len + fingertip_radius);
  }
  return r;
}

Eigen::VectorXd Finger::restConfiguration() const {
  return rest.size() == dofs() ? rest : Eigen::VectorXd::Zero(dofs());
}

void HandModel::validate(const std::string& src) const {
  if (fingers.empty()) throw InputError(src + ": fingers: at least one finger is required");
  if (!(fingertip_radius >= 0.0) || !std::isfinite(fingertip_radius)) {
    throw InputError(src + ": fingertip_radius = " + numberText(fingertip_radius) + ": must be >= 0");
  }
  std::set<std::string> names;
  for (std::size_t fi = 0; fi < fingers.size(); ++fi) {
    const Finger& f = fingers[fi];
    const std::string at = src + ": fingers[" + std::to_string(fi) + "]";
    if (f.name.empty()) throw InputError(at + ".name: must not be empty");
    if (!names.insert(f.name).second) throw InputError(at + ".name: duplicate finger name '" + f.name + "'");
    if (f.joints.empty()) throw InputError(at + ".joints: at least one joint is required");
    if (!f.base.matrix().allFinite() || !f.tip.allFinite()) throw InputError(at + ": base or tip is not finite");
    int n_act = 0;
    for (std::size_t ji = 0; ji < f.joints.size(); ++ji) {
      const Joint& j = f.joints[ji];
      const std::string jat = at + ".joints[" + std::to_string(ji) + "]";
      if (std::abs(j.axis.norm() - 1.0) > 1e-9) throw InputError(jat + ".axis: must be a unit vector");
      if (!std::isfinite(j.lower) || !std::isfinite(j.upper) || j.lower > j.upper) {
        throw InputError(jat + ".limits: [" + numberText(j.lower) + ", " + numberText(j.upper) + "]: need lower <= upper, finite");
      }
      if (j.upper - j.lower > 2.0 * std::numbers::pi + 1e-12) throw InputError(jat + ".limits: range exceeds 2 pi");
      if (!j.actuated()) {
        if (j.coupled_to >= static_cast<int>(ji) || !f.joints[j.coupled_to].actuated()) {
          throw InputError(jat + ".coupling: must refer to an earlier actuated joint");
        }
        const Joint& m = f.joints[j.coupled_to];
        const double a = j.ratio * m.lower + j.offset, b = j.ratio * m.upper + j.offset;
        if (std::min(a, b) < j.lower - 1e-12 || std::max(a, b) > j.upper + 1e-12) {
          throw InputError(jat + ".limits: [" + numberText(j.lower) + ", " + numberText(j.upper) + "] do not contain the coupled range [" +
                           numberText(std::min(a, b)) + ", " + numberText(std::max(a, b)) + "]");
        }
      } else {
        ++n_act;
      }
    }
    if (n_act != f.dofs()) throw InputError(at + ": internal: actuated joint list out of date");
    for (std::size_t li = 0; li < f.links.size(); ++li) {
      const Capsule& c = f.links[li];
      if (c.frame < -1 || c.frame >= static_cast<int>(f.joints.size())) {
        throw InputError(at + ".links[" + std::to_string(li) + "].frame: out of range");
      }
      if (!(c.radius > 0.0)) throw InputError(at + ".links[" + std::to_string(li) + "].radius: must be > 0");
    }
  }
  for (std::size_t b = 0; b < palm.size(); ++b) {
    if (!(palm[b].half_extents.minCoeff() > 0.0)) {
      throw InputError(src + ": palm[" + std::to_string(b) + "].size: every extent must be > 0");
    }
  }
}

}  // namespace graspmap::hand

#include "graspmap/grasp/wrench.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "graspmap/core/error.hpp"
#include "graspmap/core/format.hpp"
#include "graspmap/core/geometry.hpp"

namespace graspmap::grasp {

void ContactModel::validate() const {
  if (!(mu > 0.0) || !std::isfinite(mu)) throw InputError("mu = " + numberText(mu) + ": must be a finite number > 0");
  if (edges < 3 || edges > 64) throw InputError("edges = " + std::to_string(edges) + ": must be in [3, 64]");
}

void tangentBasis(const Eigen::Vector3d& n, Eigen::Vector3d& t1, Eigen::Vector3d& t2) {
  t1 = leastAlignedPerpendicular(n, CrossOrder::VectorThenAxis);  // n x a
  t2 = n.cross(t1);
}

void contactWrenches(const Contact& c, const ContactModel& model, const Eigen::Vector3d& center, double inv_L,
                     WrenchSet& out, Eigen::Index first) {
  const Eigen::Vector3d n = -c.normal;
  Eigen::Vector3d t1, t2;
  tangentBasis(n, t1, t2);
  const Eigen::Vector3d r = c.position - center;
  // cos/sin of the edge angles 2 pi k / m, computed once per thread and edge count (the same
  // values as computing them here each time).
  thread_local int table_edges = 0;
  thread_local std::vector<std::pair<double, double>> table;
  if (table_edges != model.edges) {
    table.resize(static_cast<std::size_t>(model.edges));
    for (int k = 0; k < model.edges; ++k) {
      const double a = 2.0 * std::numbers::pi * k / model.edges;
      table[static_cast<std::size_t>(k)] = {std::cos(a), std::sin(a)};
    }
    table_edges = model.edges;
  }
  for (int k = 0; k < model.edges; ++k) {
    const auto [ca, sa] = table[static_cast<std::size_t>(k)];
    const Eigen::Vector3d f = n + model.mu * (ca * t1 + sa * t2);
    out.col(first + k).head<3>() = f;
    out.col(first + k).tail<3>() = r.cross(f) * inv_L;
  }
}

WrenchSet primitiveWrenches(const std::vector<Contact>& contacts, const ContactModel& model,
                            const Eigen::Vector3d& center, double torque_scale) {
  model.validate();
  if (!(torque_scale > 0.0) || !std::isfinite(torque_scale)) {
    throw InputError("torque_scale = " + numberText(torque_scale) + ": must be a finite number > 0");
  }
  if (!center.allFinite()) throw InputError("center: must be finite");
  WrenchSet W(6, static_cast<Eigen::Index>(contacts.size()) * model.edges);
  for (std::size_t i = 0; i < contacts.size(); ++i) {
    Contact c = contacts[i];
    if (!c.position.allFinite()) throw InputError("contact " + std::to_string(i) + ": position is not finite");
    if (!c.normal.allFinite() || c.normal.norm() < 1e-12) {
      throw InputError("contact " + std::to_string(i) + ": normal must be finite and non-zero");
    }
    c.normal.normalize();
    contactWrenches(c, model, center, 1.0 / torque_scale, W, static_cast<Eigen::Index>(i) * model.edges);
  }
  return W;
}

}  // namespace graspmap::grasp

#pragma once
/// Contact model and primitive wrenches, exactly as DESIGN.md section 2 defines them (so that
/// epsilon is comparable with other tools).

#include <Eigen/Core>
#include <vector>

namespace graspmap::grasp {

/// A point contact on the object surface: position and outward unit normal (object frame, m).
struct Contact {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
};

/// Point contact with Coulomb friction mu, cone linearised with `edges` edges.
struct ContactModel {
  double mu = 0.5;
  int edges = 8;
  /// Throws InputError: mu must be finite and > 0, edges in [3, 64].
  void validate() const;
};

/// Primitive wrenches, one column per (contact, edge): column c * edges + k.
using WrenchSet = Eigen::Matrix<double, 6, Eigen::Dynamic>;

/// DESIGN.md section 2, tangent basis of the inward normal n = -n_out: a = coordinate axis with the
/// smallest |n_k| (lowest index on ties, graspmap::leastAlignedAxis), t1 = normalize(n x a) (this
/// order: CrossOrder::VectorThenAxis), t2 = n x t1.
void tangentBasis(const Eigen::Vector3d& n_inward, Eigen::Vector3d& t1, Eigen::Vector3d& t2);

/// DESIGN.md section 2, linearised friction cone and primitive wrenches (Ferrari & Canny 1992):
/// f_k = n + mu (cos(2 pi k/m) t1 + sin(2 pi k/m) t2) (normal component 1), w_k = [f_k ; (p - c) x f_k / L].
/// Normals are normalised here; a zero or non-finite normal or position throws InputError.
[[nodiscard]] WrenchSet primitiveWrenches(const std::vector<Contact>& contacts, const ContactModel& model,
                                          const Eigen::Vector3d& center, double torque_scale);

/// Writes the `edges` primitive wrenches of one contact into out.col(first ...) (hot path, no
/// validation, no allocation).
void contactWrenches(const Contact& contact, const ContactModel& model, const Eigen::Vector3d& center,
                     double inv_torque_scale, WrenchSet& out, Eigen::Index first);

}  // namespace graspmap::grasp

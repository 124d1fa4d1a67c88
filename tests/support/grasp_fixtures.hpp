#pragma once
#include <Eigen/Geometry>
#include <vector>

#include "graspmap/core/random.hpp"
#include "graspmap/grasp/wrench.hpp"

namespace graspmap::test {

/// Random contacts on the ellipsoid with semi-axes (0.05, 0.03, 0.04) m centred at the origin,
/// with exact outward normals.
inline std::vector<grasp::Contact> randomEllipsoidContacts(SplitMix64& rng, int n) {
  const Eigen::Vector3d ax(0.05, 0.03, 0.04);
  std::vector<grasp::Contact> cs;
  for (int c = 0; c < n; ++c) {
    Eigen::Vector3d d(rng.normal(), rng.normal(), rng.normal());
    d.normalize();
    const Eigen::Vector3d p = d.cwiseProduct(ax);
    const Eigen::Vector3d nrm = d.cwiseQuotient(ax).normalized();
    cs.push_back({p, nrm});
  }
  return cs;
}

/// The 24 proper rotations that map coordinate axes to coordinate axes (signed permutations,
/// det = +1): the linearised friction cones of DESIGN.md's tangent basis rotate with them.
inline std::vector<Eigen::Matrix3d> axisRotations() {
  std::vector<Eigen::Matrix3d> out;
  const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (const auto& p : perms)
    for (int signs = 0; signs < 8; ++signs) {
      Eigen::Matrix3d R = Eigen::Matrix3d::Zero();
      for (int r = 0; r < 3; ++r) R(r, p[r]) = (signs >> r) & 1 ? -1.0 : 1.0;
      if (R.determinant() > 0) out.push_back(R);
    }
  return out;
}

}  // namespace graspmap::test

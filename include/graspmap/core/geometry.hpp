#pragma once
/// Small geometric rules shared by several modules (grasp, object, fixture, collision, generate):
/// one definition each, so that the conventions DESIGN.md section 2 fixes are written once. Eigen only,
/// header-only (the fixture's 1 kHz path and the wrench hot path inline them).

#include <Eigen/Geometry>
#include <array>
#include <cmath>

namespace graspmap {

/// Index k of the coordinate axis least aligned with v: the smallest |v_k|, the lowest index on
/// ties (DESIGN.md section 2, "tangent basis").
[[nodiscard]] inline int leastAlignedAxis(const Eigen::Vector3d& v) noexcept {
  int k = 0;
  for (int i = 1; i < 3; ++i)
    if (std::abs(v[i]) < std::abs(v[k])) k = i;
  return k;
}

/// Which cross product leastAlignedPerpendicular() takes; the two results are opposite vectors.
enum class CrossOrder {
  VectorThenAxis,  ///< normalize(v x a): the contact tangent t1 (DESIGN.md section 2)
  AxisThenVector,  ///< normalize(a x v): the object's horizontal e1 and the fixture's on-axis direction
};

/// A unit vector perpendicular to v (v non-zero), from the coordinate axis a least aligned with v
/// (leastAlignedAxis). The order is explicit because the modules that use the rule chose opposite
/// orders, and stored maps depend on each choice.
[[nodiscard]] inline Eigen::Vector3d leastAlignedPerpendicular(const Eigen::Vector3d& v, CrossOrder order) noexcept {
  const Eigen::Vector3d a = Eigen::Vector3d::Unit(leastAlignedAxis(v));
  return order == CrossOrder::VectorThenAxis ? Eigen::Vector3d(v.cross(a).normalized())
                                             : Eigen::Vector3d(a.cross(v).normalized());
}

/// The 8 corners of the axis-aligned box [lo, hi]: corner c takes hi on axis b when bit b of c is
/// set, else lo (Eigen's AlignedBox::corner numbering: c = 0 is lo, c = 7 is hi).
[[nodiscard]] inline std::array<Eigen::Vector3d, 8> boxCorners(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) noexcept {
  std::array<Eigen::Vector3d, 8> out;
  for (int c = 0; c < 8; ++c) {
    out[static_cast<std::size_t>(c)] =
        Eigen::Vector3d((c & 1) ? hi.x() : lo.x(), (c & 2) ? hi.y() : lo.y(), (c & 4) ? hi.z() : lo.z());
  }
  return out;
}

}  // namespace graspmap

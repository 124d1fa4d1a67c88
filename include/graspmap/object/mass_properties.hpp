#pragma once
/// Solid volume, centre of mass and surface area of a closed mesh (divergence theorem).

#include "graspmap/object/mesh.hpp"

namespace graspmap::object {

struct MassProperties {
  double signed_volume = 0.0;  ///< m^3; negative when the faces are oriented inward
  Eigen::Vector3d center_of_mass = Eigen::Vector3d::Zero();  ///< of the uniform-density solid
  double area = 0.0;                                         ///< m^2
  Eigen::Vector3d surface_centroid = Eigen::Vector3d::Zero();  ///< area-weighted, for open meshes
};

/// Exact for closed, consistently oriented meshes (sum of signed tetrahedra from the origin).
/// For open meshes signed_volume and center_of_mass have no meaning; surface values still do.
[[nodiscard]] MassProperties massProperties(const TriangleMesh& mesh);

}  // namespace graspmap::object

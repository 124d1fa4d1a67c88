#pragma once
/// The cylinder inscribed in the object along gravity through the centre of mass (paper Fig. 2a).

#include <Eigen/Core>
#include <vector>

#include "graspmap/object/mesh.hpp"

namespace graspmap::object {

/// Axis: the line through p_cm along g. Radius r_c; h_top / h_bottom = distances from p_cm to the
/// top (towards -g) and bottom (towards +g) caps.
struct InscribedCylinder {
  double radius = 0.0;
  double h_top = 0.0;
  double h_bottom = 0.0;
  double object_top = 0.0;     ///< extent of the object along -g from p_cm (m)
  double object_bottom = 0.0;  ///< extent of the object along +g from p_cm (m)
};

/// Radial profile along the axis: for each height slice, the radius of the largest axis-centred
/// disk inside the *filled* slice (the minimum over azimuths of the outermost surface crossing).
/// Of all cylinders on the axis that contain p_cm's height and fit in that profile, the one of
/// largest volume is returned (documented in docs/object-model.md). Exact for a cylinder mesh
/// up to the slice resolution. Zero radius when the axis misses the object at p_cm.
[[nodiscard]] InscribedCylinder inscribedCylinder(const TriangleMesh& mesh, const Eigen::Vector3d& p_cm,
                                                  const Eigen::Vector3d& gravity, int slices = 256,
                                                  int azimuths = 360);

/// The same from oriented surface points (point clouds): a slice/azimuth bin's radius is its
/// outermost point; empty bins are bridged by their neighbours in azimuth.
[[nodiscard]] InscribedCylinder inscribedCylinder(const std::vector<Eigen::Vector3d>& points,
                                                  const Eigen::Vector3d& p_cm, const Eigen::Vector3d& gravity,
                                                  int slices = 64, int azimuths = 72);

/// Unit vectors (e1, e2) orthogonal to the unit g, deterministic, right-handed with -g as third.
void horizontalBasis(const Eigen::Vector3d& g, Eigen::Vector3d& e1, Eigen::Vector3d& e2);

}  // namespace graspmap::object

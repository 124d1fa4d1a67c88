#pragma once
/// Convex decomposition of a solid object for the physics check (docs/physics.md "Decomposition").
///
/// MuJoCo collides a mesh as its convex hull, which would fill a mug's cavity and handle hole. The
/// object is therefore given to the engine as a union of axis-aligned boxes (convex, collided
/// exactly by MuJoCo's box primitives), built from the solid's voxels:
///   1. a grid of cubic cells of edge h over the object's bounding box; a cell is solid when its
///      centre is inside the mesh. Cells are classified by an octree descent on the exact surface
///      distance: a block of cells whose centre is farther from the surface than the block's
///      half-diagonal lies wholly on one side and takes the sign of its centre;
///   2. inside each block of block_cells^3 cells, solid cells are merged greedily into boxes:
///      x-runs of a row, then runs with the same x extent in consecutive rows (y), then rectangles
///      with the same x and y extents in consecutive layers (z). Deterministic; the boxes are
///      disjoint and their union is exactly the set of solid cells. Each block becomes one body of
///      the engine (welded to the object), so that its broad phase (bounding spheres per body;
///      MuJoCo 2.2 has no mid phase) tests a finger only against the boxes near it.
/// Bound: for features thicker than h, every point of the union lies within h*sqrt(3)/2 of the
/// solid and every point of the solid deeper than h*sqrt(3)/2 is in the union; a cavity or hole
/// wider than h*sqrt(3) stays open.

#include <Eigen/Geometry>
#include <cstddef>
#include <vector>

#include "graspmap/object/object_model.hpp"

namespace graspmap::physics {

struct DecompositionOptions {
  double resolution = 0.001;      ///< cell edge h, m
  std::size_t max_boxes = 50000;  ///< refused above this (a coarser resolution is needed)
  int block_cells = 16;           ///< edge of the merging blocks, in cells
  /// Throws InputError naming the option and the rule.
  void validate() const;
};

/// An axis-aligned box in the object frame.
struct AlignedBox {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d half_extents = Eigen::Vector3d::Zero();
  std::size_t block = 0;  ///< index of its merging block (boxes are sorted by block)
};

struct Decomposition {
  std::vector<AlignedBox> boxes;
  double resolution = 0.0;      ///< h, m
  std::size_t solid_cells = 0;  ///< cells whose centre is inside
  std::size_t blocks = 0;       ///< merging blocks holding at least one box
  /// The bound above: h * sqrt(3) / 2 (m).
  [[nodiscard]] double bound() const;
  /// Total volume of the boxes (solid_cells * h^3), m^3.
  [[nodiscard]] double volume() const;
  /// p inside some box (closed boxes).
  [[nodiscard]] bool contains(const Eigen::Vector3d& p) const;
};

/// Needs a closed mesh (object.inside()); throws InputError naming the object otherwise, or when
/// more than options.max_boxes boxes would be needed.
[[nodiscard]] Decomposition decomposeIntoBoxes(const object::ObjectModel& object, const DecompositionOptions& options);

/// Mass properties of the uniform-density solid bounded by a closed, outward-oriented mesh
/// (divergence theorem over signed tetrahedra from the origin).
struct SolidInertia {
  double volume = 0.0;                                       ///< m^3
  Eigen::Vector3d center_of_mass = Eigen::Vector3d::Zero();  ///< m, object frame
  /// Inertia tensor per unit density about the centre of mass, object-frame axes (m^5); multiply
  /// by the density (kg/m^3) for kg m^2.
  Eigen::Matrix3d inertia_per_density = Eigen::Matrix3d::Zero();
};
[[nodiscard]] SolidInertia solidInertia(const object::TriangleMesh& mesh);

}  // namespace graspmap::physics

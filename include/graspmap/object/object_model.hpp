#pragma once
/// The object model every later stage reads (immutable, shared between threads).

#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "graspmap/object/cylinder.hpp"
#include "graspmap/object/mesh.hpp"
#include "graspmap/object/point_cloud.hpp"
#include "graspmap/object/sampling.hpp"
#include "graspmap/object/signed_distance.hpp"

namespace graspmap::object {

struct ObjectOptions {
  double scale = 1.0;                              ///< applied to the file's coordinates
  Eigen::Vector3d gravity{0.0, 0.0, -1.0};         ///< unit vector in the object frame
  SamplingOptions sampling;
  NormalEstimationOptions normals;
  std::optional<double> torque_scale;              ///< default: max |sample - p_cm|
  bool check_self_intersection = true;

  /// Throws InputError naming the option and the rule.
  void validate() const;
};

enum class ObjectKind { Mesh, PointCloud };

struct ObjectModel {
  std::string name;
  ObjectKind kind = ObjectKind::Mesh;
  std::optional<TriangleMesh> mesh;  ///< welded, outward oriented; empty for clouds
  std::optional<MeshTopology> topology;
  std::size_t self_intersections = 0;  ///< intersecting face pairs (0 when not checked)
  bool watertight = false;
  bool orientation_flipped = false;  ///< the file's faces were inward and have been flipped
  std::optional<double> volume;      ///< m^3, only for watertight meshes
  Eigen::Vector3d center_of_mass = Eigen::Vector3d::Zero();
  /// "solid" (exact, watertight mesh) or "surface" (area-weighted surface centroid: open meshes
  /// and clouds, an approximation).
  std::string center_of_mass_method = "solid";
  double surface_area = 0.0;
  Eigen::AlignedBox3d bbox;
  Eigen::Vector3d gravity{0.0, 0.0, -1.0};
  SurfaceSamples samples;
  InscribedCylinder cylinder;
  double torque_scale = 0.0;
  std::vector<std::string> warnings;
  std::shared_ptr<const MeshDistance> distance;  ///< meshes only

  /// Inside the solid; throws InputError when the object is not a closed mesh.
  [[nodiscard]] bool inside(const Eigen::Vector3d& p) const;
  [[nodiscard]] double signedDistance(const Eigen::Vector3d& p) const;
};

/// Builds the model from a mesh in file units: applies options.scale, welds, validates (throws
/// InputError naming `name`), reports topology, and computes everything above.
[[nodiscard]] ObjectModel buildObjectModel(const TriangleMesh& mesh, const std::string& name,
                                           const ObjectOptions& options);
[[nodiscard]] ObjectModel buildObjectModel(const PointCloud& cloud, const std::string& name,
                                           const ObjectOptions& options);

/// Largest distance from c to a point of the set (the default torque scale L, DESIGN.md §2).
[[nodiscard]] double maxDistance(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& c);

}  // namespace graspmap::object

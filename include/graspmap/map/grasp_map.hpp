#pragma once
/// The graspability map in memory (paper Sec. II; docs/map-format.md for its file): the voxel grid,
/// the stored hand poses per voxel, the nearest-valid-voxel table, the zones, the object and hand
/// records and the provenance, with the checks of what a map can hold (validate). The reader and
/// writer are map/map_file.hpp (STYLE.md "Examples to follow next" 8: the type apart from its format).

#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "graspmap/map/grid.hpp"

namespace graspmap::map {

/// One stored hand pose (paper Sec. II): the hand frame in the object frame, its grasp quality,
/// reachable ICR sizes per finger and the finger joint configuration q_goal.
struct PoseRecord {
  Eigen::Quaternionf orientation = Eigen::Quaternionf::Identity();  ///< w >= 0
  Eigen::Vector3f position = Eigen::Vector3f::Zero();               ///< m, object frame
  float epsilon = 0.0f;
  std::vector<std::uint32_t> ricr_samples;  ///< per finger
  std::vector<float> ricr_area;             ///< per finger, m^2
  std::vector<float> q_goal;                ///< all actuated joints of the participating fingers, rad
  /// Per finger: index of the prototype's contact in ObjectRecord::sample_points (the fingertip
  /// sphere touches the surface there at q_goal).
  std::vector<std::uint32_t> contacts;
  /// The reachable ICRs' samples, finger after finger (finger f's are the next ricr_samples[f]
  /// entries, ascending), as indices into ObjectRecord::region_points; empty in a map without
  /// region points.
  std::vector<std::uint32_t> region;
  bool operator==(const PoseRecord& o) const;
};

struct ObjectRecord {
  Eigen::Vector3d center_of_mass = Eigen::Vector3d::Zero();
  Eigen::Vector3d gravity{0, 0, -1};
  double cylinder_radius = 0.0, cylinder_h_top = 0.0, cylinder_h_bottom = 0.0;
  Eigen::Vector3d bbox_min = Eigen::Vector3d::Zero(), bbox_max = Eigen::Vector3d::Zero();
  double torque_scale = 0.0;
  /// Surface samples (points and outward normals) for surface distances at runtime.
  std::vector<Eigen::Vector3f> sample_points, sample_normals;
  /// The dense surface the contact regions grew on (generate.icr_spacing): the sample points and
  /// normals above first, then the dense ones. Empty in a map that stores no region points.
  std::vector<Eigen::Vector3f> region_points, region_normals;
  bool operator==(const ObjectRecord& o) const;
};

/// What the runtime needs of the hand (it links no hand model): the tool centre point from which
/// the paper measures "the end effector", and a collision proxy of the open hand.
struct HandRecord {
  std::string name;
  Eigen::Vector3d tcp = Eigen::Vector3d::Zero();  ///< TCP in the hand frame, m
  /// Spheres (x, y, z, radius; hand frame, m) covering the palm and the fingers at q = 0 (open).
  std::vector<Eigen::Vector4f> proxy_spheres;
  bool operator==(const HandRecord& o) const;
};

struct GraspMap {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  ///< corner of voxel (0, 0, 0), m
  double sigma = 0.02;                               ///< voxel edge, m
  GridDims dims;
  std::vector<std::string> fingers;
  std::vector<std::uint32_t> finger_dofs;  ///< per finger; q_goal holds their sum
  /// Per voxel: first pose index and pose count (poses of a voxel are contiguous).
  std::vector<std::uint32_t> voxel_first, voxel_count;
  std::vector<PoseRecord> poses;
  std::vector<std::int32_t> nearest;    ///< per voxel: nearest valid voxel (itself when valid), -1
  std::vector<float> nearest_distance;  ///< per voxel, m (-1 with nearest -1)
  double zone_inscribed = 0.0;          ///< radius of the sphere inscribed in the map's bounding box
  double zone_circumscribed = 0.0;      ///< radius of the circumscribed sphere
  ObjectRecord object;
  HandRecord hand;
  /// Provenance: ordered key/value pairs (hashes, tool version, every generation parameter).
  std::vector<std::pair<std::string, std::string>> provenance;

  [[nodiscard]] Eigen::Vector3d voxelCenter(std::size_t idx) const;
  [[nodiscard]] std::size_t validVoxels() const;
  [[nodiscard]] std::uint32_t totalDofs() const;
  /// The TCP (end-effector point) of pose `i` in the object frame: position + R tcp.
  [[nodiscard]] Eigen::Vector3d poseTcp(std::size_t i) const;
  /// The same for a record (of this map's hand).
  [[nodiscard]] Eigen::Vector3d poseTcp(const PoseRecord& p) const;
  /// The value of provenance key `key`, or "" when the map has none.
  [[nodiscard]] std::string provenanceValue(const std::string& key) const;
  /// Internal consistency (sizes, ranges, contiguity) and content that can exist (finite values,
  /// unit quaternions and normals, epsilon > 0, zones, a nearest table that names the nearest valid
  /// voxel: docs/map-format.md "Content checks"), in time linear in the map's size; throws
  /// InputError naming `source` and the pose, voxel or field with its value.
  void validate(const std::string& source) const;
  bool operator==(const GraspMap& o) const;
};

}  // namespace graspmap::map

#pragma once
/// Exports of a map for people and other tools (paper Fig. 1), and map comparison.

#include <string>
#include <vector>

#include "graspmap/core/json.hpp"
#include "graspmap/map/map_file.hpp"
#include "graspmap/map/physics_results.hpp"

namespace graspmap::io {

enum class ExportColor { Ricr, Epsilon };

/// A valid voxel with its best pose's quality and total region size (the sum over the fingers of
/// the reachable ICR sizes, in samples), the values of the paper's Fig. 1.
struct VoxelBest {
  std::size_t voxel = 0;
  double epsilon = 0.0, ricr = 0.0;
};
/// Every valid voxel, in linear index order.
[[nodiscard]] std::vector<VoxelBest> bestPerValidVoxel(const map::GraspMap& m);

/// Valid voxel centres coloured by the best pose's total region size (ricr) or quality (epsilon):
/// binary PLY with red/green/blue, `quality` (MeshLab) and `scalar_ricr`, `scalar_epsilon`
/// (CloudCompare).
[[nodiscard]] std::string mapPly(const map::GraspMap& m, ExportColor color);
/// `i,j,k,x,y,z,qw,qx,qy,qz,epsilon,ricr_<finger>...,area_<finger>...,q_<finger>_<n>...`, one line per pose.
/// `physics`: results of the physics check of this map (checked by the caller to belong to it): its
/// columns are appended (physicsCsvColumns, include/graspmap/io/physics_report.hpp).
[[nodiscard]] std::string posesCsv(const map::GraspMap& m, const map::PhysicsResults* physics = nullptr);
/// `i,j,k,valid,ni,nj,nk,distance`, one line per voxel (nearest valid voxel and its distance, m).
[[nodiscard]] std::string voxelsCsv(const map::GraspMap& m);

/// The same, each written atomically to `path` (writeFileAtomic). To write several files all or
/// nothing, give the bytes to one AtomicFileSet instead.
void writeMapPly(const map::GraspMap& m, ExportColor color, const std::string& path);
void writePosesCsv(const map::GraspMap& m, const std::string& path);
void writeVoxelsCsv(const map::GraspMap& m, const std::string& path);

struct DiffOptions {
  double tolerance_epsilon = 1e-9;  ///< |epsilon_a - epsilon_b| allowed
  /// Every other stored float (orientations, positions, q_goal, areas, nearest distances, zone radii,
  /// the object and hand records); the grid (origin, sigma), indices, counts and names are exact.
  double tolerance_value = 0.0;
  bool ignore_provenance = false;   ///< otherwise only tool.version may differ
  /// Throws InputError naming the field, the value and the rule (both tolerances >= 0).
  void validate() const;
};

struct DiffResult {
  bool equal = true;
  std::size_t differences = 0;
  json::Array details;  ///< the first 20 differences: what, where, a, b
};

/// Compares every field the maps store. A value differs unless |a - b| <= tolerance: NaN differs
/// from everything, NaN included. Maps with different grid dimensions give that one difference.
[[nodiscard]] DiffResult diffMaps(const map::GraspMap& a, const map::GraspMap& b, const DiffOptions& options);

}  // namespace graspmap::io

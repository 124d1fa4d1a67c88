#pragma once
/// Point clouds as object input (paper Sec. II: a point cloud with normals).

#include <Eigen/Core>
#include <vector>

#include "graspmap/object/sampling.hpp"

namespace graspmap::object {

struct PointCloud {
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector3d> normals;  ///< empty when the file had none
  [[nodiscard]] bool hasNormals() const { return !normals.empty(); }
};

/// Throws InputError naming `source` for an empty cloud, non-finite coordinates or normals,
/// zero normals, or a normals array of the wrong length.
void validateCloud(const PointCloud& cloud, const std::string& source);

struct NormalEstimationOptions {
  int k_neighbours = 16;
};

/// PCL normal estimation (PCA over k neighbours, single-threaded for determinism), oriented
/// outward: the point farthest from the centroid points away from it, and the orientation is
/// propagated along a minimum spanning tree of the k-NN graph with weights 1 - |n_i . n_j|
/// (Hoppe et al. 1992), which keeps concave parts (a mug's inside) consistent.
[[nodiscard]] std::vector<Eigen::Vector3d> estimateOutwardNormals(const std::vector<Eigen::Vector3d>& points,
                                                                  const NormalEstimationOptions& opt);

/// Turns a cloud into surface samples: normals as given (normalised) or estimated; each sample's
/// area from its local density (pi r_k^2 / k with r_k the distance to its k-th neighbour).
[[nodiscard]] SurfaceSamples cloudSamples(const PointCloud& cloud, const NormalEstimationOptions& opt);

}  // namespace graspmap::object

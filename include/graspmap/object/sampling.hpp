#pragma once
/// Deterministic surface samples with outward normals: the object representation of the grasp
/// analysis (paper Sec. II: "a point cloud with associated normals").

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "graspmap/object/mesh.hpp"

namespace graspmap::object {

struct SurfaceSamples {
  std::vector<Eigen::Vector3d> points;   ///< m, object frame
  std::vector<Eigen::Vector3d> normals;  ///< unit, outward
  std::vector<double> areas;             ///< m^2 of surface each sample stands for
  [[nodiscard]] std::size_t size() const { return points.size(); }
};

struct SamplingOptions {
  double spacing = 0.003;  ///< m; minimum distance between two samples
  std::uint64_t seed = 1;  ///< the samples are a pure function of (mesh, spacing, seed)
  int candidates_per_sample = 24;  ///< dart-throwing candidates per expected sample
};

/// Area-weighted dart throwing then greedy Poisson-disk selection: no two samples closer than
/// `spacing`, and (for enough candidates) every surface point within about `spacing` of one.
/// Each sample carries the face normal and the area of the candidates nearest to it.
/// Deterministic: own PRNG (splitmix64) and own real conversion, no std distributions.
[[nodiscard]] SurfaceSamples sampleSurface(const TriangleMesh& mesh, const SamplingOptions& opt);

/// A denser sampling that contains `coarse`: samples 0 .. coarse.size() - 1 are coarse's points
/// and normals in order, then sampleSurface's candidates (same seed) farther than `opt.spacing`
/// from every sample chosen before them. Areas are this set's own (the candidates' shares, nearest
/// sample), so a coarse sample stands for less surface here. With opt.spacing below coarse's
/// spacing this is the dense surface the contact regions grow on (docs/map-generation.md,
/// "Reachable ICR"): a prototype contact is a dense sample by index.
[[nodiscard]] SurfaceSamples densifySurface(const TriangleMesh& mesh, const SurfaceSamples& coarse,
                                            const SamplingOptions& opt);

}  // namespace graspmap::object

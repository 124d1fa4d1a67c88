#include "graspmap/object/sampling.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <unordered_map>

#include "graspmap/core/error.hpp"
#include "graspmap/core/random.hpp"

namespace graspmap::object {

namespace {

struct CellGrid {
  double cell;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> cells;
  static std::uint64_t key(std::int64_t i, std::int64_t j, std::int64_t k) {
    const auto m = [](std::int64_t v) { return static_cast<std::uint64_t>(v + (1ll << 20)) & 0x1FFFFFull; };
    return (m(i) << 42) | (m(j) << 21) | m(k);
  }
  [[nodiscard]] std::array<std::int64_t, 3> coord(const Eigen::Vector3d& p) const {
    return {static_cast<std::int64_t>(std::floor(p.x() / cell)), static_cast<std::int64_t>(std::floor(p.y() / cell)),
            static_cast<std::int64_t>(std::floor(p.z() / cell))};
  }
};

}  // namespace

SurfaceSamples sampleSurface(const TriangleMesh& mesh, const SamplingOptions& opt) {
  if (!(opt.spacing > 0.0) || !std::isfinite(opt.spacing)) {
    throw InputError("sampling.spacing = " + std::to_string(opt.spacing) + ": must be > 0");
  }
  if (opt.candidates_per_sample < 1) {
    throw InputError("sampling.candidates_per_sample = " + std::to_string(opt.candidates_per_sample) + ": must be >= 1");
  }
  std::vector<double> cumulative(mesh.faces.size());
  std::vector<Eigen::Vector3d> normals(mesh.faces.size());
  double total = 0.0;
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    const FaceGeometry g = faceGeometry(mesh, f);
    total += g.area;
    cumulative[f] = total;
    normals[f] = g.normal;
  }
  if (!(total > 0.0)) throw InputError("sampling: mesh has zero surface area");

  // Maximal Poisson-disk sets of radius r cover about 0.7/r^2 samples per unit area.
  const double expected = std::max(1.0, 0.7 * total / (opt.spacing * opt.spacing));
  constexpr double kMaxCandidates = 2.0e7;
  const double wanted = expected * opt.candidates_per_sample;
  if (wanted > kMaxCandidates) {
    throw InputError("sampling.spacing = " + std::to_string(opt.spacing) + " m on " + std::to_string(total) +
                     " m^2 of surface needs " + std::to_string(static_cast<long long>(wanted)) +
                     " candidates (limit 2e7): increase the spacing or check the units (--scale)");
  }
  const auto n_candidates = static_cast<std::size_t>(std::ceil(wanted));

  SplitMix64 rng(opt.seed);
  std::vector<Eigen::Vector3d> cand(n_candidates);
  std::vector<std::uint32_t> cand_face(n_candidates);
  for (std::size_t c = 0; c < n_candidates; ++c) {
    const double u = rng.uniform() * total;
    auto it = std::upper_bound(cumulative.begin(), cumulative.end(), u);
    if (it == cumulative.end()) --it;
    const auto f = static_cast<std::size_t>(it - cumulative.begin());
    const auto& F = mesh.faces[f];
    const double r1 = std::sqrt(rng.uniform()), r2 = rng.uniform();
    cand[c] = (1.0 - r1) * mesh.vertices[F[0]] + r1 * (1.0 - r2) * mesh.vertices[F[1]] + r1 * r2 * mesh.vertices[F[2]];
    cand_face[c] = static_cast<std::uint32_t>(f);
  }

  CellGrid grid{opt.spacing, {}};
  SurfaceSamples out;
  const double r2min = opt.spacing * opt.spacing;
  for (std::size_t c = 0; c < n_candidates; ++c) {
    const auto ijk = grid.coord(cand[c]);
    bool free = true;
    for (int di = -1; di <= 1 && free; ++di)
      for (int dj = -1; dj <= 1 && free; ++dj)
        for (int dk = -1; dk <= 1 && free; ++dk) {
          auto it = grid.cells.find(CellGrid::key(ijk[0] + di, ijk[1] + dj, ijk[2] + dk));
          if (it == grid.cells.end()) continue;
          for (const auto s : it->second) {
            if ((out.points[s] - cand[c]).squaredNorm() < r2min) {
              free = false;
              break;
            }
          }
        }
    if (!free) continue;
    grid.cells[CellGrid::key(ijk[0], ijk[1], ijk[2])].push_back(static_cast<std::uint32_t>(out.points.size()));
    out.points.push_back(cand[c]);
    out.normals.push_back(normals[cand_face[c]]);
  }

  // Each candidate's share of the area goes to its nearest sample (ties: lower index).
  out.areas.assign(out.points.size(), 0.0);
  const double share = total / static_cast<double>(n_candidates);
  for (std::size_t c = 0; c < n_candidates; ++c) {
    const auto ijk = grid.coord(cand[c]);
    double best = std::numeric_limits<double>::infinity();
    std::uint32_t best_s = 0;
    for (int di = -1; di <= 1; ++di)
      for (int dj = -1; dj <= 1; ++dj)
        for (int dk = -1; dk <= 1; ++dk) {
          auto it = grid.cells.find(CellGrid::key(ijk[0] + di, ijk[1] + dj, ijk[2] + dk));
          if (it == grid.cells.end()) continue;
          for (const auto s : it->second) {
            const double d = (out.points[s] - cand[c]).squaredNorm();
            if (d < best || (d == best && s < best_s)) {
              best = d;
              best_s = s;
            }
          }
        }
    out.areas[best_s] += share;  // every candidate has a sample within `spacing` (maximality)
  }
  return out;
}

}  // namespace graspmap::object

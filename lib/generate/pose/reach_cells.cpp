/// The reach stage's tables: the fingertip centres bucketed into cells, per orientation and finger
/// the cells its rotated workspace touches, and per voxel the window of cells that hold fingertip
/// centres (docs/map-generation.md, "Reachable samples").

#include "reach_cells.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "evaluator_tables.hpp"
#include "graspmap/core/error.hpp"
#include "pose_scratch.hpp"
#include "stages.hpp"

namespace graspmap::generate::pose {

OccupancyBoxes::OccupancyBoxes(const hand::FingertipWorkspace& ws) : inv_(1.0 / ws.resolution()) {
  const double res = ws.resolution();
  for (int k = 0; k < 3; ++k) {
    lo_[k] = static_cast<std::int64_t>(std::llround(ws.boundsMin()[k] / res));
    n_[k] = static_cast<std::int64_t>(std::llround(ws.boundsMax()[k] / res)) - lo_[k];
  }
  sum_.assign(static_cast<std::size_t>((n_[0] + 1) * (n_[1] + 1) * (n_[2] + 1)), 0);
  for (const Eigen::Vector3d& c : ws.occupiedCentres()) {
    std::int64_t i[3];
    for (int k = 0; k < 3; ++k) i[k] = static_cast<std::int64_t>(std::floor(c[k] * inv_)) - lo_[k];
    ++sum_[at(i[0] + 1, i[1] + 1, i[2] + 1)];
  }
  for (std::int64_t z = 1; z <= n_[2]; ++z)
    for (std::int64_t y = 1; y <= n_[1]; ++y)
      for (std::int64_t x = 1; x <= n_[0]; ++x)
        sum_[at(x, y, z)] += sum_[at(x - 1, y, z)] + sum_[at(x, y - 1, z)] + sum_[at(x, y, z - 1)] -
                             sum_[at(x - 1, y - 1, z)] - sum_[at(x - 1, y, z - 1)] - sum_[at(x, y - 1, z - 1)] +
                             sum_[at(x - 1, y - 1, z - 1)];
}

OccupancyBoxes::Box OccupancyBoxes::classify(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) const {
  std::int64_t a[3], b[3];
  bool inside_grid = true;
  for (int k = 0; k < 3; ++k) {
    a[k] = static_cast<std::int64_t>(std::floor(lo[k] * inv_)) - lo_[k];
    b[k] = static_cast<std::int64_t>(std::floor(hi[k] * inv_)) - lo_[k];
    inside_grid = inside_grid && a[k] >= 0 && b[k] < n_[k];
    a[k] = std::max<std::int64_t>(a[k], 0);
    b[k] = std::min<std::int64_t>(b[k], n_[k] - 1);
    if (a[k] > b[k]) return Box::Empty;
  }
  const std::int64_t count = sum_[at(b[0] + 1, b[1] + 1, b[2] + 1)] - sum_[at(a[0], b[1] + 1, b[2] + 1)] -
                             sum_[at(b[0] + 1, a[1], b[2] + 1)] - sum_[at(b[0] + 1, b[1] + 1, a[2])] +
                             sum_[at(a[0], a[1], b[2] + 1)] + sum_[at(a[0], b[1] + 1, a[2])] +
                             sum_[at(b[0] + 1, a[1], a[2])] - sum_[at(a[0], a[1], a[2])];
  if (count == 0) return Box::Empty;
  const std::int64_t size = (b[0] - a[0] + 1) * (b[1] - a[1] + 1) * (b[2] - a[2] + 1);
  return inside_grid && count == size ? Box::Full : Box::Partial;
}

/// The fingertip centres of the samples, which of them are clear, bucketed into cells of sigma / 2.
void bucketFingertips(EvaluatorTables& t) {
  const object::ObjectModel& object = *t.object;
  // Fingertip centres (p + r n per sample) bucketed into cells of edge cell_edge = sigma / 2
  // aligned with the map grid, so that every voxel centre is a cell corner and the cells around a
  // voxel look the same from every voxel. Per orientation and finger, the cells (relative to the
  // voxel centre) that the rotated workspace touches are listed once; a pose then tests only the
  // fingertip centres in those cells (exact pruning: every reachable one lies in a listed cell).
  const double tip_r = t.hand.fingertip_radius;
  t.tip_centres.resize(object.samples.size());
  for (std::size_t i = 0; i < t.tip_centres.size(); ++i)
    t.tip_centres[i] = object.samples.points[i] + tip_r * object.samples.normals[i];
  // A fingertip in contact at sample i has its centre at tip_centres[i] whatever the pose (up to
  // the IK tolerance): whether it penetrates the object elsewhere is decided once per sample, with
  // the contact tolerance shrunk by the IK tolerance so that the sphere at FK(q_goal) passes too.
  // Samples whose fingertip penetrates are no candidates at all (docs/map-generation.md).
  t.tip_clear.assign(t.tip_centres.size(), 0);
  tbb::parallel_for(std::size_t{0}, t.tip_centres.size(), [&](std::size_t i) {
    t.tip_clear[i] =
        t.collider->sphereHits(t.tip_centres[i], tip_r - t.check_options.contact_tolerance + kIkTolerance) ? 0 : 1;
  });
  t.cell_edge = 0.5 * t.options.sigma;
  t.cell_min = Eigen::Vector3i::Constant(std::numeric_limits<int>::max());
  Eigen::Vector3i cell_max = -t.cell_min;
  for (const auto& c : t.tip_centres) {
    t.cell_min = t.cell_min.cwiseMin(t.cellOf(c));
    cell_max = cell_max.cwiseMax(t.cellOf(c));
  }
  t.cell_count = (cell_max - t.cell_min).array() + 1;
  t.cell_first.assign(static_cast<std::size_t>(t.cell_count.prod()) + 1, 0);
  t.cell_samples.resize(t.tip_centres.size());
  {
    std::vector<std::size_t> of(t.tip_centres.size());
    for (std::size_t i = 0; i < t.tip_centres.size(); ++i)
      if (t.tip_clear[i]) ++t.cell_first[(of[i] = t.cellIndex(t.cellOf(t.tip_centres[i]))) + 1];
    for (std::size_t c = 1; c < t.cell_first.size(); ++c) t.cell_first[c] += t.cell_first[c - 1];
    std::vector<std::uint32_t> fill(t.cell_first.begin(), t.cell_first.end() - 1);
    for (std::size_t i = 0; i < t.tip_centres.size(); ++i)
      if (t.tip_clear[i]) t.cell_samples[fill[of[i]]++] = static_cast<std::uint32_t>(i);  // ascending per cell
    t.cell_samples.resize(t.cell_first.back());
  }
  // The non-empty cells: integer coordinates (for the voxels' occupancy masks) and centres (for
  // the voxels' distance-shell test).
  for (std::size_t c = 0; c + 1 < t.cell_first.size(); ++c)
    if (t.cell_first[c + 1] > t.cell_first[c]) {
      const auto nx = static_cast<std::size_t>(t.cell_count.x()), ny = static_cast<std::size_t>(t.cell_count.y());
      const Eigen::Vector3i a = t.cell_min + Eigen::Vector3i(static_cast<int>(c % nx), static_cast<int>((c / nx) % ny),
                                                             static_cast<int>(c / (nx * ny)));
      t.tip_cells.push_back(a);
      t.tip_cell_centres.push_back(t.grid_origin + t.cell_edge * (a.cast<double>().array() + 0.5).matrix());
    }
  t.cell_half_diagonal = 0.5 * std::sqrt(3.0) * t.cell_edge;
}

namespace {

/// Per finger: its workspace voxels merged into cubes of about 5 mm (a whole number of voxels, so
/// each voxel lies in one cube), as cube centres; cube_half gets each finger's half edge.
std::vector<std::vector<Eigen::Vector3d>> workspaceCubes(const EvaluatorTables& t, std::vector<double>& cube_half) {
  std::vector<std::vector<Eigen::Vector3d>> cubes(t.finger_count);
  cube_half.assign(t.finger_count, 0.0);
  for (std::size_t f = 0; f < t.finger_count; ++f) {
    const double rw = t.workspaces[f].resolution();
    const double cw = rw * std::max(1.0, std::round(0.005 / rw));
    cube_half[f] = 0.5 * cw;
    std::vector<Eigen::Vector3i> keys;
    for (const auto& c : t.workspaces[f].occupiedCentres()) {
      keys.emplace_back(static_cast<int>(std::floor(c.x() / cw)), static_cast<int>(std::floor(c.y() / cw)),
                        static_cast<int>(std::floor(c.z() / cw)));
    }
    std::sort(keys.begin(), keys.end(), [](const Eigen::Vector3i& a, const Eigen::Vector3i& b) {
      return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
    });
    keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
    for (const auto& k : keys) cubes[f].push_back(cw * (k.cast<double>().array() + 0.5).matrix());
  }
  return cubes;
}

/// The window's cells (in (z, y, x) order) that the boxes of the finger's rotated cubes touch, as
/// row masks.
std::vector<RowBits> touchedRows(const EvaluatorTables& t, const Eigen::Matrix3d& R,
                                 const std::vector<Eigen::Vector3d>& cubes, double cube_half, std::vector<char>& seen) {
  const int rc = t.window_radius, wn = t.window_width, nw = t.window_words;
  const double h = t.cell_edge;
  const Eigen::Vector3d e = R.cwiseAbs() * Eigen::Vector3d::Constant(cube_half) + Eigen::Vector3d::Constant(1e-9);
  std::vector<std::int32_t> marked;
  for (const auto& w : cubes) {
    const Eigen::Vector3d c = R * w;
    const Eigen::Vector3d a = ((c - e) / h).array().floor(), b = ((c + e) / h).array().floor();
    for (int z = static_cast<int>(a.z()); z <= static_cast<int>(b.z()); ++z)
      for (int y = static_cast<int>(a.y()); y <= static_cast<int>(b.y()); ++y)
        for (int x = static_cast<int>(a.x()); x <= static_cast<int>(b.x()); ++x) {
          const std::int32_t idx = ((z + rc) * wn + (y + rc)) * wn + (x + rc);  // (z, y, x) order
          if (!seen[static_cast<std::size_t>(idx)]) {
            seen[static_cast<std::size_t>(idx)] = 1;
            marked.push_back(idx);
          }
        }
  }
  std::sort(marked.begin(), marked.end());
  std::vector<RowBits> out;
  for (const std::int32_t idx : marked) {
    seen[static_cast<std::size_t>(idx)] = 0;
    const int row = idx / wn, bx = idx % wn;
    const auto word = static_cast<std::uint32_t>(row * nw + bx / 64);
    if (out.empty() || out.back().word != word) {
      out.push_back({word, static_cast<std::int16_t>((bx / 64) * 64 - rc), static_cast<std::int8_t>(row % wn - rc),
                     static_cast<std::int8_t>(row / wn - rc), 0, 0});
    }
    out.back().mask |= std::uint64_t{1} << (bx % 64);
  }
  return out;
}

/// Each listed cell against the workspace voxels: the box of its rotated cube in the hand frame
/// (grown by 1e-9 m for the round-off of the samples' cells and of their hand-frame positions). A
/// cell meeting no occupied voxel is dropped; one lying in occupied voxels only passes all its
/// samples untested (the same candidates).
void classifyRows(const EvaluatorTables& t, const Eigen::Matrix3d& R, const OccupancyBoxes& boxes,
                  std::vector<RowBits>& rows) {
  const double h = t.cell_edge;
  const Eigen::Matrix3d Rt = R.transpose();
  const Eigen::Vector3d half = Rt.cwiseAbs() * Eigen::Vector3d::Constant(0.5 * h) + Eigen::Vector3d::Constant(1e-9);
  std::size_t kept = 0;
  for (RowBits rb : rows) {
    for (std::uint64_t bits = rb.mask; bits != 0; bits &= bits - 1) {
      const int b = __builtin_ctzll(bits);
      const Eigen::Vector3d mid = h * Eigen::Vector3d(rb.x0 + b + 0.5, rb.dy + 0.5, rb.dz + 0.5);
      const Eigen::Vector3d c = Rt * mid;
      const auto box = boxes.classify(c - half, c + half);
      const std::uint64_t bit = std::uint64_t{1} << b;
      if (box == OccupancyBoxes::Box::Empty) rb.mask &= ~bit;
      if (box == OccupancyBoxes::Box::Full) rb.inside |= bit;
    }
    if (rb.mask != 0) rows[kept++] = rb;
  }
  rows.resize(kept);
}

}  // namespace

/// Per orientation and finger, the cells around a voxel centre that the rotated workspace touches.
void buildWorkspaceRows(EvaluatorTables& t) {
  const std::size_t O = t.orientations.size();
  const std::size_t F = t.finger_count;
  // Workspace voxels merged into cubes of about 5 mm; a rotated cube is covered by its
  // axis-aligned box.
  t.workspace_rows.resize(O * F);
  std::vector<double> cube_half;
  const std::vector<std::vector<Eigen::Vector3d>> cubes = workspaceCubes(t, cube_half);
  // Offsets stay within the hand's reach: a dense window of (2 radius + 1)^3 cells marks them.
  double cube_reach = 0.0;
  for (std::size_t f = 0; f < F; ++f) cube_reach = std::max(cube_reach, std::sqrt(3.0) * cube_half[f]);
  t.window_radius = static_cast<int>(std::ceil((t.reach + cube_reach) / t.cell_edge)) + 2;
  // Offsets are stored in 8 bits: for a sigma so fine that the reach spans more than 127 cells
  // (sigma below ~3 mm for this hand) the lists would also be very long, and every pose tests
  // every sample instead (the same result).
  t.cell_lists = t.window_radius <= 127;
  t.window_width = 2 * t.window_radius + 1;
  t.window_words = (t.window_width + 63) / 64;
  if (!t.cell_lists) return;
  std::vector<OccupancyBoxes> boxes;
  for (std::size_t f = 0; f < F; ++f) boxes.emplace_back(t.workspaces[f]);
  const std::size_t window = static_cast<std::size_t>(t.window_width) * t.window_width * t.window_width;
  tbb::parallel_for(std::size_t{0}, O, [&](std::size_t oi) {
    const Eigen::Matrix3d& R = t.rotations[oi];
    std::vector<char> seen(window, 0);
    for (std::size_t f = 0; f < F; ++f) {
      std::vector<RowBits>& rows = t.workspace_rows[oi * F + f];
      rows = touchedRows(t, R, cubes[f], cube_half[f], seen);
      classifyRows(t, R, boxes[f], rows);
    }
  });
}

bool prepareVoxel(const EvaluatorTables& t, PoseScratch& sc, std::size_t v) {
  if (v >= t.empty_map.dims.size()) throw InputError("voxel " + std::to_string(v) + " is outside the grid");
  const int rc = t.window_radius, wn = t.window_width, nw = t.window_words;
  sc.voxel = v;
  sc.prepared = true;
  sc.free_pose = false;
  sc.centre = t.empty_map.voxelCenter(v);
  // The voxel centre is the corner (2i+1, 2j+1, 2k+1) of the fingertip cells.
  const auto ijk = t.empty_map.dims.ijk(v);
  sc.corner = Eigen::Vector3i(2 * static_cast<int>(ijk[0]) + 1, 2 * static_cast<int>(ijk[1]) + 1,
                              2 * static_cast<int>(ijk[2]) + 1);
  // This voxel's window: which cells around it hold fingertip centres.
  if (t.cell_lists) {
    for (const std::size_t w : sc.window_occupied_words) sc.window_occupancy[w] = 0;
    sc.window_occupied_words.clear();
    for (const Eigen::Vector3i& a : t.tip_cells) {
      const Eigen::Vector3i d = a - sc.corner;
      if (d.cwiseAbs().maxCoeff() > rc) continue;
      const int bx = d.x() + rc;
      const auto w = static_cast<std::size_t>(((d.z() + rc) * wn + (d.y() + rc)) * nw + bx / 64);
      if (sc.window_occupancy[w] == 0) sc.window_occupied_words.push_back(w);
      sc.window_occupancy[w] |= std::uint64_t{1} << (bx % 64);
    }
  }
  // A finger with no fingertip cell near its distance shell reaches nothing from this voxel,
  // whatever the orientation: the whole voxel is unreachable.
  for (std::size_t f = 0; f < t.finger_count; ++f) {
    const double rlo = std::max(0.0, t.shell_min[f] - t.cell_half_diagonal),
                 rhi = t.shell_max[f] + t.cell_half_diagonal;
    bool any = false;
    for (std::size_t k = 0; k < t.tip_cell_centres.size() && !any; ++k) {
      const double r2 = (t.tip_cell_centres[k] - sc.centre).squaredNorm();
      any = r2 >= rlo * rlo && r2 <= rhi * rhi;
    }
    if (!any) return false;
  }
  return true;
}

void preparePose(const EvaluatorTables& t, PoseScratch& sc, const Eigen::Vector3d& position,
                 const Eigen::Quaterniond& orientation) {
  if (!position.allFinite()) throw InputError("the hand position must be finite");
  if (!orientation.coeffs().allFinite() || !(std::abs(orientation.norm() - 1.0) <= 1e-9))
    throw InputError("the hand orientation must be a unit quaternion (|norm - 1| <= 1e-9)");
  const map::GraspMap& m = t.empty_map;
  // The seed of the search (stage_search.cpp): the grid voxel nearest to the position and the
  // set's nearest orientation, so that at a voxel centre and one of the set's orientations the
  // pose is evaluated exactly as the grid's.
  std::array<std::int32_t, 3> ijk{};
  const std::int32_t n[3] = {m.dims.nx, m.dims.ny, m.dims.nz};
  for (int a = 0; a < 3; ++a) {
    const double g = std::floor((position[a] - m.origin[a]) / m.sigma);
    ijk[static_cast<std::size_t>(a)] = static_cast<std::int32_t>(std::clamp(g, 0.0, static_cast<double>(n[a] - 1)));
  }
  std::size_t nearest = 0;
  double best = -1.0;
  for (std::size_t o = 0; o < t.orientations.size(); ++o) {
    const double d = std::abs(t.orientations[o].dot(orientation));
    if (d > best) {
      best = d;
      nearest = o;
    }
  }
  sc.voxel = m.dims.index(ijk[0], ijk[1], ijk[2]);
  sc.prepared = true;
  sc.free_pose = true;
  sc.free_orientation = orientation;
  sc.seed_orientation = nearest;
  sc.centre = position;
}

}  // namespace graspmap::generate::pose

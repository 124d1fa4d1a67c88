#include "graspmap/generate/generate.hpp"

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <mutex>
#include <unordered_map>

#include "graspmap/core/error.hpp"
#include "graspmap/grasp/icr.hpp"
#include "graspmap/grasp/prototype.hpp"
#include "graspmap/hand/kinematics.hpp"
#include "graspmap/hand/workspace.hpp"
#include "graspmap/map/nearest.hpp"
#include "graspmap/map/orientations.hpp"
#include "graspmap/object/neighbours.hpp"

namespace graspmap::generate {

void GenerateOptions::validate() const {
  auto num = [](double v) { return std::to_string(v); };
  if (!(sigma >= 0.002 && sigma <= 0.5)) throw InputError("generate.sigma = " + num(sigma) + ": must be in [0.002, 0.5] m");
  if (orientations < 1 || orientations > 100000) {
    throw InputError("generate.orientations = " + std::to_string(orientations) + ": must be in [1, 100000]");
  }
  if (!(mu > 0.0) || !std::isfinite(mu)) throw InputError("generate.mu = " + num(mu) + ": must be > 0");
  if (edges < 3 || edges > 64) throw InputError("generate.edges = " + std::to_string(edges) + ": must be in [3, 64]");
  if (!(quality_fraction > 0.0 && quality_fraction <= 1.0)) {
    throw InputError("generate.quality_fraction = " + num(quality_fraction) + ": must be in (0, 1]");
  }
  if (fingers.size() < 2) throw InputError("generate.fingers: at least two fingers are needed for a precision grasp");
  if (!(workspace_resolution >= 0.001 && workspace_resolution <= 0.05)) {
    throw InputError("generate.workspace_resolution = " + num(workspace_resolution) + ": must be in [0.001, 0.05] m");
  }
  if (!(sdf_resolution >= 0.001 && sdf_resolution <= 0.05)) {
    throw InputError("generate.sdf_resolution = " + num(sdf_resolution) + ": must be in [0.001, 0.05] m");
  }
  if (prototype_tries < 1 || prototype_rounds < 0 || prototype_candidates < 0) {
    throw InputError("generate.prototype_*: tries >= 1, rounds >= 0, candidates >= 0 required");
  }
  if (threads < 0 || threads > 1024) throw InputError("generate.threads = " + std::to_string(threads) + ": must be in [0, 1024]");
}

void RunControl::validate() const {
  if (shard_count < 1 || shard_count > 100000 || shard_index < 0 || shard_index >= shard_count) {
    throw InputError("shard " + std::to_string(shard_index) + "/" + std::to_string(shard_count) +
                     ": need 0 <= I < N, N >= 1");
  }
  if (!(checkpoint_seconds >= 0.0)) throw InputError("checkpoint interval must be >= 0 s");
}

namespace {

std::uint64_t mix(std::uint64_t a, std::uint64_t b) {
  std::uint64_t z = a ^ (b + 0x9E3779B97F4A7C15ull + (a << 6) + (a >> 2));
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

/// Signed distance field on a regular grid (trilinear); +infinity far outside the grid.
class DistanceField {
 public:
  DistanceField(const object::ObjectModel& m, double res, double margin) : res_(res) {
    lo_ = m.bbox.min() - Eigen::Vector3d::Constant(margin);
    const Eigen::Vector3d size = m.bbox.sizes() + Eigen::Vector3d::Constant(2 * margin);
    for (int k = 0; k < 3; ++k) n_[k] = static_cast<int>(std::ceil(size[k] / res)) + 1;
    v_.resize(static_cast<std::size_t>(n_[0]) * n_[1] * n_[2]);
    const bool exact = m.watertight && m.distance;
    if (exact) {
      buildFromMesh(*m.distance);
      return;
    }
    tbb::parallel_for(0, n_[2], [&](int k) {
      for (int j = 0; j < n_[1]; ++j)
        for (int i = 0; i < n_[0]; ++i) {
          const Eigen::Vector3d q = lo_ + res_ * Eigen::Vector3d(i, j, k);
          // Clouds and open meshes: nearest sample, sign from its outward normal.
          double best = std::numeric_limits<double>::infinity();
          std::size_t bi = 0;
          for (std::size_t s = 0; s < m.samples.size(); ++s) {
            const double dd = (m.samples.points[s] - q).squaredNorm();
            if (dd < best) {
              best = dd;
              bi = s;
            }
          }
          double d = std::sqrt(best);
          if ((q - m.samples.points[bi]).dot(m.samples.normals[bi]) < 0.0) d = -d;
          v_[index(i, j, k)] = static_cast<float>(d);
        }
    });
  }

  /// Watertight mesh: exact unsigned distance at every node; the exact inside test only where
  /// needed. A node's sign is copied to a grid neighbour when either node's distance exceeds the
  /// edge length (the segment between them cannot cross the surface); signs flood from nodes
  /// decided exactly, one exact test per component the flood cannot cross into, plus one at
  /// every node next to the surface. The values equal signedDistance() at every node.
  void buildFromMesh(const object::MeshDistance& dist) {
    const std::size_t total = v_.size();
    std::vector<double> d(total);
    tbb::parallel_for(0, n_[2], [&](int k) {
      for (int j = 0; j < n_[1]; ++j)
        for (int i = 0; i < n_[0]; ++i) d[index(i, j, k)] = dist.distance(lo_ + res_ * Eigen::Vector3d(i, j, k));
    });
    // Nodes next to the surface: every decision there is exact (in parallel).
    std::vector<std::int8_t> sign(total, 0);  // +1 outside, -1 inside, 0 undecided
    tbb::parallel_for(std::size_t{0}, total, [&](std::size_t c) {
      if (d[c] <= res_) sign[c] = dist.inside(lo_ + res_ * coords(c).cast<double>()) ? -1 : 1;
    });
    std::vector<std::size_t> stack;
    for (std::size_t start = 0; start < total; ++start) {
      if (sign[start] != 0) continue;
      sign[start] = dist.inside(lo_ + res_ * coords(start).cast<double>()) ? -1 : 1;
      stack.assign(1, start);
      while (!stack.empty()) {
        const std::size_t c = stack.back();
        stack.pop_back();
        const Eigen::Vector3i a = coords(c);
        for (int axis = 0; axis < 3; ++axis)
          for (int step : {-1, 1}) {
            Eigen::Vector3i b = a;
            b[axis] += step;
            if (b[axis] < 0 || b[axis] >= n_[axis]) continue;
            const std::size_t nb = index(b.x(), b.y(), b.z());
            if (sign[nb] != 0 || !(d[c] > res_ || d[nb] > res_)) continue;
            sign[nb] = sign[c];
            stack.push_back(nb);
          }
      }
    }
    for (std::size_t c = 0; c < total; ++c) v_[c] = static_cast<float>(sign[c] < 0 ? -d[c] : d[c]);
  }

  [[nodiscard]] Eigen::Vector3i coords(std::size_t c) const {
    const auto nx = static_cast<std::size_t>(n_[0]), ny = static_cast<std::size_t>(n_[1]);
    return {static_cast<int>(c % nx), static_cast<int>((c / nx) % ny), static_cast<int>(c / (nx * ny))};
  }

  [[nodiscard]] double operator()(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d g = (p - lo_) / res_;
    const int i = static_cast<int>(std::floor(g.x())), j = static_cast<int>(std::floor(g.y())),
              k = static_cast<int>(std::floor(g.z()));
    if (i < 0 || j < 0 || k < 0 || i >= n_[0] - 1 || j >= n_[1] - 1 || k >= n_[2] - 1) {
      return std::numeric_limits<double>::infinity();
    }
    const double fx = g.x() - i, fy = g.y() - j, fz = g.z() - k;
    double acc = 0.0;
    for (int c = 0; c < 8; ++c) {
      const int di = c & 1, dj = (c >> 1) & 1, dk = (c >> 2) & 1;
      const double w = (di ? fx : 1 - fx) * (dj ? fy : 1 - fy) * (dk ? fz : 1 - fz);
      acc += w * v_[index(i + di, j + dj, k + dk)];
    }
    return acc;
  }

 private:
  [[nodiscard]] std::size_t index(int i, int j, int k) const {
    return static_cast<std::size_t>(i) + static_cast<std::size_t>(n_[0]) * (static_cast<std::size_t>(j) + static_cast<std::size_t>(n_[1]) * k);
  }
  double res_;
  Eigen::Vector3d lo_;
  int n_[3];
  std::vector<float> v_;
};

Eigen::AlignedBox3d transformedBox(const Eigen::Isometry3d& T, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  Eigen::AlignedBox3d out;
  for (int c = 0; c < 8; ++c) {
    out.extend(T * Eigen::Vector3d((c & 1) ? hi.x() : lo.x(), (c & 2) ? hi.y() : lo.y(), (c & 4) ? hi.z() : lo.z()));
  }
  return out;
}

}  // namespace

map::GraspMap generateMap(const object::ObjectModel& obj, const hand::HandModel& hand, const GenerateOptions& opt,
                          GenerateStats& stats, const Progress& progress,
                          const std::vector<std::pair<std::string, std::string>>& provenance, const RunControl& control) {
  opt.validate();
  control.validate();
  const auto t0 = std::chrono::steady_clock::now();
  std::unique_ptr<tbb::global_control> limit;
  if (opt.threads > 0) {
    limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(opt.threads));
  }
  // Fingers and their workspaces.
  std::vector<int> finger_idx;
  for (const auto& name : opt.fingers) {
    const int f = hand.fingerIndex(name);
    if (f < 0) throw InputError("generate.fingers: the hand '" + hand.name + "' has no finger '" + name + "'");
    if (std::find(finger_idx.begin(), finger_idx.end(), f) != finger_idx.end()) {
      throw InputError("generate.fingers: finger '" + name + "' is listed twice");
    }
    finger_idx.push_back(f);
  }
  const std::size_t F = finger_idx.size();
  std::vector<hand::FingertipWorkspace> ws(F);
  double reach = 0.0;
  tbb::parallel_for(std::size_t{0}, F, [&](std::size_t f) {
    ws[f] = hand::computeWorkspace(hand.fingers[static_cast<std::size_t>(finger_idx[f])], {opt.workspace_resolution, 0.5});
  });
  for (std::size_t f = 0; f < F; ++f) {
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d lo = ws[f].boundsMin(), hi = ws[f].boundsMax();
      reach = std::max(reach, Eigen::Vector3d((c & 1) ? hi.x() : lo.x(), (c & 2) ? hi.y() : lo.y(), (c & 4) ? hi.z() : lo.z()).norm());
    }
  }
  reach += hand.fingertip_radius;

  // Grid over the object's bounding box grown by the hand's reach.
  map::GraspMap m;
  m.sigma = opt.sigma;
  const Eigen::Vector3d lo = obj.bbox.min() - Eigen::Vector3d::Constant(reach);
  const Eigen::Vector3d size = obj.bbox.sizes() + Eigen::Vector3d::Constant(2 * reach);
  m.dims = {static_cast<std::int32_t>(std::ceil(size.x() / opt.sigma)), static_cast<std::int32_t>(std::ceil(size.y() / opt.sigma)),
            static_cast<std::int32_t>(std::ceil(size.z() / opt.sigma))};
  m.origin = lo;
  if (m.dims.size() > 50'000'000) throw InputError("generate.sigma = " + std::to_string(opt.sigma) + ": grid of " + std::to_string(m.dims.size()) + " voxels is too large");
  const std::size_t N = m.dims.size();
  stats = {};
  stats.voxels = N;

  std::vector<std::size_t> near;
  for (std::size_t v = 0; v < N; ++v) {
    const Eigen::Vector3d c = m.voxelCenter(v);
    if (obj.bbox.exteriorDistance(c) <= reach && static_cast<int>(v % static_cast<std::size_t>(control.shard_count)) == control.shard_index) {
      near.push_back(v);
    }
  }
  stats.voxels_near = near.size();
  const auto orientations = map::superFibonacci(opt.orientations);

  double palm_margin = 0.0;
  for (const auto& b : hand.palm) palm_margin = std::max(palm_margin, b.half_extents.norm());
  const DistanceField sdf(obj, opt.sdf_resolution, std::max(0.03, palm_margin) + opt.sdf_resolution);
  const object::NeighbourGraph graph = object::buildNeighbourGraph(obj.samples.points, object::defaultNeighbourRadius(obj.samples.points));
  const grasp::IcrProblem problem{&obj.samples, &graph, obj.center_of_mass, obj.torque_scale};
  const grasp::ContactModel contact{opt.mu, opt.edges};

  // Palm test points: each box sampled on a lattice no coarser than 1 cm (hand frame), with its
  // bounding sphere for a first, cheap test.
  struct PalmBox {
    Eigen::Vector3d centre;
    double radius;
    std::vector<Eigen::Vector3d> points;
  };
  std::vector<PalmBox> palm_boxes;
  for (const auto& b : hand.palm) {
    palm_boxes.push_back({b.pose.translation(), b.half_extents.norm(), {}});
    auto& palm_points = palm_boxes.back().points;
    int n[3];
    for (int k = 0; k < 3; ++k) n[k] = std::max(2, static_cast<int>(std::ceil(2 * b.half_extents[k] / 0.01)) + 1);
    for (int i = 0; i < n[0]; ++i)
      for (int j = 0; j < n[1]; ++j)
        for (int k = 0; k < n[2]; ++k) {
          const Eigen::Vector3d u(-1 + 2.0 * i / (n[0] - 1), -1 + 2.0 * j / (n[1] - 1), -1 + 2.0 * k / (n[2] - 1));
          palm_points.push_back(b.pose * u.cwiseProduct(b.half_extents));
        }
  }

  // Per orientation: the rotation and each finger's rotated workspace box (relative to the palm
  // origin), so that a pose's boxes are a translation away.
  const std::size_t O = orientations.size();
  std::vector<Eigen::Matrix3d> rot(O);
  std::vector<Eigen::AlignedBox3d> rel_boxes(O * F);
  for (std::size_t oi = 0; oi < O; ++oi) {
    rot[oi] = orientations[oi].toRotationMatrix();
    Eigen::Isometry3d R = Eigen::Isometry3d::Identity();
    R.linear() = rot[oi];
    for (std::size_t f = 0; f < F; ++f) rel_boxes[oi * F + f] = transformedBox(R, ws[f].boundsMin(), ws[f].boundsMax());
  }
  // Per finger: the range of distances from the palm origin to any point of its workspace voxels.
  // A fingertip centre outside that shell around a voxel centre is out of reach for every
  // orientation (exact: the shell bounds whole voxel cubes, not their centres).
  std::vector<double> shell_lo(F), shell_hi(F);
  for (std::size_t f = 0; f < F; ++f) {
    const double hd = 0.5 * std::sqrt(3.0) * ws[f].resolution();
    shell_lo[f] = std::numeric_limits<double>::infinity();
    shell_hi[f] = 0.0;
    for (const auto& c : ws[f].occupiedCentres()) {
      shell_lo[f] = std::min(shell_lo[f], std::max(0.0, c.norm() - hd));
      shell_hi[f] = std::max(shell_hi[f], c.norm() + hd);
    }
  }
  // Fingertip centres (p + r n per sample) bucketed into cells of edge h = sigma / 2 aligned with
  // the map grid, so that every voxel centre is a cell corner and the cells around a voxel look
  // the same from every voxel. Per orientation and finger, the cells (relative to the voxel
  // centre) that the rotated workspace touches are listed once; a pose then tests only the
  // fingertip centres in those cells (exact pruning: every reachable one lies in a listed cell).
  const double tip_r = hand.fingertip_radius;
  std::vector<Eigen::Vector3d> tips(obj.samples.size());
  for (std::size_t i = 0; i < tips.size(); ++i) tips[i] = obj.samples.points[i] + tip_r * obj.samples.normals[i];
  const double h = 0.5 * opt.sigma;
  auto cellOf = [&](const Eigen::Vector3d& p) {
    return Eigen::Vector3i(static_cast<int>(std::floor((p.x() - lo.x()) / h)), static_cast<int>(std::floor((p.y() - lo.y()) / h)),
                           static_cast<int>(std::floor((p.z() - lo.z()) / h)));
  };
  Eigen::Vector3i cell_lo = Eigen::Vector3i::Constant(std::numeric_limits<int>::max()), cell_hi = -cell_lo;
  for (const auto& t : tips) {
    cell_lo = cell_lo.cwiseMin(cellOf(t));
    cell_hi = cell_hi.cwiseMax(cellOf(t));
  }
  const Eigen::Vector3i cell_n = (cell_hi - cell_lo).array() + 1;
  auto cellIndex = [&](const Eigen::Vector3i& a) {
    return static_cast<std::size_t>(a.x() - cell_lo.x()) +
           static_cast<std::size_t>(cell_n.x()) * (static_cast<std::size_t>(a.y() - cell_lo.y()) + static_cast<std::size_t>(cell_n.y()) * static_cast<std::size_t>(a.z() - cell_lo.z()));
  };
  std::vector<std::uint32_t> cell_first(static_cast<std::size_t>(cell_n.prod()) + 1, 0), cell_ids(tips.size());
  {
    std::vector<std::size_t> of(tips.size());
    for (std::size_t i = 0; i < tips.size(); ++i) ++cell_first[(of[i] = cellIndex(cellOf(tips[i]))) + 1];
    for (std::size_t c = 1; c < cell_first.size(); ++c) cell_first[c] += cell_first[c - 1];
    std::vector<std::uint32_t> fill(cell_first.begin(), cell_first.end() - 1);
    for (std::size_t i = 0; i < tips.size(); ++i) cell_ids[fill[of[i]]++] = static_cast<std::uint32_t>(i);  // ascending per cell
  }
  // The non-empty cells: integer coordinates (for the voxels' occupancy masks) and centres (for
  // the voxels' distance-shell test).
  std::vector<Eigen::Vector3i> tip_cell_coords;
  std::vector<Eigen::Vector3d> tip_cell_centres;
  for (std::size_t c = 0; c + 1 < cell_first.size(); ++c)
    if (cell_first[c + 1] > cell_first[c]) {
      const auto nx = static_cast<std::size_t>(cell_n.x()), ny = static_cast<std::size_t>(cell_n.y());
      const Eigen::Vector3i a = cell_lo + Eigen::Vector3i(static_cast<int>(c % nx), static_cast<int>((c / nx) % ny), static_cast<int>(c / (nx * ny)));
      tip_cell_coords.push_back(a);
      tip_cell_centres.push_back(lo + h * (a.cast<double>().array() + 0.5).matrix());
    }
  const double cell_radius = 0.5 * std::sqrt(3.0) * h;
  // Workspace voxels merged into cubes of about 5 mm (a whole number of voxels, so each voxel lies
  // in one cube); a rotated cube is covered by its axis-aligned box.
  // Per orientation and finger: the touched cells as 64-bit masks over x within rows (z, y) of a
  // window of (2 rc + 1)^3 cells around the voxel centre; a pose ANDs them with the voxel's own
  // masks of cells that hold fingertip centres.
  struct RowBits {
    std::uint32_t word;  ///< ((dz + rc) * wn + (dy + rc)) * nw + x word
    std::int16_t x0;     ///< dx of bit 0
    std::int8_t dy, dz;
    std::uint64_t mask;
  };
  std::vector<std::vector<RowBits>> rel_rows(O * F);
  bool cell_lists = false;
  int rc = 0, wn = 0, nw = 0;
  {
    std::vector<std::vector<Eigen::Vector3d>> cubes(F);
    std::vector<double> cube_half(F);
    for (std::size_t f = 0; f < F; ++f) {
      const double rw = ws[f].resolution();
      const double cw = rw * std::max(1.0, std::round(0.005 / rw));
      cube_half[f] = 0.5 * cw;
      std::vector<Eigen::Vector3i> keys;
      for (const auto& c : ws[f].occupiedCentres()) {
        keys.emplace_back(static_cast<int>(std::floor(c.x() / cw)), static_cast<int>(std::floor(c.y() / cw)), static_cast<int>(std::floor(c.z() / cw)));
      }
      std::sort(keys.begin(), keys.end(), [](const Eigen::Vector3i& a, const Eigen::Vector3i& b) {
        return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
      });
      keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
      for (const auto& k : keys) cubes[f].push_back(cw * (k.cast<double>().array() + 0.5).matrix());
    }
    // Offsets stay within the hand's reach: a dense window of (2 rc + 1)^3 cells marks them.
    double cube_reach = 0.0;
    for (std::size_t f = 0; f < F; ++f) cube_reach = std::max(cube_reach, std::sqrt(3.0) * cube_half[f]);
    rc = static_cast<int>(std::ceil((reach + cube_reach) / h)) + 2;
    // Offsets are stored in 8 bits: for a sigma so fine that the reach spans more than 127 cells
    // (sigma below ~3 mm for this hand) the lists would also be very long, and every pose tests
    // every sample instead (the same result).
    cell_lists = rc <= 127;
    wn = 2 * rc + 1;
    nw = (wn + 63) / 64;
    if (cell_lists) tbb::parallel_for(std::size_t{0}, O, [&](std::size_t oi) {
      const Eigen::Matrix3d& R = rot[oi];
      const Eigen::Matrix3d A = R.cwiseAbs();
      std::vector<char> seen(static_cast<std::size_t>(wn) * wn * wn, 0);
      std::vector<std::int32_t> marked;
      for (std::size_t f = 0; f < F; ++f) {
        const Eigen::Vector3d e = A * Eigen::Vector3d::Constant(cube_half[f]) + Eigen::Vector3d::Constant(1e-9);
        marked.clear();
        for (const auto& w : cubes[f]) {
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
        auto& out = rel_rows[oi * F + f];
        for (const std::int32_t idx : marked) {
          seen[static_cast<std::size_t>(idx)] = 0;
          const int row = idx / wn, bx = idx % wn;
          const auto word = static_cast<std::uint32_t>(row * nw + bx / 64);
          if (out.empty() || out.back().word != word) {
            out.push_back({word, static_cast<std::int16_t>((bx / 64) * 64 - rc), static_cast<std::int8_t>(row % wn - rc),
                           static_cast<std::int8_t>(row / wn - rc), 0});
          }
          out.back().mask |= std::uint64_t{1} << (bx % 64);
        }
      }
    });
  }

  Eigen::AlignedBox3d reach_box = obj.bbox;
  reach_box.min().array() -= hand.fingertip_radius;
  reach_box.max().array() += hand.fingertip_radius;
  std::vector<std::vector<map::PoseRecord>> per_voxel(near.size());
  std::atomic<std::size_t> c_unreach_voxel{0}, c_palm{0}, c_unreach{0}, c_nofc{0}, c_link{0}, c_ik{0}, done{0};
  std::mutex progress_mutex;

  auto evaluate = [&](const tbb::blocked_range<std::size_t>& range) {
    std::vector<std::vector<std::uint32_t>> cand(F);
    std::vector<std::size_t> order(F);
    std::vector<Eigen::AlignedBox3d> boxes(F);
    std::vector<double> overlap(F);
    std::vector<std::vector<char>> allowed(F, std::vector<char>(obj.samples.size(), 0));
    std::vector<std::uint64_t> occ(cell_lists ? static_cast<std::size_t>(wn) * static_cast<std::size_t>(wn) * static_cast<std::size_t>(nw) : 0, 0);
    std::vector<std::size_t> occ_set;
    for (std::size_t vi = range.begin(); vi != range.end(); ++vi) {
      const std::size_t v = near[vi];
      const Eigen::Vector3d centre = m.voxelCenter(v);
      // The voxel centre is the corner (2i+1, 2j+1, 2k+1) of the fingertip cells.
      const auto ijk = m.dims.ijk(v);
      const Eigen::Vector3i corner(2 * static_cast<int>(ijk[0]) + 1, 2 * static_cast<int>(ijk[1]) + 1, 2 * static_cast<int>(ijk[2]) + 1);
      // This voxel's window: which cells around it hold fingertip centres.
      if (cell_lists) {
        for (const std::size_t w : occ_set) occ[w] = 0;
        occ_set.clear();
        for (const Eigen::Vector3i& a : tip_cell_coords) {
          const Eigen::Vector3i d = a - corner;
          if (d.cwiseAbs().maxCoeff() > rc) continue;
          const int bx = d.x() + rc;
          const auto w = static_cast<std::size_t>(((d.z() + rc) * wn + (d.y() + rc)) * nw + bx / 64);
          if (occ[w] == 0) occ_set.push_back(w);
          occ[w] |= std::uint64_t{1} << (bx % 64);
        }
      }
      // A finger with no fingertip cell near its distance shell reaches nothing from this voxel,
      // whatever the orientation: the whole voxel is unreachable.
      bool voxel_ok = true;
      for (std::size_t f = 0; f < F && voxel_ok; ++f) {
        const double rlo = std::max(0.0, shell_lo[f] - cell_radius), rhi = shell_hi[f] + cell_radius;
        bool any = false;
        for (std::size_t k = 0; k < tip_cell_centres.size() && !any; ++k) {
          const double r2 = (tip_cell_centres[k] - centre).squaredNorm();
          any = r2 >= rlo * rlo && r2 <= rhi * rhi;
        }
        voxel_ok = any;
      }
      if (!voxel_ok) {
        c_unreach += O;  // every orientation of the voxel
        ++c_unreach_voxel;
      }
      // The frequent rejections are counted per voxel (one atomic add each, not one per pose).
      std::size_t n_unreach = 0, n_palm = 0;
      for (std::size_t oi = 0; oi < O && voxel_ok; ++oi) {
        const Eigen::Matrix3d& R = rot[oi];
        // 1. Every finger's workspace box must reach the object's box (grown by the fingertip radius).
        bool all = true;
        for (std::size_t f = 0; f < F && all; ++f) {
          const Eigen::AlignedBox3d& rb = rel_boxes[oi * F + f];
          boxes[f] = Eigen::AlignedBox3d(rb.min() + centre, rb.max() + centre);
          all = boxes[f].intersects(reach_box);
        }
        if (!all) {
          ++n_unreach;
          continue;
        }
        Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
        T.linear() = R;
        T.translation() = centre;
        // 2. Palm inside the object: bounding sphere first, then the lattice.
        bool collide = false;
        for (const auto& pb : palm_boxes) {
          if (sdf(T * pb.centre) > pb.radius) continue;
          for (const auto& p : pb.points)
            if (sdf(T * p) < 0.0) {
              collide = true;
              break;
            }
          if (collide) break;
        }
        if (collide) {
          ++n_palm;
          continue;
        }
        // Reachable samples per finger: the fingertip centres in the cells the rotated workspace
        // touches whose position lies in Phi. Most selective finger first (smallest overlap of
        // its workspace box with the object's), so that a finger without candidates ends the
        // test early.
        for (std::size_t f = 0; f < F; ++f) {
          order[f] = f;
          overlap[f] = boxes[f].intersection(reach_box).volume();
          cand[f].clear();
        }
        std::sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
          return overlap[x] < overlap[y] || (overlap[x] == overlap[y] && x < y);
        });
        const Eigen::Matrix3d Rt = R.transpose();
        for (std::size_t oi_f = 0; oi_f < F && all; ++oi_f) {
          const std::size_t f = order[oi_f];
          if (control.brute_candidates || !cell_lists) {  // the oracle of the cell lists: every sample
            for (std::uint32_t smp = 0; smp < tips.size(); ++smp)
              if (ws[f].contains(Rt * (tips[smp] - centre))) cand[f].push_back(smp);
            all = !cand[f].empty();
            continue;
          }
          for (const RowBits& rb : rel_rows[oi * F + f]) {
            std::uint64_t hit = rb.mask & occ[rb.word];
            while (hit != 0) {
              const int b = __builtin_ctzll(hit);
              hit &= hit - 1;
              const std::size_t c = cellIndex(Eigen::Vector3i(corner.x() + rb.x0 + b, corner.y() + rb.dy, corner.z() + rb.dz));
              for (std::uint32_t x = cell_first[c]; x < cell_first[c + 1]; ++x) {
                const std::uint32_t smp = cell_ids[x];
                if (ws[f].contains(Rt * (tips[smp] - centre))) cand[f].push_back(smp);
              }
            }
          }
          std::sort(cand[f].begin(), cand[f].end());
          all = !cand[f].empty();
        }
        if (!all) {
          ++n_unreach;
          continue;
        }
        // 3. Prototype force-closure grasp.
        grasp::PrototypeOptions po;
        po.contact = contact;
        po.initial_tries = opt.prototype_tries;
        po.improve_rounds = opt.prototype_rounds;
        po.candidates_per_round = opt.prototype_candidates;
        po.seed = mix(mix(opt.seed, v), oi);
        const grasp::PrototypeResult proto = grasp::findPrototype(problem, cand, po);
        if (!proto.found) {
          ++c_nofc;
          continue;
        }
        // 4. q_goal by IK, then the links against the object.
        map::PoseRecord rec;
        bool ok = true;
        for (std::size_t f = 0; f < F && ok; ++f) {
          const auto& finger = hand.fingers[static_cast<std::size_t>(finger_idx[f])];
          const std::uint32_t s = proto.contacts[f];
          const Eigen::Vector3d target = R.transpose() * (tips[s] - centre);
          // Start from the joint sample that marked the target's workspace voxel (then the joint
          // box centre and one corner).
          Eigen::VectorXd seed;
          hand::IkOptions iko{1e-4, 200, 3};
          if (ws[f].seed(target, seed)) iko.initial = &seed;
          const hand::IkResult ik = hand::solvePositionIk(finger, target, iko);
          if (ik.status != hand::IkStatus::Converged) {
            ++c_ik;
            ok = false;
            break;
          }
          const hand::FingerPose fp = hand::forwardKinematics(finger, ik.q);
          for (const auto& cap : finger.links) {
            const Eigen::Isometry3d Tf = cap.frame < 0 ? finger.base : fp.frames[static_cast<std::size_t>(cap.frame)];
            for (int k = 0; k <= 4 && ok; ++k) {
              const Eigen::Vector3d pt = T * (Tf * (cap.a + (cap.b - cap.a) * (k / 4.0)));
              if (sdf(pt) < cap.radius) ok = false;
            }
          }
          if (!ok) {
            ++c_link;
            break;
          }
          for (int k = 0; k < ik.q.size(); ++k) rec.q_goal.push_back(static_cast<float>(ik.q[k]));
        }
        if (!ok) continue;
        // 5. Reachable ICR around the prototype.
        for (std::size_t f = 0; f < F; ++f) {
          std::fill(allowed[f].begin(), allowed[f].end(), 0);
          for (auto s : cand[f]) allowed[f][s] = 1;
        }
        const grasp::IcrResult icr = grasp::computeIcr(problem, proto.contacts, {opt.quality_fraction, contact}, &allowed);
        if (!icr.ok) {
          ++c_nofc;
          continue;
        }
        Eigen::Quaternionf q = orientations[oi].cast<float>();
        if (q.w() < 0) q.coeffs() = -q.coeffs();
        rec.orientation = q;
        rec.position = centre.cast<float>();
        rec.epsilon = static_cast<float>(proto.epsilon);
        for (std::size_t f = 0; f < F; ++f) {
          rec.ricr_samples.push_back(static_cast<std::uint32_t>(icr.regions[f].size()));
          rec.ricr_area.push_back(static_cast<float>(icr.areas[f]));
        }
        per_voxel[vi].push_back(std::move(rec));
      }
      c_unreach += n_unreach;
      c_palm += n_palm;
      const std::size_t d = ++done;
      if (progress && progress_mutex.try_lock()) {
        progress(d, near.size());
        progress_mutex.unlock();
      }
    }
  };

  // The provenance of the finished map, and of the checkpoints and shards on the way to it.
  const auto prov = generationProvenance(opt, hand, provenance, control);

  auto assemble = [&](std::size_t upto) {
    map::GraspMap out;
    out.sigma = m.sigma;
    out.dims = m.dims;
    out.origin = m.origin;
    out.voxel_first.assign(N, 0);
    out.voxel_count.assign(N, 0);
    for (std::size_t vi = 0; vi < upto; ++vi) {
      if (per_voxel[vi].empty()) continue;
      const std::size_t v = near[vi];
      out.voxel_first[v] = static_cast<std::uint32_t>(out.poses.size());
      out.voxel_count[v] = static_cast<std::uint32_t>(per_voxel[vi].size());
      for (const auto& r : per_voxel[vi]) out.poses.push_back(r);
    }
    for (std::size_t f = 0; f < F; ++f) {
      out.fingers.push_back(opt.fingers[f]);
      out.finger_dofs.push_back(static_cast<std::uint32_t>(hand.fingers[static_cast<std::size_t>(finger_idx[f])].dofs()));
    }
    out.object.center_of_mass = obj.center_of_mass;
    out.object.gravity = obj.gravity;
    out.object.cylinder_radius = obj.cylinder.radius;
    out.object.cylinder_h_top = obj.cylinder.h_top;
    out.object.cylinder_h_bottom = obj.cylinder.h_bottom;
    out.object.bbox_min = obj.bbox.min();
    out.object.bbox_max = obj.bbox.max();
    out.object.torque_scale = obj.torque_scale;
    for (std::size_t smp = 0; smp < obj.samples.size(); ++smp) {
      out.object.sample_points.push_back(obj.samples.points[smp].cast<float>());
      out.object.sample_normals.push_back(obj.samples.normals[smp].cast<float>());
    }
    out.provenance = prov;
    finalizeMap(out, control.nearest_brute);
    return out;
  };

  // Resume from a checkpoint of the same run: its first K near voxels are done.
  std::size_t start = 0;
  if (!control.checkpoint_path.empty() && std::filesystem::exists(control.checkpoint_path)) {
    try {
      const map::GraspMap ck = map::loadMap(control.checkpoint_path);
      std::vector<std::pair<std::string, std::string>> ck_prov;
      std::size_t done_near = 0;
      for (const auto& kv : ck.provenance) {
        if (kv.first == "checkpoint.done_near") done_near = std::stoull(kv.second);
        else ck_prov.push_back(kv);
      }
      if (ck_prov == prov && ck.dims.size() == N && done_near <= near.size()) {
        for (std::size_t vi = 0; vi < done_near; ++vi) {
          const std::size_t v = near[vi];
          for (std::uint32_t k = 0; k < ck.voxel_count[v]; ++k) per_voxel[vi].push_back(ck.poses[ck.voxel_first[v] + k]);
        }
        start = done_near;
        done = start;
      }
    } catch (const InputError&) {
      // an unreadable or foreign checkpoint is ignored and overwritten
    }
  }
  const std::size_t chunk = 256;
  auto last_ck = std::chrono::steady_clock::now();
  for (std::size_t b = start; b < near.size(); b += chunk) {
    const std::size_t e = std::min(near.size(), b + chunk);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(b, e, 1), evaluate);
    if (!control.checkpoint_path.empty() && e < near.size() &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - last_ck).count() >= control.checkpoint_seconds) {
      map::GraspMap ck = assemble(e);
      ck.provenance.emplace_back("checkpoint.done_near", std::to_string(e));
      map::writeMap(ck, control.checkpoint_path);
      last_ck = std::chrono::steady_clock::now();
    }
  }

  // Assemble in voxel order (deterministic whatever the scheduling).
  m = assemble(near.size());
  if (!control.checkpoint_path.empty()) std::filesystem::remove(control.checkpoint_path);
  stats.valid_voxels = m.validVoxels();
  stats.poses_evaluated = (near.size() - start) * orientations.size();
  stats.poses_palm_collision = c_palm;
  stats.poses_unreachable = c_unreach;
  stats.voxels_out_of_reach = c_unreach_voxel;
  stats.poses_no_fc = c_nofc;
  stats.poses_link_collision = c_link;
  stats.poses_ik_failed = c_ik;
  stats.poses_valid = m.poses.size();
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return m;
}

std::vector<std::pair<std::string, std::string>> generationProvenance(
    const GenerateOptions& opt, const hand::HandModel& hand, const std::vector<std::pair<std::string, std::string>>& extra,
    const RunControl& control) {
  auto num = [](double x) {
    char b[40];
    std::snprintf(b, sizeof b, "%.17g", x);
    return std::string(b);
  };
  std::string finger_list;
  for (const auto& f : opt.fingers) finger_list += (finger_list.empty() ? "" : ",") + f;
  std::vector<std::pair<std::string, std::string>> prov = {{"generate.sigma", num(opt.sigma)},
                  {"generate.orientations", std::to_string(opt.orientations)},
                  {"generate.orientation_set", "super-fibonacci"},
                  {"generate.mu", num(opt.mu)},
                  {"generate.edges", std::to_string(opt.edges)},
                  {"generate.quality_fraction", num(opt.quality_fraction)},
                  {"generate.fingers", finger_list},
                  {"generate.workspace_resolution", num(opt.workspace_resolution)},
                  {"generate.sdf_resolution", num(opt.sdf_resolution)},
                  {"generate.prototype_tries", std::to_string(opt.prototype_tries)},
                  {"generate.prototype_rounds", std::to_string(opt.prototype_rounds)},
                  {"generate.prototype_candidates", std::to_string(opt.prototype_candidates)},
                  {"generate.seed", std::to_string(opt.seed)},
                  {"hand.name", hand.name}};
  for (const auto& kv : extra) prov.push_back(kv);
  if (control.nearest_brute) prov.emplace_back("nearest", "brute");
  if (control.shard_count > 1) prov.emplace_back("shard", std::to_string(control.shard_index) + "/" + std::to_string(control.shard_count));
  return prov;
}

void finalizeMap(map::GraspMap& m, bool nearest_brute) {
  const std::size_t N = m.dims.size();
  std::vector<char> valid(N, 0);
  for (std::size_t v = 0; v < N; ++v) valid[v] = m.voxel_count[v] > 0 ? 1 : 0;
  const map::NearestTable table = nearest_brute ? map::nearestValidBrute(m.dims, valid) : map::nearestValidEdt(m.dims, valid);
  m.nearest.resize(N);
  m.nearest_distance.resize(N);
  for (std::size_t v = 0; v < N; ++v) {
    m.nearest[v] = static_cast<std::int32_t>(table.nearest[v]);
    m.nearest_distance[v] =
        table.distance2[v] < 0 ? -1.0f : static_cast<float>(m.sigma * std::sqrt(static_cast<double>(table.distance2[v])));
  }
  // Zone radii from the bounding box of the valid voxels' cubes.
  Eigen::AlignedBox3d mb;
  for (std::size_t v = 0; v < N; ++v)
    if (valid[v]) {
      mb.extend(m.voxelCenter(v) - Eigen::Vector3d::Constant(m.sigma / 2));
      mb.extend(m.voxelCenter(v) + Eigen::Vector3d::Constant(m.sigma / 2));
    }
  m.zone_inscribed = mb.isEmpty() ? 0.0 : 0.5 * mb.sizes().minCoeff();
  m.zone_circumscribed = mb.isEmpty() ? 0.0 : 0.5 * mb.sizes().norm();
}

map::GraspMap mergeShards(const std::vector<map::GraspMap>& shards, const std::vector<std::string>& names) {
  if (shards.empty()) throw InputError("merge: no shards given");
  auto split = [&](std::size_t s, int& index, int& count) {
    std::vector<std::pair<std::string, std::string>> rest;
    index = -1;
    count = -1;
    for (const auto& kv : shards[s].provenance) {
      if (kv.first == "shard") {
        const auto slash = kv.second.find('/');
        index = std::stoi(kv.second.substr(0, slash));
        count = std::stoi(kv.second.substr(slash + 1));
      } else {
        rest.push_back(kv);
      }
    }
    if (index < 0) throw InputError(names[s] + ": not a shard (no shard=I/N in its provenance)");
    return rest;
  };
  int i0 = 0, n0 = 0;
  const auto prov0 = split(0, i0, n0);
  std::vector<const map::GraspMap*> by_index(static_cast<std::size_t>(n0), nullptr);
  for (std::size_t s = 0; s < shards.size(); ++s) {
    int i = 0, n = 0;
    const auto prov = split(s, i, n);
    if (n != n0 || prov != prov0 || shards[s].dims.size() != shards[0].dims.size()) {
      throw InputError(names[s] + ": shard of a different run than " + names[0]);
    }
    if (by_index[static_cast<std::size_t>(i)] != nullptr) throw InputError(names[s] + ": shard " + std::to_string(i) + "/" + std::to_string(n) + " given twice");
    by_index[static_cast<std::size_t>(i)] = &shards[s];
  }
  for (int i = 0; i < n0; ++i)
    if (by_index[static_cast<std::size_t>(i)] == nullptr) throw InputError("merge: shard " + std::to_string(i) + "/" + std::to_string(n0) + " is missing");
  map::GraspMap m = shards[0];
  m.provenance = prov0;
  m.poses.clear();
  const std::size_t N = m.dims.size();
  for (std::size_t v = 0; v < N; ++v) {
    const map::GraspMap& src = *by_index[v % static_cast<std::size_t>(n0)];
    m.voxel_first[v] = static_cast<std::uint32_t>(m.poses.size());
    m.voxel_count[v] = src.voxel_count[v];
    for (std::uint32_t k = 0; k < src.voxel_count[v]; ++k) m.poses.push_back(src.poses[src.voxel_first[v] + k]);
    if (m.voxel_count[v] == 0) m.voxel_first[v] = 0;
  }
  bool brute = false;
  for (const auto& kv : prov0) brute |= kv.first == "nearest" && kv.second == "brute";
  finalizeMap(m, brute);
  return m;
}

}  // namespace graspmap::generate

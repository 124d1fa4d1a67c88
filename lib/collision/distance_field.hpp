#pragma once
// Private to lib/collision: the signed-distance grid that pre-filters the exact collision tests.

#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "capsule_mesh.hpp"
#include "graspmap/object/object_model.hpp"

namespace graspmap::collision::detail {

/// Trilinear interpolation in the cell whose corner (i, j, k) values value(i + di, j + dj, k + dk)
/// gives, at fractional coordinates f (both grids below).
template <typename Value>
double trilinear(int i, int j, int k, const Eigen::Vector3d& f, const Value& value) {
  double acc = 0.0;
  for (int c = 0; c < 8; ++c) {
    const int di = c & 1, dj = (c >> 1) & 1, dk = (c >> 2) & 1;
    const double w = (di ? f.x() : 1 - f.x()) * (dj ? f.y() : 1 - f.y()) * (dk ? f.z() : 1 - f.z());
    acc += w * value(i + di, j + dj, k + dk);
  }
  return acc;
}

/// Signed distance field of a closed mesh on a regular grid (trilinear); +infinity outside the grid.
class DistanceField {
 public:
  DistanceField() = default;
  /// `tree`: the mesh's triangles, for the nodes' unsigned distances (the same values as the
  /// object's CGAL distance, to round-off, and cheaper); the inside tests stay the object's.
  DistanceField(const object::ObjectModel& m, const TriangleTree& tree, double res, double margin)
      : res_(res), margin_(margin) {
    lo_ = m.bbox.min() - Eigen::Vector3d::Constant(margin);
    const Eigen::Vector3d size = m.bbox.sizes() + Eigen::Vector3d::Constant(2 * margin);
    for (int k = 0; k < 3; ++k) n_[k] = static_cast<int>(std::ceil(size[k] / res)) + 1;
    v_.resize(static_cast<std::size_t>(n_[0]) * n_[1] * n_[2]);
    // Built only for closed meshes (ObjectCollider): every node holds the exact signed distance.
    buildFromMesh(*m.distance, tree);
  }

  /// Watertight mesh: exact unsigned distance at every node; the exact inside test only where
  /// needed. A node's sign is copied to a grid neighbour when either node's distance exceeds the
  /// edge length (the segment between them cannot cross the surface); signs flood from nodes
  /// decided exactly, one exact test per component the flood cannot cross into, plus one at
  /// every node next to the surface. The values equal signedDistance() at every node (to
  /// round-off: the unsigned part comes from the triangle tree).
  void buildFromMesh(const object::MeshDistance& dist, const TriangleTree& tree) {
    const std::size_t total = v_.size();
    std::vector<double> d(total);
    const double far = std::numeric_limits<double>::infinity();
    tbb::parallel_for(0, n_[2], [&](int k) {
      for (int j = 0; j < n_[1]; ++j)
        for (int i = 0; i < n_[0]; ++i)
          d[index(i, j, k)] = tree.distanceCapped(lo_ + res_ * Eigen::Vector3d(i, j, k), far);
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
    return trilinear(i, j, k, Eigen::Vector3d(g.x() - i, g.y() - j, g.z() - k),
                     [&](int a, int b, int c) { return static_cast<double>(v_[index(a, b, c)]); });
  }

  /// Sound bounds lo <= sd(p) <= hi of the true signed distance, for a grid built from a
  /// watertight mesh (exact node values). Trilinear interpolation of a 1-Lipschitz function errs by
  /// at most sum_i w_i |p - x_i| <= sqrt(sum_i w_i |p - x_i|^2) = res sqrt(sum_k f_k (1 - f_k))
  /// <= res sqrt(3) / 2 (docs/collision.md); outside the grid p lies at least `margin` from the
  /// object's box, so sd(p) >= margin there.
  void bounds(const Eigen::Vector3d& p, double& lo, double& hi) const {
    const double v = (*this)(p);
    if (!std::isfinite(v)) {
      lo = margin_;
      hi = std::numeric_limits<double>::infinity();
      return;
    }
    const double e = 0.5 * std::sqrt(3.0) * res_ + 1e-6;  // + float rounding of the node values
    lo = v - e;
    hi = v + e;
  }

 private:
  [[nodiscard]] std::size_t index(int i, int j, int k) const {
    return static_cast<std::size_t>(i) + static_cast<std::size_t>(n_[0]) * (static_cast<std::size_t>(j) + static_cast<std::size_t>(n_[1]) * k);
  }
  double res_ = 1.0;
  double margin_ = 0.0;
  Eigen::Vector3d lo_ = Eigen::Vector3d::Zero();
  int n_[3] = {0, 0, 0};
  std::vector<float> v_;
};

/// Unsigned distance to a mesh's surface, capped, on a fine regular grid, built lazily in blocks
/// of 8^3 nodes on first use (thread-safe: a block is computed from exact distances and published
/// with one compare-and-swap; whichever thread builds it, its values are the same). Meant for
/// the thin shell near the surface that the coarse signed grid cannot decide: only the blocks
/// that queries reach are ever built. The nodes hold min(u, cap): that function is 1-Lipschitz
/// too, so the bounds below bound it, and they bound u itself wherever they lie below the cap
/// (callers compare them with radii below it).
class LazyUnsignedField {
 public:
  static constexpr int kB = 8;  ///< nodes per block edge

  LazyUnsignedField(const TriangleTree& tree, double cap, const Eigen::Vector3d& lo, const Eigen::Vector3d& size,
                    double res)
      : tree_(&tree), cap_(cap), lo_(lo), res_(res) {
    for (int k = 0; k < 3; ++k) {
      n_[k] = static_cast<int>(std::ceil(size[k] / res)) + 1;
      nb_[k] = (n_[k] + kB - 1) / kB;
    }
    const std::size_t blocks = static_cast<std::size_t>(nb_[0]) * nb_[1] * nb_[2];
    blocks_ = std::make_unique<std::atomic<float*>[]>(blocks);
    for (std::size_t b = 0; b < blocks; ++b) blocks_[b].store(nullptr, std::memory_order_relaxed);
    count_ = blocks;
  }
  ~LazyUnsignedField() {
    for (std::size_t b = 0; b < count_; ++b) delete[] blocks_[b].load(std::memory_order_relaxed);
  }
  LazyUnsignedField(const LazyUnsignedField&) = delete;
  LazyUnsignedField& operator=(const LazyUnsignedField&) = delete;

  /// Sound bounds lo <= min(u(p), cap) <= hi of the capped unsigned distance (interpolation
  /// error res * sqrt(sum_k f_k (1 - f_k)) for a 1-Lipschitz function, docs/collision.md, plus
  /// float storage); false outside the grid. lo bounds u(p) too, and so does hi when it is below
  /// the cap.
  bool bounds(const Eigen::Vector3d& p, double& lo, double& hi) const {
    const Eigen::Vector3d g = (p - lo_) / res_;
    const int i = static_cast<int>(std::floor(g.x())), j = static_cast<int>(std::floor(g.y())),
              k = static_cast<int>(std::floor(g.z()));
    if (i < 0 || j < 0 || k < 0 || i >= n_[0] - 1 || j >= n_[1] - 1 || k >= n_[2] - 1) return false;
    const double fx = g.x() - i, fy = g.y() - j, fz = g.z() - k;
    double acc = 0.0;
    const int bx = i / kB, by = j / kB, bz = k / kB;
    if (i - bx * kB < kB - 1 && j - by * kB < kB - 1 && k - bz * kB < kB - 1) {
      // The cell's eight corners lie in one block (most cells): one lookup of it, the same sum.
      const float* v = blockOf(bx, by, bz);
      acc = trilinear(i, j, k, Eigen::Vector3d(fx, fy, fz), [&](int a, int b, int c) {
        return static_cast<double>(v[((c - bz * kB) * kB + (b - by * kB)) * kB + (a - bx * kB)]);
      });
    } else {
      acc = trilinear(i, j, k, Eigen::Vector3d(fx, fy, fz), [&](int a, int b, int c) { return node(a, b, c); });
    }
    const double e = res_ * std::sqrt(fx * (1 - fx) + fy * (1 - fy) + fz * (1 - fz)) + 1e-6;
    lo = acc - e;
    hi = acc + e;
    return true;
  }
  [[nodiscard]] double cap() const { return cap_; }
  /// Blocks built so far (for tests and benchmarks).
  [[nodiscard]] std::size_t builtBlocks() const {
    std::size_t n = 0;
    for (std::size_t b = 0; b < count_; ++b) n += blocks_[b].load(std::memory_order_relaxed) != nullptr;
    return n;
  }

 private:
  [[nodiscard]] const float* blockOf(int bx, int by, int bz) const {
    const std::size_t b = static_cast<std::size_t>(bx) + static_cast<std::size_t>(nb_[0]) *
                                                             (static_cast<std::size_t>(by) + static_cast<std::size_t>(nb_[1]) * bz);
    const float* v = blocks_[b].load(std::memory_order_acquire);
    return v != nullptr ? v : build(b, bx, by, bz);
  }
  [[nodiscard]] double node(int i, int j, int k) const {
    const int bx = i / kB, by = j / kB, bz = k / kB;
    const float* v = blockOf(bx, by, bz);
    return v[((k - bz * kB) * kB + (j - by * kB)) * kB + (i - bx * kB)];
  }
  const float* build(std::size_t b, int bx, int by, int bz) const {
    auto* v = new float[kB * kB * kB];
    for (int z = 0; z < kB; ++z)
      for (int y = 0; y < kB; ++y)
        for (int x = 0; x < kB; ++x) {
          const Eigen::Vector3d q = lo_ + res_ * Eigen::Vector3d(bx * kB + x, by * kB + y, bz * kB + z);
          v[(z * kB + y) * kB + x] = static_cast<float>(tree_->distanceCapped(q, cap_));
        }
    float* expected = nullptr;
    if (!blocks_[b].compare_exchange_strong(expected, v, std::memory_order_acq_rel)) {
      delete[] v;  // another thread published the same values first
      return expected;
    }
    return v;
  }

  const TriangleTree* tree_;
  double cap_;
  Eigen::Vector3d lo_;
  double res_;
  int n_[3] = {0, 0, 0};
  int nb_[3] = {0, 0, 0};
  std::unique_ptr<std::atomic<float*>[]> blocks_;
  std::size_t count_ = 0;
};

}  // namespace graspmap::collision::detail

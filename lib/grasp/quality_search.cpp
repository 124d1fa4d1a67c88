/// The quality tests of the searches (graspmap/grasp/quality_search.hpp): the cheap bounds and
/// separations, and epsilon by expanding polytope (epsilonFast and its threshold variants).
#include "graspmap/grasp/quality_search.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <queue>
#include <vector>

#include "quality_detail.hpp"

namespace graspmap::grasp {

using detail::kEpsilonFloor;
using detail::scaleOf;
using Vec6 = detail::Vec6;

bool supportBelow(const WrenchSet& W, double threshold, int iterations, Vec6* direction) {
  const Eigen::Index n = W.cols();
  if (n == 0) return true;
  Vec6 z = W.rowwise().sum() / static_cast<double>(n);  // the centroid, inside conv(W)
  for (int it = 0; it <= iterations; ++it) {
    Eigen::Index s = 0;
    double m = std::numeric_limits<double>::infinity();
    for (Eigen::Index i = 0; i < n; ++i) {
      const double d = z.dot(W.col(i));
      if (d < m) {
        m = d;
        s = i;
      }
    }
    const double zz = z.squaredNorm();
    // h(-z / |z|) = -m / |z| < threshold, without the square root.
    if (threshold == 0.0 ? m > 0.0
                         : (threshold > 0.0 ? m > 0.0 || m * m < threshold * threshold * zz
                                            : m > 0.0 && m * m > threshold * threshold * zz)) {
      if (direction != nullptr) *direction = -z.normalized();
      return true;
    }
    const Vec6 step = W.col(s) - z;
    const double len2 = step.squaredNorm();
    if (!(len2 > 0.0) || zz - m <= 1e-15 * zz) return false;  // z is (nearly) the nearest point
    z += std::clamp((zz - m) / len2, 0.0, 1.0) * step;        // exact line search towards w_s
  }
  return false;
}

bool separatedFromOrigin(const WrenchSet& W, int iterations, Vec6* separating) {
  return supportBelow(W, 0.0, iterations, separating);
}

double epsilonUpperBound(const WrenchSet& W) {
  const Eigen::Index n = W.cols();
  if (n == 0) return 0.0;
  double ub = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 6; ++k) ub = std::min({ub, W.row(k).maxCoeff(), -W.row(k).minCoeff()});
  const Vec6 c = W.rowwise().sum();
  auto support = [&](const Vec6& d) {
    const double len = d.norm();
    if (!(len > 0.0)) return std::numeric_limits<double>::infinity();
    double h = -std::numeric_limits<double>::infinity();
    for (Eigen::Index i = 0; i < n; ++i) h = std::max(h, W.col(i).dot(d));
    return h / len;
  };
  Vec6 d = -c;
  ub = std::min(ub, support(d));
  d.tail<3>().setZero();
  ub = std::min(ub, support(d));
  d = -c;
  d.head<3>().setZero();
  ub = std::min(ub, support(d));
  return ub;
}

// ---- Reference: full hull with qhull -------------------------------------------------------------

// ---- Fast: expanding polytope --------------------------------------------------------------------

namespace {

/// Unit normal of the hyperplane through 6 points by Gaussian elimination (partial pivoting,
/// complete pivoting for a column that is nearly empty) on the 5 x 6 matrix of edge vectors (the brute-force oracle
/// uses cofactors instead, so the two paths share no arithmetic). Returns |last pivot| / |first pivot| (0 when
/// dependent).
double hyperplaneFast(const std::array<const double*, 6>& p, Vec6& n) {
  double M[5][6];
  for (int r = 0; r < 5; ++r)
    for (int c = 0; c < 6; ++c) M[r][c] = p[r + 1][c] - p[0][c];
  int col_of[6] = {0, 1, 2, 3, 4, 5};  // column permutation
  double first = 0.0, last = 0.0;
  double scale = 0.0;
  for (int r = 0; r < 5; ++r)
    for (int c = 0; c < 6; ++c) scale = std::max(scale, std::abs(M[r][c]));
  for (int k = 0; k < 5; ++k) {
    // Partial pivoting in column k; complete pivoting only when that column is (nearly) empty.
    int pr = k, pc = k;
    double best = -1.0;
    for (int r = k; r < 5; ++r)
      if (std::abs(M[r][k]) > best) {
        best = std::abs(M[r][k]);
        pr = r;
      }
    if (!(best > 1e-3 * scale)) {
      for (int r = k; r < 5; ++r)
        for (int c = k; c < 6; ++c)
          if (std::abs(M[r][c]) > best) {
            best = std::abs(M[r][c]);
            pr = r;
            pc = c;
          }
    }
    if (!(best > 0.0)) return 0.0;
    if (k == 0) first = best;
    last = best;
    if (pr != k)
      for (int c = 0; c < 6; ++c) std::swap(M[k][c], M[pr][c]);
    if (pc != k) {
      for (int r = 0; r < 5; ++r) std::swap(M[r][k], M[r][pc]);
      std::swap(col_of[k], col_of[pc]);
    }
    for (int r = k + 1; r < 5; ++r) {
      const double f = M[r][k] / M[k][k];
      if (f == 0.0) continue;
      for (int c = k; c < 6; ++c) M[r][c] -= f * M[k][c];
    }
  }
  // Null vector: free variable (permuted column 5) = 1, back-substitute.
  double x[6];
  x[5] = 1.0;
  for (int k = 4; k >= 0; --k) {
    double sum = M[k][5];
    for (int c = k + 1; c < 5; ++c) sum += M[k][c] * x[c];
    x[k] = -sum / M[k][k];
  }
  for (int k = 0; k < 6; ++k) n[col_of[k]] = x[k];
  n.normalize();
  return last / first;
}

struct Facet {
  std::array<int, 6> v{};
  std::array<int, 6> nb{};  // nb[j]: facet across the ridge that omits v[j]
  Vec6 n;
  double b = 0.0;
  bool alive = true;
};

class Epa {
 public:
  Epa(const WrenchSet& W, double threshold) : W_(W), scale_(scaleOf(W)), threshold_(threshold) {}

  /// Returns false on a degenerate configuration (the caller falls back to the hull). `same`, when
  /// given, receives the thresholds for which the run would be the same: it depends on the
  /// threshold only through the checks `upper <= threshold` after each support step.
  bool run(QualityResult& r, ThresholdRange* same = nullptr) {
    if (!initialSimplex()) return false;
    const double tol_stop = 1e-12 * scale_;
    using Item = std::pair<double, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
    for (int f = 0; f < static_cast<int>(facets_.size()); ++f) heap.push({facets_[f].b, f});
    const int max_iterations = static_cast<int>(W_.cols()) + 1;
    double upper = std::numeric_limits<double>::infinity();
    Vec6 upper_dir = Vec6::Zero();
    while (!heap.empty()) {
      const auto [b, f] = heap.top();
      heap.pop();
      if (!facets_[f].alive) continue;
      // Support of conv(W) in the facet's normal direction.
      proj_.noalias() = W_.transpose() * facets_[f].n;
      Eigen::Index s = 0;
      const double h = proj_.maxCoeff(&s);
      if (h - b <= tol_stop) {
        r.epsilon = b;
        r.facets = alive_;
        r.direction = facets_[f].n;
        // Every check so far had upper > threshold: the same for any threshold below the last upper.
        if (same) *same = {-std::numeric_limits<double>::infinity(), upper};
        return true;
      }
      const double upper_before = upper;
      if (h < upper) {  // epsilon <= h(d) for every unit d
        upper = h;
        upper_dir = facets_[f].n;
      }
      if (upper <= threshold_) {
        r.epsilon = upper;
        r.facets = alive_;
        r.below_threshold = true;
        r.direction = upper_dir;
        // The earlier checks passed (upper_before > threshold) and this one stops.
        if (same) *same = {upper, upper_before};
        return true;
      }
      if (++r.iterations > max_iterations || in_[static_cast<std::size_t>(s)]) return false;
      const std::size_t before = facets_.size();
      if (!insert(static_cast<int>(s), f)) return false;
      for (std::size_t k = before; k < facets_.size(); ++k) heap.push({facets_[k].b, static_cast<int>(k)});
    }
    return false;
  }

 private:
  Vec6 point(int i) const { return W_.col(i); }

  bool initialSimplex() {
    // Greedy: farthest point from the origin, then repeatedly the point farthest from the affine
    // hull of those chosen.
    const Eigen::Index n = W_.cols();
    in_.assign(static_cast<std::size_t>(n), 0);
    Eigen::Index first = 0;
    double far = -1.0;
    for (Eigen::Index i = 0; i < n; ++i)
      if (W_.col(i).squaredNorm() > far) {
        far = W_.col(i).squaredNorm();
        first = i;
      }
    std::vector<int> chosen{static_cast<int>(first)};
    Eigen::Matrix<double, 6, Eigen::Dynamic> Q(6, 0);
    const Vec6 p0 = point(static_cast<int>(first));
    for (int dim = 0; dim < 6; ++dim) {
      Eigen::Index best = -1;
      double best_d = 1e-9 * scale_;
      Vec6 best_res;
      for (Eigen::Index i = 0; i < n; ++i) {
        Vec6 d = W_.col(i) - p0;
        if (Q.cols() > 0) d -= Q * (Q.transpose() * d);
        const double len = d.norm();
        if (len > best_d) {
          best_d = len;
          best = i;
          best_res = d;
        }
      }
      if (best < 0) return false;
      chosen.push_back(static_cast<int>(best));
      Q.conservativeResize(6, Q.cols() + 1);
      Q.col(Q.cols() - 1) = best_res / best_d;
    }
    interior_.setZero();
    for (int c : chosen) {
      interior_ += point(c);
      in_[static_cast<std::size_t>(c)] = 1;
    }
    interior_ /= 7.0;
    for (int omit = 0; omit < 7; ++omit) {
      std::array<int, 6> v{};
      for (int k = 0, j = 0; k < 7; ++k)
        if (k != omit) v[j++] = chosen[k];
      if (!addFacet(v)) return false;
    }
    ridges_.clear();
    for (int f = 0; f < 7; ++f)
      for (int j = 0; j < 6; ++j) ridges_.push_back({ridgeKey(facets_[f].v, j), f, j});
    return pairRidges();
  }

  struct RidgeRef {
    std::uint64_t key;
    int facet;
    int slot;
  };
  struct RidgeSlot {
    std::uint32_t stamp = 0;
    std::uint32_t ref = 0;
    bool paired = false;
  };

  /// Connects the facets of ridges_ that share a ridge; every ridge must occur exactly twice
  /// (else the polytope did not close: false).
  bool pairRidges() {
    const std::size_t m = ridges_.size();
    if (m % 2 != 0) return false;
    // Open addressing in a per-thread table (cleared by a generation stamp): each ridge key must
    // occur exactly twice.
    thread_local std::vector<RidgeSlot> table;
    thread_local std::uint32_t stamp = 0;
    std::size_t cap = 64;
    while (cap < 2 * m) cap <<= 1;
    if (table.size() < cap || ++stamp == 0) {
      table.assign(std::max(cap, table.size()), RidgeSlot{});
      stamp = 1;
    }
    const std::size_t mask = cap - 1;
    std::size_t pairs = 0;
    for (std::size_t i = 0; i < m; ++i) {
      const std::uint64_t key = ridges_[i].key;
      std::size_t h = static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> 40) & mask;
      while (true) {
        RidgeSlot& e = table[h];
        if (e.stamp != stamp) {
          e = {stamp, static_cast<std::uint32_t>(i), false};
          break;
        }
        const RidgeRef& a = ridges_[e.ref];
        if (a.key == key) {
          if (e.paired) return false;  // a third facet on one ridge
          const RidgeRef& b = ridges_[i];
          facets_[static_cast<std::size_t>(a.facet)].nb[static_cast<std::size_t>(a.slot)] = b.facet;
          facets_[static_cast<std::size_t>(b.facet)].nb[static_cast<std::size_t>(b.slot)] = a.facet;
          e.paired = true;
          ++pairs;
          break;
        }
        h = (h + 1) & mask;
      }
    }
    return 2 * pairs == m;
  }

  static std::uint64_t ridgeKey(const std::array<int, 6>& v, int omit) {
    std::array<int, 5> r{};
    for (int k = 0, j = 0; k < 6; ++k)
      if (k != omit) r[j++] = v[k];
    // Sorting network for 5 elements (9 compare-exchanges).
    auto cx = [&r](int a, int b) {
      if (r[static_cast<std::size_t>(b)] < r[static_cast<std::size_t>(a)])
        std::swap(r[static_cast<std::size_t>(a)], r[static_cast<std::size_t>(b)]);
    };
    cx(0, 1);
    cx(3, 4);
    cx(2, 4);
    cx(2, 3);
    cx(0, 3);
    cx(0, 2);
    cx(1, 4);
    cx(1, 3);
    cx(1, 2);
    std::uint64_t key = 0;
    for (int x : r) key = (key << 12) | static_cast<std::uint64_t>(x);
    return key;
  }

  bool addFacet(const std::array<int, 6>& v) {
    Facet F;
    F.v = v;
    F.nb.fill(-1);
    std::array<const double*, 6> p{};  // the columns of W, contiguous (column-major)
    for (int k = 0; k < 6; ++k) p[k] = W_.data() + 6 * static_cast<std::ptrdiff_t>(v[k]);
    if (hyperplaneFast(p, F.n) < 1e-10) return false;  // nearly degenerate simplex: let qhull decide
    const Eigen::Map<const Vec6> p0(p[0]);
    if (F.n.dot(interior_ - p0) > 0.0) F.n = -F.n;
    F.b = F.n.dot(p0);
    facets_.push_back(F);
    ++alive_;
    return true;
  }

  /// The facet through the horizon ridge (v without v[j]) and the new point ps, without the 5 x 6
  /// elimination: both facets on the ridge have normals orthogonal to it, so the new normal is
  /// their combination orthogonal to ps - q (q a ridge vertex). It is kept only when it is
  /// orthogonal to every edge from q to 1e-13 of the scale (far inside the visibility tolerance);
  /// otherwise, and when the combination cancels, addFacet decides from the points.
  bool addFacetFromRidge(const std::array<int, 6>& v, int j, const Vec6& nf, const Vec6& ng, const Vec6& ps) {
    const int qi = v[static_cast<std::size_t>((j + 1) % 6)];
    const Eigen::Map<const Vec6> q(W_.data() + 6 * static_cast<std::ptrdiff_t>(qi));
    const Vec6 e = ps - q;
    const double a = ng.dot(e), c = nf.dot(e);
    const Vec6 m = a * nf - c * ng;
    const double len = m.norm();
    if (!(len > 1e-3 * (std::abs(a) + std::abs(c)))) return addFacet(v);
    const Vec6 n = m / len;
    const double tol = 1e-13 * scale_;
    for (int k = 0; k < 6; ++k) {
      if (v[static_cast<std::size_t>(k)] == qi) continue;
      const Eigen::Map<const Vec6> pk(W_.data() + 6 * static_cast<std::ptrdiff_t>(v[static_cast<std::size_t>(k)]));
      if (!(std::abs(n.dot(pk - q)) <= tol)) return addFacet(v);
    }
    Facet F;
    F.v = v;
    F.nb.fill(-1);
    F.n = n;
    const Eigen::Map<const Vec6> p0(W_.data() + 6 * static_cast<std::ptrdiff_t>(v[0]));
    if (F.n.dot(interior_ - p0) > 0.0) F.n = -F.n;
    F.b = F.n.dot(p0);
    facets_.push_back(F);
    ++alive_;
    return true;
  }

  bool insert(int s, int start) {
    const Vec6 ps = point(s);
    const double tol_vis = 1e-12 * scale_;
    visible_.assign(1, start);
    mark_.assign(facets_.size(), 0);  // 1 visible, 2 not visible
    mark_[static_cast<std::size_t>(start)] = 1;
    for (std::size_t q = 0; q < visible_.size(); ++q) {
      for (int g : facets_[static_cast<std::size_t>(visible_[q])].nb) {
        if (g < 0) return false;
        if (mark_[static_cast<std::size_t>(g)]) continue;
        const bool vis = facets_[g].n.dot(ps) - facets_[g].b > tol_vis;
        mark_[static_cast<std::size_t>(g)] = vis ? 1 : 2;
        if (vis) visible_.push_back(g);
      }
    }
    ridges_.clear();
    for (int f : visible_) {
      for (int j = 0; j < 6; ++j) {
        const int g = facets_[f].nb[j];
        if (mark_[static_cast<std::size_t>(g)] == 1) continue;
        std::array<int, 6> v = facets_[f].v;
        v[j] = s;  // the horizon ridge plus the new point
        if (!addFacetFromRidge(v, j, facets_[f].n, facets_[g].n, ps)) return false;
        const int nf = static_cast<int>(facets_.size()) - 1;
        facets_[nf].nb[j] = g;
        for (int& back : facets_[g].nb)
          if (back == f) back = nf;
        // The new facet's other ridges (all contain s) pair up among the new facets.
        for (int k = 0; k < 6; ++k)
          if (k != j) ridges_.push_back({ridgeKey(facets_[nf].v, k), nf, k});
      }
    }
    if (!pairRidges()) return false;  // the new cone did not close: inconsistent visibility
    for (int f : visible_) {
      facets_[f].alive = false;
      --alive_;
    }
    in_[static_cast<std::size_t>(s)] = 1;
    return true;
  }

  const WrenchSet& W_;
  Eigen::VectorXd proj_;
  double scale_;
  double threshold_;
  std::vector<int> visible_;
  std::vector<char> mark_;
  std::vector<RidgeRef> ridges_;
  Vec6 interior_;
  std::vector<Facet> facets_;
  std::vector<char> in_;
  int alive_ = 0;
};

}  // namespace

QualityResult epsilonFast(const WrenchSet& W) {
  if (!hasFullRank(W)) {
    QualityResult r;
    r.method = QualityMethod::Fast;
    r.status = FcStatus::RankDeficient;
    return r;
  }
  return epsilonFastFullRank(W);
}

QualityResult epsilonFastFullRank(const WrenchSet& W) {
  return epsilonFastAbove(W, -std::numeric_limits<double>::infinity());
}

QualityResult epsilonFastAbove(const WrenchSet& W, double threshold) {
  return epsilonFastAbove(W, threshold, nullptr);
}

QualityResult epsilonFastAbove(const WrenchSet& W, double threshold, ThresholdRange* same) {
  QualityResult r;
  r.method = QualityMethod::Fast;
  if (same) *same = {};    // empty until a run says otherwise
  if (W.cols() >= 4096) {  // ridge keys pack 12-bit indices
    QualityResult h = epsilonHull(W);
    h.method = QualityMethod::Fast;
    h.fell_back = true;
    return h;
  }
  Epa epa(W, threshold);
  if (!epa.run(r, same)) {  // `same` stays empty: run() writes it only when it succeeds
    QualityResult h = epsilonHull(W);
    h.method = QualityMethod::Fast;
    h.fell_back = true;
    h.iterations = r.iterations;
    return h;
  }
  if (r.below_threshold) return r;
  if (r.epsilon > kEpsilonFloor * scaleOf(W)) {
    r.status = FcStatus::ForceClosure;
  } else {
    r.status = FcStatus::NotForceClosure;
    r.epsilon = 0.0;
  }
  return r;
}

}  // namespace graspmap::grasp

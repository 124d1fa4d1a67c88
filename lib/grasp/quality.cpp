#include "graspmap/grasp/quality.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <queue>
#include <vector>

#include "graspmap/core/error.hpp"
#include "hull6.hpp"
#include "qhull_epsilon.hpp"

namespace graspmap::grasp {

namespace {
/// Balls smaller than this (relative to the largest wrench norm) count as "origin on the
/// boundary": not force closure. Documented in docs/grasp-analysis.md.
constexpr double kEpsilonFloor = 1e-10;
using Vec6 = Eigen::Matrix<double, 6, 1>;

double scaleOf(const WrenchSet& W) {
  double s = 0.0;
  for (Eigen::Index i = 0; i < W.cols(); ++i) s = std::max(s, W.col(i).norm());
  return s;
}
}  // namespace

const char* toString(QualityMethod m) { return m == QualityMethod::Fast ? "fast" : "hull"; }

QualityMethod parseQualityMethod(const std::string& s) {
  if (s == "fast") return QualityMethod::Fast;
  if (s == "hull") return QualityMethod::Hull;
  throw InputError("method = '" + s + "': must be 'fast' or 'hull'");
}

const char* toString(FcStatus s) {
  switch (s) {
    case FcStatus::ForceClosure: return "force_closure";
    case FcStatus::NotForceClosure: return "not_force_closure";
    case FcStatus::RankDeficient: return "rank_deficient";
  }
  return "unknown";
}

bool hasFullRank(const WrenchSet& W) {
  if (W.cols() < 7) return false;  // the origin cannot be interior to fewer than 7 points in 6D
  const Eigen::Matrix<double, 6, 6> G = W * W.transpose();
  // A certain "yes" first, without the eigensolver: the smallest eigenvalue is at least
  // 1 / trace(G^-1) and the largest at most trace(G), so a ratio of those above twice the
  // threshold below leaves the eigenvalues' ratio above it (the factor 2 covers round-off).
  {
    const Eigen::LLT<Eigen::Matrix<double, 6, 6>> llt(G);
    if (llt.info() == Eigen::Success) {
      const double ti = llt.solve(Eigen::Matrix<double, 6, 6>::Identity()).trace();
      if (ti > 0.0 && std::isfinite(ti) && 1.0 / ti > 2e-14 * G.trace()) return true;
    }
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(G, Eigen::EigenvaluesOnly);
  const auto ev = es.eigenvalues();  // ascending; squares of the singular values
  // Singular values are the square roots: a ratio of 1e-14 here is 1e-7 between the smallest
  // and largest singular value, well above the round-off of the Gram matrix (~1e-16).
  return ev(5) > 0.0 && ev(0) > 1e-14 * ev(5);
}

// ---- Force-closure pre-test: non-negative least squares ------------------------------------------

namespace {

/// Least squares min |A s - b| for k <= 6 columns of 6 rows (A's columns at cols[0..k)), by
/// Householder QR with column pivoting as Eigen's ColPivHouseholderQR does it: the column of
/// largest remaining norm first, and the coefficients of the columns past the numerical rank (a
/// pivot at most 6 machine epsilons times the first) are 0. Fixed-size, for the NNLS's inner steps.
void pivotedLeastSquares(const double* const* cols, int k, const Vec6& b, double* s) {
  double a[6][6];  // a[j]: column j (permuted), rows 0..5
  int perm[6];
  for (int j = 0; j < k; ++j) {
    for (int r = 0; r < 6; ++r) a[j][r] = cols[j][r];
    perm[j] = j;
  }
  double y[6];
  for (int r = 0; r < 6; ++r) y[r] = b[r];
  const double thr = std::numeric_limits<double>::epsilon() * 6.0;
  double first = 0.0;
  int rank = k;
  for (int i = 0; i < k; ++i) {
    int p = i;
    double best = -1.0;
    for (int j = i; j < k; ++j) {
      double n2 = 0.0;
      for (int r = i; r < 6; ++r) n2 += a[j][r] * a[j][r];
      if (n2 > best) {
        best = n2;
        p = j;
      }
    }
    if (p != i) {
      std::swap(a[i], a[p]);
      std::swap(perm[i], perm[p]);
    }
    const double norm = std::sqrt(best);
    if (i == 0) first = norm;
    if (!(norm > thr * first)) {
      rank = i;
      break;
    }
    const double alpha = a[i][i] > 0.0 ? -norm : norm;
    double v[6] = {0, 0, 0, 0, 0, 0};
    double vv = 0.0;
    for (int r = i; r < 6; ++r) {
      v[r] = r == i ? a[i][r] - alpha : a[i][r];
      vv += v[r] * v[r];
    }
    a[i][i] = alpha;
    for (int r = i + 1; r < 6; ++r) a[i][r] = 0.0;
    if (vv > 0.0) {
      const double scale = 2.0 / vv;
      for (int j = i + 1; j < k; ++j) {
        double d = 0.0;
        for (int r = i; r < 6; ++r) d += v[r] * a[j][r];
        d *= scale;
        for (int r = i; r < 6; ++r) a[j][r] -= d * v[r];
      }
      double d = 0.0;
      for (int r = i; r < 6; ++r) d += v[r] * y[r];
      d *= scale;
      for (int r = i; r < 6; ++r) y[r] -= d * v[r];
    }
  }
  double x[6] = {0, 0, 0, 0, 0, 0};
  for (int i = rank - 1; i >= 0; --i) {
    double t = y[i];
    for (int j = i + 1; j < rank; ++j) t -= a[j][i] * x[j];
    x[i] = t / a[i][i];
  }
  for (int j = 0; j < k; ++j) s[perm[j]] = x[j];
}

}  // namespace

FcStatus forceClosure(const WrenchSet& W, Vec6* bounding) {
  if (bounding != nullptr) bounding->setZero();
  if (!hasFullRank(W)) {
    if (bounding != nullptr && W.cols() > 0) {
      // The Gram matrix's eigenvector of the smallest eigenvalue: W has (almost) no extent along it.
      const Eigen::Matrix<double, 6, 6> G = W * W.transpose();
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(G);
      *bounding = es.eigenvectors().col(0);
    }
    return FcStatus::RankDeficient;
  }
  const Eigen::Index n = W.cols();
  const Vec6 b = -W.rowwise().sum();
  const double tol = 1e-12 * std::max(1.0, b.norm());
  // Lawson-Hanson active-set NNLS for min |W x - b|, x >= 0. The passive columns stay linearly
  // independent, so there are at most 6 of them: the least-squares solves use fixed-size storage
  // (a larger passive set, possible only through round-off, takes the dynamic path).
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  std::vector<char> passive(static_cast<std::size_t>(n), 0);
  std::vector<Eigen::Index> P;
  P.reserve(static_cast<std::size_t>(n));
  Eigen::VectorXd sP(n);  // the first k entries hold the passive set's solution
  for (int outer = 0; outer < 3 * n; ++outer) {
    const Vec6 r = b - W * x;
    Eigen::Index t = -1;
    double best = tol;
    for (Eigen::Index j = 0; j < n; ++j)
      if (!passive[j]) {
        const double wj = W.col(j).dot(r);
        if (wj > best) {
          best = wj;
          t = j;
        }
      }
    if (t < 0) break;
    passive[t] = 1;
    for (int inner = 0; inner < 3 * n; ++inner) {
      P.clear();
      for (Eigen::Index j = 0; j < n; ++j)
        if (passive[j]) P.push_back(j);
      const auto k = static_cast<Eigen::Index>(P.size());
      if (k <= 6) {
        const double* cols[6];
        for (Eigen::Index c = 0; c < k; ++c) cols[c] = W.col(P[static_cast<std::size_t>(c)]).data();
        pivotedLeastSquares(cols, static_cast<int>(k), b, sP.data());
      } else {
        Eigen::Matrix<double, 6, Eigen::Dynamic> A(6, k);
        for (Eigen::Index c = 0; c < k; ++c) A.col(c) = W.col(P[static_cast<std::size_t>(c)]);
        sP.head(k) = A.colPivHouseholderQr().solve(b);
      }
      bool feasible = true;
      for (Eigen::Index c = 0; c < k; ++c) feasible &= sP[c] > 0.0;
      if (feasible) {
        x.setZero();
        for (Eigen::Index c = 0; c < k; ++c) x[P[static_cast<std::size_t>(c)]] = sP[c];
        break;
      }
      double alpha = 1.0;
      for (Eigen::Index c = 0; c < k; ++c) {
        const double s = sP[c];
        const Eigen::Index j = P[static_cast<std::size_t>(c)];
        if (s <= 0.0) alpha = std::min(alpha, x[j] / (x[j] - s));
      }
      for (Eigen::Index c = 0; c < k; ++c) {
        const Eigen::Index j = P[static_cast<std::size_t>(c)];
        x[j] += alpha * (sP[c] - x[j]);
        if (x[j] <= 1e-15) {
          x[j] = 0.0;
          passive[j] = 0;
        }
      }
    }
  }
  const Vec6 r = b - W * x;
  const double residual = r.norm();
  if (residual <= 1e-9 * std::max(1.0, b.norm())) return FcStatus::ForceClosure;
  if (bounding != nullptr) *bounding = r / residual;
  return FcStatus::NotForceClosure;
}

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
    z += std::clamp((zz - m) / len2, 0.0, 1.0) * step;      // exact line search towards w_s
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

QualityResult epsilonHull(const WrenchSet& W) {
  QualityResult r;
  r.method = QualityMethod::Hull;
  if (!hasFullRank(W)) {
    r.status = FcStatus::RankDeficient;
    return r;
  }
  const detail::HullEpsilon h = detail::qhullEpsilon(W);
  r.facets = h.facets;
  if (!h.ok) {  // qhull refused (precision): treat as degenerate, never crash
    r.status = FcStatus::RankDeficient;
    return r;
  }
  if (h.min_distance > kEpsilonFloor * scaleOf(W)) {
    r.status = FcStatus::ForceClosure;
    r.epsilon = h.min_distance;
  } else {
    r.status = FcStatus::NotForceClosure;
  }
  return r;
}

namespace detail {
QualityResult epsilonHullFacets(const WrenchSet& W, std::vector<HullFacet>& facets, bool qhull, bool* used_qhull) {
  QualityResult r;
  r.method = QualityMethod::Hull;
  if (used_qhull) *used_qhull = false;
  if (!hasFullRank(W)) {
    facets.clear();
    r.status = FcStatus::RankDeficient;
    return r;
  }
  if (qhull || !hull6(W, facets)) {
    facets = qhullFacets(W);
    if (used_qhull) *used_qhull = true;
  }
  r.facets = static_cast<int>(facets.size());
  if (facets.empty()) {  // qhull refused (precision): degenerate, as in epsilonHull()
    r.status = FcStatus::RankDeficient;
    return r;
  }
  double best = std::numeric_limits<double>::infinity();
  for (const auto& f : facets) best = std::min(best, f.distance);
  if (best > kEpsilonFloor * scaleOf(W)) {
    r.status = FcStatus::ForceClosure;
    r.epsilon = best;
  } else {
    r.status = FcStatus::NotForceClosure;
  }
  return r;
}
}  // namespace detail

// ---- Reference: brute-force facet enumeration ----------------------------------------------------

namespace {
/// Unit normal of the hyperplane through 6 points and a conditioning measure (|n| before
/// normalisation over the product of the edge lengths, 0 for affinely dependent points).
double hyperplane(const std::array<const Vec6*, 6>& p, Vec6& n) {
  Eigen::Matrix<double, 6, 5> D;
  double lengths = 1.0;
  for (int j = 0; j < 5; ++j) {
    D.col(j) = *p[j + 1] - *p[0];
    lengths *= std::max(D.col(j).norm(), 1e-300);
  }
  for (int k = 0; k < 6; ++k) {
    Eigen::Matrix<double, 5, 5> M;
    for (int r = 0, rr = 0; r < 6; ++r) {
      if (r == k) continue;
      M.row(rr++) = D.row(r);
    }
    n[k] = ((k % 2) ? -1.0 : 1.0) * M.determinant();
  }
  const double len = n.norm();
  if (!(len > 0.0)) return 0.0;
  n /= len;
  return len / lengths;
}
}  // namespace

QualityResult epsilonBruteForce(const WrenchSet& W) {
  if (W.cols() > 24) throw InputError("brute-force epsilon: at most 24 wrenches (got " + std::to_string(W.cols()) + ")");
  QualityResult r;
  r.method = QualityMethod::Hull;
  if (!hasFullRank(W)) {
    r.status = FcStatus::RankDeficient;
    return r;
  }
  const int n = static_cast<int>(W.cols());
  std::vector<Vec6> pts(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) pts[i] = W.col(i);
  const double scale = scaleOf(W), tol = 1e-11 * scale;
  double best = std::numeric_limits<double>::infinity();
  std::array<int, 6> idx{0, 1, 2, 3, 4, 5};
  int facets = 0;
  while (true) {
    std::array<const Vec6*, 6> p{};
    for (int k = 0; k < 6; ++k) p[k] = &pts[idx[k]];
    Vec6 nrm;
    if (hyperplane(p, nrm) > 1e-12) {
      const double b = nrm.dot(*p[0]);
      double hi = -1e300, lo = 1e300;
      for (const auto& q : pts) {
        hi = std::max(hi, nrm.dot(q) - b);
        lo = std::min(lo, nrm.dot(q) - b);
      }
      if (hi <= tol) {
        best = std::min(best, b);
        ++facets;
      } else if (lo >= -tol) {
        best = std::min(best, -b);
        ++facets;
      }
    }
    int k = 5;
    while (k >= 0 && idx[k] == n - 6 + k) --k;
    if (k < 0) break;
    ++idx[k];
    for (int j = k + 1; j < 6; ++j) idx[j] = idx[j - 1] + 1;
  }
  r.facets = facets;
  if (best > kEpsilonFloor * scale && std::isfinite(best)) {
    r.status = FcStatus::ForceClosure;
    r.epsilon = best;
  } else {
    r.status = FcStatus::NotForceClosure;
  }
  return r;
}

// ---- Fast: expanding polytope --------------------------------------------------------------------

namespace {

/// Unit normal of the hyperplane through 6 points by Gaussian elimination (partial pivoting,
/// complete pivoting for a column that is nearly empty) on the 5 x 6 matrix of edge vectors (the brute-force oracle uses cofactors instead, so the two
/// paths share no arithmetic). Returns |last pivot| / |first pivot| (0 when dependent).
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
      if (r[static_cast<std::size_t>(b)] < r[static_cast<std::size_t>(a)]) std::swap(r[static_cast<std::size_t>(a)], r[static_cast<std::size_t>(b)]);
    };
    cx(0, 1); cx(3, 4); cx(2, 4); cx(2, 3); cx(0, 3); cx(0, 2); cx(1, 4); cx(1, 3); cx(1, 2);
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

QualityResult epsilon(const WrenchSet& W, QualityMethod method) {
  // Bounded work: qhull's 6-D hull grows steeply with the wrench count (256 contacts x 8 edges:
  // 1 s; 256 x 16: past a minute), so the count is refused before the hull is started.
  if (W.cols() > kMaxQualityWrenches) {
    throw InputError(
        "epsilon: " + std::to_string(W.cols()) + " primitive wrenches (contacts x cone edges) exceed the limit of " +
        std::to_string(kMaxQualityWrenches) + " (e.g. 256 contacts at 8 edges): use fewer contacts or edges");
  }
  return method == QualityMethod::Hull ? epsilonHull(W) : epsilonFast(W);
}

QualityResult epsilonLinf(const WrenchSet& W, int edges, QualityMethod method) {
  if (edges < 1 || W.cols() % edges != 0) throw InputError("epsilon_Linf: wrench count is not a multiple of the edges");
  const auto contacts = static_cast<int>(W.cols() / edges);
  // Each contact contributes conv({0} U its primitive wrenches): a normal force in [0, 1] per
  // contact (Ferrari & Canny's L-infinity metric). Vertices of the Minkowski sum are among the
  // sums of one choice (an edge or zero) per contact.
  const int choices = edges + 1;
  const double count = std::pow(static_cast<double>(choices), contacts);
  if (count > 200000.0) {
    throw InputError("epsilon_Linf: " + std::to_string(choices) + "^" + std::to_string(contacts) +
                     " Minkowski-sum points exceed the limit of 200000 (use fewer edges or contacts)");
  }
  const auto total = static_cast<Eigen::Index>(count);
  WrenchSet S(6, total);
  std::vector<int> idx(static_cast<std::size_t>(contacts), 0);
  for (Eigen::Index i = 0; i < total; ++i) {
    Vec6 sum = Vec6::Zero();
    for (int c = 0; c < contacts; ++c) {
      const int k = idx[static_cast<std::size_t>(c)];
      if (k < edges) sum += W.col(c * edges + k);
    }
    S.col(i) = sum;
    for (int c = 0; c < contacts; ++c) {
      if (++idx[static_cast<std::size_t>(c)] < choices) break;
      idx[static_cast<std::size_t>(c)] = 0;
    }
  }
  return epsilon(S, method);
}

}  // namespace graspmap::grasp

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
#include <vector>

#include "graspmap/core/error.hpp"
#include "hull6.hpp"
#include "qhull_epsilon.hpp"
#include "quality_detail.hpp"

namespace graspmap::grasp {

using detail::kEpsilonFloor;
using detail::scaleOf;
using Vec6 = detail::Vec6;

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
#pragma once
/// Force closure and the Ferrari-Canny quality epsilon of a set of primitive wrenches.
///
/// C. Ferrari and J. Canny, "Planning optimal grasps", Proc. IEEE ICRA 1992, pp. 2290-2295: the
/// quality of a grasp is the radius of the largest wrench-space ball centred at the origin inside the
/// set of wrenches the contacts can resist with bounded contact forces. With the sum of the normal
/// forces bounded by 1 that set is conv(W) of the primitive wrenches (their "L1" metric, epsilonFast,
/// epsilonHull, epsilonBruteForce); with each normal force bounded by 1 it is the Minkowski sum of the
/// contacts' conv({0} U W_i) (their "L-infinity" metric, epsilonLinf).
///
/// epsilon_L1 = radius of the largest origin-centred ball inside conv(W) (DESIGN.md section 2);
/// 0 and "not force closure" when the origin is not strictly inside. Rank-deficient and
/// degenerate sets are "not force closure" - a result, never an exception or stderr output.
/// docs/grasp-analysis.md has the table formula -> function -> test. The searches' own tests (bounds,
/// separations, epsilon against a threshold) are in graspmap/grasp/quality_search.hpp.

#include <limits>
#include <string>

#include "graspmap/grasp/wrench.hpp"

namespace graspmap::grasp {

enum class QualityMethod {
  Fast,  ///< expanding polytope on support queries (explores only facets near the origin)
  Hull,  ///< full convex hull with qhull (libqhull_r, reentrant), the reference
};
[[nodiscard]] const char* toString(QualityMethod m);
/// "fast" or "hull"; throws InputError otherwise.
[[nodiscard]] QualityMethod parseQualityMethod(const std::string& s);

enum class FcStatus {
  ForceClosure,
  NotForceClosure,  ///< origin outside or on the boundary of the hull
  RankDeficient,    ///< the wrenches span fewer than 6 dimensions
};
[[nodiscard]] const char* toString(FcStatus s);

struct QualityResult {
  FcStatus status = FcStatus::NotForceClosure;
  double epsilon = 0.0;
  QualityMethod method = QualityMethod::Fast;
  int iterations = 0;     ///< fast method: support points added
  int facets = 0;         ///< facets of the final polytope (hull: of the full hull)
  bool fell_back = false; ///< fast method met a degenerate configuration and used the hull
  /// epsilonFastAbove() only: stopped early because epsilon <= the threshold is certain;
  /// `epsilon` then holds the upper bound found (<= threshold), `status` is not decided.
  bool below_threshold = false;
  /// Fast method: a unit direction d with h(d) = max_i d.w_i equal to the reported epsilon (the
  /// normal of the nearest facet when converged, the bounding direction when below_threshold);
  /// zero otherwise. Any unit d bounds epsilon <= h(d), so searches reuse it to prune.
  Eigen::Matrix<double, 6, 1> direction = Eigen::Matrix<double, 6, 1>::Zero();
  [[nodiscard]] bool forceClosure() const { return status == FcStatus::ForceClosure; }
};

/// Numerical rank test: at least 7 wrenches and smallest singular value above 1e-7 times the largest.
[[nodiscard]] bool hasFullRank(const WrenchSet& W);

/// Exact force-closure pre-test without a hull: FC iff rank 6 and -sum(w_i) is in the cone of
/// W (then W lambda = 0 for some lambda > 0), decided by a non-negative least-squares solve
/// (Lawson-Hanson active set). When it is not force closure and `bounding` is given, it receives
/// a unit direction d with h(d) = max_i d.w_i at (or, after round-off, near) zero: the residual of
/// the least-squares solve (its KKT conditions give W^T r <= 0) or, for a rank-deficient W, the
/// direction W has no extent along. Searches reuse it to prune (any unit d bounds epsilon <= h(d)).
[[nodiscard]] FcStatus forceClosure(const WrenchSet& W, Eigen::Matrix<double, 6, 1>* bounding = nullptr);

/// epsilon_L1 by the full qhull hull ("Qt", errors to a private stream).
[[nodiscard]] QualityResult epsilonHull(const WrenchSet& W);
/// epsilon_L1 by expanding polytope: keeps a polytope P inside conv(W); the facet of P nearest the
/// origin (normal d, distance delta) is final when the support max_i d.w_i exceeds delta by at
/// most 1e-12 (then delta <= epsilon <= h(d)); else the support point is inserted.
[[nodiscard]] QualityResult epsilonFast(const WrenchSet& W);

/// Reference by enumeration of all 6-subsets (small sets only: throws beyond 24 points).
[[nodiscard]] QualityResult epsilonBruteForce(const WrenchSet& W);

/// Most primitive wrenches epsilon() accepts (InputError above it).
inline constexpr long kMaxQualityWrenches = 2048;

/// Ferrari & Canny's epsilon_L1 of W by `method` (InputError beyond kMaxQualityWrenches columns).
[[nodiscard]] QualityResult epsilon(const WrenchSet& W, QualityMethod method);

/// epsilon_Linf (Ferrari & Canny 1992's L-infinity metric): the same ball in the Minkowski sum over contacts of conv({0} U the contact's
/// primitive wrenches) (each normal force bounded by 1 instead of their sum). `edges` columns per
/// contact; (edges + 1)^contacts candidate points, at most 200000.
[[nodiscard]] QualityResult epsilonLinf(const WrenchSet& W, int edges, QualityMethod method);

}  // namespace graspmap::grasp

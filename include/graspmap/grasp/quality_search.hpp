#pragma once
/// The quality tests of the grasp searches (the prototype search, the enumeration, the memo):
/// epsilon by expanding polytope against a threshold, cheap upper bounds and certain separations
/// of the origin. Callers who want a grasp's quality use graspmap/grasp/quality.hpp (epsilon,
/// forceClosure); these are the search's internals, kept public for its modules and tests.

#include <Eigen/Core>
#include <limits>

#include "graspmap/grasp/quality.hpp"

namespace graspmap::grasp {

/// epsilonFast when the caller already knows that W has full rank (e.g. after forceClosure()).
[[nodiscard]] QualityResult epsilonFastFullRank(const WrenchSet& W);
/// The same, stopping as soon as an upper bound min_d h(d) <= `threshold` is found (h the support
/// function of conv(W) along unit directions d the expansion visits): for searches that only
/// need to know whether epsilon exceeds the best so far. When it does not stop early the result
/// equals epsilonFastFullRank(W).
[[nodiscard]] QualityResult epsilonFastAbove(const WrenchSet& W, double threshold);

/// Thresholds t with lo <= t < hi (empty by default).
struct ThresholdRange {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  [[nodiscard]] bool contains(double t) const { return lo <= t && t < hi; }
};
/// The same, and `same` receives the thresholds t for which epsilonFastAbove(W, t) returns this
/// very result, bit for bit (the expansion's steps do not depend on the threshold, only its stop
/// does): [-inf, the last upper bound) when it ran to the end, [the bound found, the bound before
/// it) when it stopped early, empty when it fell back to the hull. Memos use it (QualityMemo).
[[nodiscard]] QualityResult epsilonFastAbove(const WrenchSet& W, double threshold, ThresholdRange* same);

/// Cheap upper bound of epsilon_L1 (no rank test, no hull): the smallest support value
/// max_i d.w_i over fixed unit directions d (the 12 signed coordinate axes, minus the centroid of
/// W, minus the centroids of its force and of its torque parts). When it is <= 0 the origin is
/// not interior: W is certainly not force closure. Otherwise epsilon <= the bound (if W is
/// force closure at all).
[[nodiscard]] double epsilonUpperBound(const WrenchSet& W);

/// Certain "not force closure" in a few cheap steps: runs up to `iterations` Frank-Wolfe steps
/// towards the point of conv(W) nearest the origin and returns true as soon as an iterate z has
/// z.w_i > 0 for every i (then -z separates the origin from conv(W)). false means "not decided"
/// (use forceClosure()). When true and `separating` is given, it receives the unit direction
/// -z / |z| (max_i d.w_i < 0).
[[nodiscard]] bool separatedFromOrigin(const WrenchSet& W, int iterations = 32,
                                       Eigen::Matrix<double, 6, 1>* separating = nullptr);

/// The same test against a threshold: true as soon as an iterate z gives h(-z / |z|) =
/// max_i (-z / |z|).w_i < threshold, so that epsilon < threshold is certain (any unit d bounds
/// epsilon <= h(d)); `direction` then receives that unit direction. For searches that only need
/// to know whether epsilon can exceed the best so far; threshold 0 is separatedFromOrigin().
[[nodiscard]] bool supportBelow(const WrenchSet& W, double threshold, int iterations = 32,
                                Eigen::Matrix<double, 6, 1>* direction = nullptr);

}  // namespace graspmap::grasp

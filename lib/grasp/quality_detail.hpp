#pragma once
/// What lib/grasp/quality.cpp and quality_search.cpp share (private to lib/grasp).

#include <Eigen/Core>
#include <algorithm>

#include "graspmap/grasp/wrench.hpp"

namespace graspmap::grasp::detail {

/// Balls smaller than this (relative to the largest wrench norm) count as "origin on the
/// boundary": not force closure. Documented in docs/grasp-analysis.md.
inline constexpr double kEpsilonFloor = 1e-10;
using Vec6 = Eigen::Matrix<double, 6, 1>;

/// The largest wrench norm of W (0 for an empty set).
inline double scaleOf(const WrenchSet& W) {
  double s = 0.0;
  for (Eigen::Index i = 0; i < W.cols(); ++i) s = std::max(s, W.col(i).norm());
  return s;
}

}  // namespace graspmap::grasp::detail

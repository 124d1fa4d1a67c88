#pragma once
// Private: the qhull reference path (libqhull_r, one qhT per call, so thread-safe).
#include <vector>

#include "graspmap/grasp/quality.hpp"
#include "graspmap/grasp/wrench.hpp"

namespace graspmap::grasp::detail {

struct HullEpsilon {
  bool ok = false;              ///< qhull built the hull
  double min_distance = 0.0;    ///< min over facets of -offset (signed distance of the origin)
  int facets = 0;
};

/// Convex hull of the columns with options "Qt"; qhull's messages go to a private stream.
[[nodiscard]] HullEpsilon qhullEpsilon(const WrenchSet& W);

struct HullFacet {
  Eigen::Matrix<double, 6, 1> normal;  ///< outward unit normal
  double distance = 0.0;               ///< signed distance of the plane from the origin (-offset)
  std::vector<int> vertices;           ///< column indices of W
};

/// The full hull (facets with their vertices); empty when qhull fails.
[[nodiscard]] std::vector<HullFacet> qhullFacets(const WrenchSet& W);

/// epsilonHull() and the hull's facets from one hull (for the ICR, which needs both): the own
/// beneath-beyond hull (hull6.hpp), qhull "Qt" where it gives up or when `qhull` is set (the
/// reference). `used_qhull` (optional) tells which one answered.
[[nodiscard]] QualityResult epsilonHullFacets(const WrenchSet& W, std::vector<HullFacet>& facets, bool qhull = false,
                                              bool* used_qhull = nullptr);

}  // namespace graspmap::grasp::detail

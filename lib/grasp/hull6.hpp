#pragma once
// Private to lib/grasp: the convex hull of a grasp's primitive wrenches in R^6, for the ICR's search
// zones (docs/grasp-analysis.md, "The ICR's hull").
#include <vector>

#include "graspmap/grasp/wrench.hpp"
#include "qhull_epsilon.hpp"

namespace graspmap::grasp::detail {

struct Hull6Stats {
  int facets = 0;                 ///< simplicial facets of the result
  int points_added = 0;           ///< points that were beyond some facet when inserted
  const char* failure = nullptr;  ///< why the construction gave up (then the caller uses qhull)
};

/// Beneath-beyond convex hull of the columns of W (6 x n, n <= a few dozen): simplicial facets
/// with outward unit normals, their signed distance from the origin and their vertices (column
/// indices), as qhull "Qt" reports them. A point within `tolerance` of a facet's plane counts as
/// beneath it (coplanar points are not vertices, as in qhull). The result is verified before it is
/// returned: every facet has 6 neighbours across its ridges, and every column lies beneath every
/// facet plane (within the tolerance). Returns false — and says why in stats — for a hull of lower
/// dimension or a numerically inconsistent construction; the caller then falls back to qhull.
[[nodiscard]] bool hull6(const WrenchSet& W, std::vector<HullFacet>& facets, Hull6Stats* stats = nullptr);

}  // namespace graspmap::grasp::detail

// libqhull_r is included here only.
#include "qhull_epsilon.hpp"

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

#include <cstdio>
#include <limits>
#include <vector>

namespace graspmap::grasp::detail {

namespace {
/// A per-thread sink for qhull's output and error streams: nothing reaches the user's stderr.
std::FILE* sink() {
  thread_local std::FILE* f = std::fopen("/dev/null", "w");
  return f;
}
}  // namespace

namespace {
/// Runs qhull on the columns of W and calls visit(qh) on success; frees everything after.
template <typename Visit>
bool withHull(const WrenchSet& W, Visit&& visit) {
  std::vector<coordT> pts(static_cast<std::size_t>(W.size()));
  for (Eigen::Index i = 0; i < W.cols(); ++i)
    for (int k = 0; k < 6; ++k) pts[static_cast<std::size_t>(i * 6 + k)] = W(k, i);
  qhT qh_qh;
  qhT* qh = &qh_qh;
  std::FILE* err = sink();
  qh_zero(qh, err);
  char options[] = "qhull Qt";
  const int exitcode = qh_new_qhull(qh, 6, static_cast<int>(W.cols()), pts.data(), False, options, err, err);
  if (exitcode == 0) visit(qh);
  qh_freeqhull(qh, !qh_ALL);
  int curlong = 0, totlong = 0;
  qh_memfreeshort(qh, &curlong, &totlong);
  return exitcode == 0;
}
}  // namespace

HullEpsilon qhullEpsilon(const WrenchSet& W) {
  HullEpsilon out;
  out.ok = withHull(W, [&](qhT* qh) {
    double best = std::numeric_limits<double>::infinity();
    facetT* facet;
    FORALLfacets {
      best = std::min(best, -facet->offset);
      ++out.facets;
    }
    out.min_distance = best;
  });
  return out;
}

std::vector<HullFacet> qhullFacets(const WrenchSet& W) {
  std::vector<HullFacet> out;
  withHull(W, [&](qhT* qh) {
    facetT* facet;
    FORALLfacets {
      HullFacet f;
      for (int k = 0; k < 6; ++k) f.normal[k] = facet->normal[k];
      f.distance = -facet->offset;
      vertexT* vertex;
      vertexT** vertexp;
      FOREACHvertex_(facet->vertices) { f.vertices.push_back(qh_pointid(qh, vertex->point)); }
      out.push_back(std::move(f));
    }
  });
  return out;
}

}  // namespace graspmap::grasp::detail

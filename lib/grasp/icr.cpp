#include "graspmap/grasp/icr.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>

#include "graspmap/core/error.hpp"
#include "graspmap/core/format.hpp"
#include "graspmap/grasp/quality.hpp"
#include "qhull_epsilon.hpp"

namespace graspmap::grasp {

void IcrOptions::validate() const {
  if (!(quality_fraction > 0.0 && quality_fraction <= 1.0)) {
    throw InputError("quality_fraction = " + numberText(quality_fraction) + ": must be in (0, 1]");
  }
  contact.validate();
}

WrenchSet sampleWrenches(const IcrProblem& P, const std::vector<std::uint32_t>& contacts, const ContactModel& model) {
  WrenchSet W(6, static_cast<Eigen::Index>(contacts.size()) * model.edges);
  for (std::size_t i = 0; i < contacts.size(); ++i) {
    const Contact c{P.samples->points[contacts[i]], P.samples->normals[contacts[i]]};
    contactWrenches(c, model, P.center, 1.0 / P.torque_scale, W, static_cast<Eigen::Index>(i) * model.edges);
  }
  return W;
}

namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;

/// One finger's search zones (Roa & Suarez 2009): for each hull vertex among the finger's prototype
/// wrenches, the planes of the hull facets at that vertex, shifted to the floor rho; a sample's
/// wrench lies in the zone when it is at least `floor` along every plane's normal.
struct FingerZones {
  std::vector<Vec6> normals;  ///< the distinct planes the zones use
  std::vector<int> rows;      ///< zone z uses normals[rows[first[z] .. first[z + 1])]
  std::vector<int> first{0};
  std::vector<Vec6> vertex;   ///< zone z's vertex (a prototype wrench)
  std::vector<double> core2;  ///< squared radius of a ball around the vertex inside the zone
  double floor = 0.0;
};

/// Zones of every finger from the prototype's hull. Coplanar simplices (one triangulated facet of
/// the hull) are one plane (normals and distances equal to 1e-12). A zone's core ball: its vertex v
/// lies on each plane (n.v = d), so any w with |w - v| <= min_n (d - floor) satisfies every plane.
std::vector<FingerZones> searchZones(const WrenchSet& W0, const std::vector<detail::HullFacet>& facets, int m,
                                     std::size_t fingers, double floor) {
  const std::size_t F = facets.size();
  std::vector<int> order(F), plane_of(F);
  for (std::size_t f = 0; f < F; ++f) order[f] = plane_of[f] = static_cast<int>(f);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    const double x = facets[static_cast<std::size_t>(a)].normal[0], y = facets[static_cast<std::size_t>(b)].normal[0];
    return x < y || (x == y && a < b);
  });
  for (std::size_t a = 0; a < F; ++a) {  // sorted by the first coordinate: equal planes are near in order
    const auto fa = static_cast<std::size_t>(order[a]);
    if (plane_of[fa] != static_cast<int>(fa)) continue;
    for (std::size_t b = a + 1; b < F; ++b) {
      const auto fb = static_cast<std::size_t>(order[b]);
      if (facets[fb].normal[0] - facets[fa].normal[0] > 1e-12) break;
      if (plane_of[fb] == static_cast<int>(fb) &&
          (facets[fb].normal - facets[fa].normal).cwiseAbs().maxCoeff() <= 1e-12 &&
          std::abs(facets[fb].distance - facets[fa].distance) <= 1e-12)
        plane_of[fb] = static_cast<int>(fa);
    }
  }
  std::vector<std::vector<int>> facets_at(static_cast<std::size_t>(W0.cols()));
  for (std::size_t f = 0; f < F; ++f)
    for (const int v : facets[f].vertices) facets_at[static_cast<std::size_t>(v)].push_back(plane_of[f]);
  std::vector<FingerZones> out(fingers);
  std::vector<int> row_of(F, -1), in_zone(F, -1);
  int zone_id = 0;
  for (std::size_t i = 0; i < fingers; ++i) {
    FingerZones& Z = out[i];
    Z.floor = floor;
    std::fill(row_of.begin(), row_of.end(), -1);
    for (Eigen::Index v = static_cast<Eigen::Index>(i) * m; v < static_cast<Eigen::Index>(i + 1) * m; ++v) {
      const auto& planes = facets_at[static_cast<std::size_t>(v)];
      if (planes.empty()) continue;  // not a hull vertex: no zone to cover
      double core = std::numeric_limits<double>::infinity();
      for (const int f : planes) {
        if (in_zone[static_cast<std::size_t>(f)] == zone_id) continue;
        in_zone[static_cast<std::size_t>(f)] = zone_id;
        if (row_of[static_cast<std::size_t>(f)] < 0) {
          row_of[static_cast<std::size_t>(f)] = static_cast<int>(Z.normals.size());
          Z.normals.push_back(facets[static_cast<std::size_t>(f)].normal);
        }
        Z.rows.push_back(row_of[static_cast<std::size_t>(f)]);
        core = std::min(core, facets[static_cast<std::size_t>(f)].normal.dot(W0.col(v)) - floor);
      }
      Z.first.push_back(static_cast<int>(Z.rows.size()));
      Z.vertex.push_back(W0.col(v));
      // Shrunk by 1e-12 so that rounding in the distance cannot admit a wrench the planes refuse.
      const double radius = std::max(0.0, core - 1e-12);
      Z.core2.push_back(radius * radius);
      ++zone_id;
    }
  }
  return out;
}

}  // namespace

IcrResult computeIcr(const IcrProblem& P, const std::vector<std::uint32_t>& prototype, const IcrOptions& opt,
                     const std::vector<std::vector<char>>* allowed,
                     const std::function<bool(std::size_t, std::uint32_t)>* take) {
  opt.validate();
  if (P.samples == nullptr || P.graph == nullptr || P.graph->size() != P.samples->size()) {
    throw InputError("ICR: samples and neighbour graph are required and must match");
  }
  const std::size_t fingers = prototype.size();
  const int m = opt.contact.edges;
  IcrResult r;
  r.regions.assign(fingers, {});
  r.areas.assign(fingers, 0.0);
  for (std::size_t i = 0; i < fingers; ++i) {
    if (prototype[i] >= P.samples->size()) throw InputError("ICR: prototype sample index out of range");
    if (allowed && !(*allowed)[i][prototype[i]]) {
      r.failure = "prototype contact of finger " + std::to_string(i) + " is not reachable";
      return r;
    }
  }
  const WrenchSet W0 = sampleWrenches(P, prototype, opt.contact);
  thread_local std::vector<detail::HullFacet> facets;  // kept per thread: its vectors are reused
  const QualityResult q0 =
      detail::epsilonHullFacets(W0, facets, opt.qhull_reference, &r.used_qhull);  // one hull for both
  if (!q0.forceClosure()) {
    r.failure = std::string("prototype grasp is not force closure (") + toString(q0.status) + ")";
    return r;
  }
  r.epsilon_prototype = q0.epsilon;
  r.hull_facets = q0.facets;
  r.rho = opt.quality_fraction * q0.epsilon;

  const double slack = 1e-12;  // the prototype's own wrenches sit exactly on their planes
  const std::vector<FingerZones> zones = searchZones(W0, facets, m, fingers, r.rho - slack);

  // A sample covers a zone when one of its wrenches w has n.w >= rho - slack on every plane n of
  // the zone: at once when w lies in the zone's core ball, else plane by plane, stopping at the
  // first plane that fails (most samples the search asks about fail within a few planes).
  WrenchSet ws(6, m);
  auto accepts = [&](std::size_t finger, std::uint32_t s) {
    const Contact c{P.samples->points[s], P.samples->normals[s]};
    contactWrenches(c, opt.contact, P.center, 1.0 / P.torque_scale, ws, 0);
    const FingerZones& Z = zones[finger];
    for (std::size_t z = 0; z + 1 < Z.first.size(); ++z) {
      bool covered = false;
      for (int k = 0; k < m && !covered; ++k) covered = (ws.col(k) - Z.vertex[z]).squaredNorm() <= Z.core2[z];
      for (int k = 0; k < m && !covered; ++k) {
        covered = true;
        for (int t = Z.first[z]; t < Z.first[z + 1] && covered; ++t)
          covered = Z.normals[static_cast<std::size_t>(Z.rows[static_cast<std::size_t>(t)])].dot(ws.col(k)) >= Z.floor;
      }
      if (!covered) return false;
    }
    return true;
  };

  // Samples seen by this finger's search carry its stamp (kept per thread: a region is small
  // beside a dense surface, so neither a per-call array nor its clearing is paid per region).
  const std::size_t n = P.samples->size();
  thread_local std::vector<std::uint32_t> seen;
  thread_local std::uint32_t stamp = 0;
  if (seen.size() < n) {
    seen.assign(n, 0);
    stamp = 0;
  }
  for (std::size_t i = 0; i < fingers; ++i) {
    if (++stamp == 0) {  // wrapped: no sample holds a current stamp
      std::fill(seen.begin(), seen.end(), 0);
      stamp = 1;
    }
    std::deque<std::uint32_t> queue{prototype[i]};
    seen[prototype[i]] = stamp;
    while (!queue.empty()) {
      const std::uint32_t s = queue.front();
      queue.pop_front();
      r.regions[i].push_back(s);
      for (auto k = P.graph->offsets[s]; k < P.graph->offsets[s + 1]; ++k) {
        const std::uint32_t t = P.graph->ids[k];
        if (seen[t] == stamp) continue;
        seen[t] = stamp;
        const bool ok = (!allowed || (*allowed)[i][t]) && accepts(i, t) && (!take || (*take)(i, t));
        if (ok) queue.push_back(t);
      }
    }
    std::sort(r.regions[i].begin(), r.regions[i].end());
    for (auto s : r.regions[i]) r.areas[i] += P.samples->areas[s];
  }
  r.ok = true;
  return r;
}

}  // namespace graspmap::grasp

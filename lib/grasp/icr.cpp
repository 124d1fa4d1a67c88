#include "graspmap/grasp/icr.hpp"

#include <algorithm>
#include <cmath>
#include <deque>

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
/// One primitive search zone: rows are outward facet normals; x is inside when N x >= rho.
using Zone = Eigen::Matrix<double, Eigen::Dynamic, 6>;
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
  std::vector<detail::HullFacet> facets;
  const QualityResult q0 = detail::epsilonHullFacets(W0, facets);  // one qhull run for both
  if (!q0.forceClosure()) {
    r.failure = std::string("prototype grasp is not force closure (") + toString(q0.status) + ")";
    return r;
  }
  r.epsilon_prototype = q0.epsilon;
  r.rho = opt.quality_fraction * q0.epsilon;

  // Search zones of the hull vertices, grouped by finger.
  std::vector<std::vector<int>> facets_at(static_cast<std::size_t>(W0.cols()));
  for (std::size_t f = 0; f < facets.size(); ++f)
    for (int v : facets[f].vertices) facets_at[static_cast<std::size_t>(v)].push_back(static_cast<int>(f));
  std::vector<std::vector<Zone>> zones(fingers);
  for (Eigen::Index v = 0; v < W0.cols(); ++v) {
    const auto& fs = facets_at[static_cast<std::size_t>(v)];
    if (fs.empty()) continue;  // not a hull vertex: no zone to cover
    Zone Z(static_cast<Eigen::Index>(fs.size()), 6);
    for (std::size_t k = 0; k < fs.size(); ++k) Z.row(static_cast<Eigen::Index>(k)) = facets[fs[k]].normal.transpose();
    zones[static_cast<std::size_t>(v / m)].push_back(std::move(Z));
  }

  WrenchSet ws(6, m);
  const double slack = 1e-12;  // the prototype's own wrenches sit exactly on their planes
  auto accepts = [&](std::size_t finger, std::uint32_t s) {
    const Contact c{P.samples->points[s], P.samples->normals[s]};
    contactWrenches(c, opt.contact, P.center, 1.0 / P.torque_scale, ws, 0);
    for (const Zone& Z : zones[finger]) {
      const Eigen::MatrixXd proj = Z * ws;  // rows: facets, cols: the sample's wrenches
      bool covered = false;
      for (int k = 0; k < m && !covered; ++k) covered = proj.col(k).minCoeff() >= r.rho - slack;
      if (!covered) return false;
    }
    return true;
  };

  const std::size_t n = P.samples->size();
  for (std::size_t i = 0; i < fingers; ++i) {
    std::vector<char> state(n, 0);  // 0 unseen, 1 accepted, 2 rejected
    std::deque<std::uint32_t> queue{prototype[i]};
    state[prototype[i]] = 1;
    while (!queue.empty()) {
      const std::uint32_t s = queue.front();
      queue.pop_front();
      r.regions[i].push_back(s);
      for (auto k = P.graph->offsets[s]; k < P.graph->offsets[s + 1]; ++k) {
        const std::uint32_t t = P.graph->ids[k];
        if (state[t]) continue;
        const bool ok = (!allowed || (*allowed)[i][t]) && accepts(i, t) && (!take || (*take)(i, t));
        state[t] = ok ? 1 : 2;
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

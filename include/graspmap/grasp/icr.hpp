#pragma once
/// Independent contact regions (Roa & Suarez, T-RO 2009) and their reachable restriction
/// (Roa et al., ICRA 2011), on an object's surface samples. DESIGN.md section 3 step 3.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "graspmap/grasp/wrench.hpp"
#include "graspmap/object/neighbours.hpp"
#include "graspmap/object/sampling.hpp"

namespace graspmap::grasp {

/// What the regions are computed on (all shared read-only).
struct IcrProblem {
  const object::SurfaceSamples* samples = nullptr;
  const object::NeighbourGraph* graph = nullptr;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< p_cm
  double torque_scale = 1.0;                         ///< L
};

struct IcrOptions {
  double quality_fraction = 0.5;  ///< q: guaranteed fraction of the prototype's quality, rho = q eps0
  ContactModel contact;
  /// The search zones from qhull's hull (the reference) instead of the own beneath-beyond hull
  /// (docs/grasp-analysis.md); the regions are the same (tested).
  bool qhull_reference = false;
  void validate() const;  ///< q in (0, 1]
};

struct IcrResult {
  bool ok = false;          ///< false when the prototype is not force closure (then regions are empty)
  std::string failure;      ///< why, when !ok
  double epsilon_prototype = 0.0;
  double rho = 0.0;
  bool used_qhull = false;                          ///< the zones came from qhull (asked for, or the own hull gave up)
  int hull_facets = 0;                              ///< simplicial facets of the prototype's hull
  std::vector<std::vector<std::uint32_t>> regions;  ///< per finger: sample indices, ascending
  std::vector<double> areas;                        ///< per finger: sum of sample areas (m^2)
};

/// Regions grown breadth-first over the neighbour graph from the prototype's samples (one per
/// finger). A sample joins finger i's region when, for every hull vertex of finger i, one of its
/// primitive wrenches lies in that vertex's search zone (the intersection of the far sides of the
/// planes of the facets at the vertex, shifted to distance rho). Any grasp with one contact in
/// each region then has epsilon >= rho. `allowed` (optional, per finger) restricts the samples a
/// finger may use: the reachable ICR. `take` (optional) is asked last, only for samples that pass
/// every other test (map generation: can the finger take the sample without collision?).
[[nodiscard]] IcrResult computeIcr(const IcrProblem& problem, const std::vector<std::uint32_t>& prototype,
                                   const IcrOptions& options,
                                   const std::vector<std::vector<char>>* allowed = nullptr,
                                   const std::function<bool(std::size_t finger, std::uint32_t sample)>* take = nullptr);

/// Wrenches of sample indices (one per finger), in contact order.
[[nodiscard]] WrenchSet sampleWrenches(const IcrProblem& problem, const std::vector<std::uint32_t>& contacts,
                                       const ContactModel& model);

}  // namespace graspmap::grasp

// Grasp-analysis benchmarks: epsilon per grasp (fast vs qhull), the FC pre-test, one ICR on the mug.
// Run: build/bench/graspmap_bench --benchmark_filter=Grasp  (figures in docs/PERFORMANCE.md)
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>

#include "graspmap/core/random.hpp"
#include "graspmap/grasp/icr.hpp"
#include "graspmap/grasp/prototype.hpp"
#include "graspmap/grasp/quality.hpp"
#include "graspmap/io/object_io.hpp"
#include "graspmap/object/neighbours.hpp"

namespace {
using namespace graspmap;

/// 64 force-closure grasps with `contacts` contacts on an ellipsoid (0.05, 0.03, 0.04) m.
std::vector<grasp::WrenchSet> fcGrasps(int contacts) {
  SplitMix64 rng(static_cast<std::uint64_t>(contacts));
  std::vector<grasp::WrenchSet> out;
  const Eigen::Vector3d ax(0.05, 0.03, 0.04);
  while (out.size() < 64) {
    std::vector<grasp::Contact> cs;
    for (int c = 0; c < contacts; ++c) {
      Eigen::Vector3d d(rng.normal(), rng.normal(), rng.normal());
      d.normalize();
      cs.push_back({d.cwiseProduct(ax), d.cwiseQuotient(ax).normalized()});
    }
    grasp::WrenchSet W = grasp::primitiveWrenches(cs, {0.5, 8}, Eigen::Vector3d::Zero(), 0.05);
    if (grasp::forceClosure(W) == grasp::FcStatus::ForceClosure) out.push_back(std::move(W));
  }
  return out;
}

void BM_GraspEpsilonFast(benchmark::State& state) {
  const auto grasps = fcGrasps(static_cast<int>(state.range(0)));
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(grasp::epsilonFast(grasps[i++ % grasps.size()]));
}
BENCHMARK(BM_GraspEpsilonFast)->Arg(3)->Arg(4)->Unit(benchmark::kMicrosecond);

void BM_GraspEpsilonHull(benchmark::State& state) {
  const auto grasps = fcGrasps(static_cast<int>(state.range(0)));
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(grasp::epsilonHull(grasps[i++ % grasps.size()]));
}
BENCHMARK(BM_GraspEpsilonHull)->Arg(3)->Arg(4)->Unit(benchmark::kMicrosecond);

void BM_GraspForceClosurePretest(benchmark::State& state) {
  const auto grasps = fcGrasps(static_cast<int>(state.range(0)));
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(grasp::forceClosure(grasps[i++ % grasps.size()]));
}
BENCHMARK(BM_GraspForceClosurePretest)->Arg(3)->Arg(4)->Unit(benchmark::kMicrosecond);

/// The best three-finger prototype with every sample a candidate for every finger.
grasp::PrototypeResult prototypeOverEverySample(const grasp::IcrProblem& P) {
  std::vector<std::uint32_t> all(P.samples->size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<std::uint32_t>(i);
  return grasp::findPrototype(P, {all, all, all}, {});
}

void BM_GraspIcrMug3mm(benchmark::State& state) {
  const object::ObjectModel m = io::loadObject(std::string(GRASPMAP_SOURCE_DIR) + "/meshes/025_mug.ply", {});
  const object::NeighbourGraph g = object::buildNeighbourGraph(m.samples.points, object::defaultNeighbourRadius(m.samples.points));
  const grasp::IcrProblem P{&m.samples, &g, m.center_of_mass, m.torque_scale};
  const grasp::PrototypeResult proto = prototypeOverEverySample(P);
  if (!proto.found) {
    state.SkipWithError("no prototype grasp found on the mug");
    return;
  }
  std::size_t total = 0;
  for (auto _ : state) {
    const grasp::IcrResult r = grasp::computeIcr(P, proto.contacts, {0.5, {0.5, 8}});
    for (const auto& reg : r.regions) total += reg.size();
    benchmark::DoNotOptimize(r);
  }
  state.counters["samples"] = static_cast<double>(m.samples.size());
  state.counters["region_samples"] = static_cast<double>(total) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_GraspIcrMug3mm)->Unit(benchmark::kMillisecond);

/// The map generator's dense regions (issue 28): the prototype found on the mug's 4 mm samples (the
/// generator's), its regions grown on the 1 mm surface that contains them (object::densifySurface,
/// generate.icr_spacing = 0.001). Unrestricted (no hand): the wrench test and the growth alone.
void BM_GraspIcrMugDense1mm(benchmark::State& state) {
  object::ObjectOptions oo;
  oo.sampling.spacing = 0.004;
  const object::ObjectModel m = io::loadObject(std::string(GRASPMAP_SOURCE_DIR) + "/meshes/025_mug.ply", oo);
  const object::SurfaceSamples dense = object::densifySurface(*m.mesh, m.samples, {0.001, 1, 24});
  const object::NeighbourGraph g =
      object::buildNeighbourGraph(m.samples.points, object::defaultNeighbourRadius(m.samples.points));
  const object::NeighbourGraph gd =
      object::buildNeighbourGraph(dense.points, object::defaultNeighbourRadius(dense.points));
  const grasp::IcrProblem P{&m.samples, &g, m.center_of_mass, m.torque_scale};
  const grasp::IcrProblem D{&dense, &gd, m.center_of_mass, m.torque_scale};
  const grasp::PrototypeResult proto = prototypeOverEverySample(P);
  if (!proto.found) {
    state.SkipWithError("no prototype grasp found on the mug");
    return;
  }
  std::size_t total = 0;
  double area = 0.0;
  for (auto _ : state) {
    const grasp::IcrResult r = grasp::computeIcr(D, proto.contacts, {0.5, {0.5, 8}});
    total = 0;
    area = 0.0;
    for (std::size_t f = 0; f < r.regions.size(); ++f) {
      total += r.regions[f].size();
      area += r.areas[f];
    }
    benchmark::DoNotOptimize(r);
  }
  state.counters["dense_samples"] = static_cast<double>(dense.size());
  state.counters["region_samples"] = static_cast<double>(total);
  state.counters["region_mm2"] = area * 1e6;
}
BENCHMARK(BM_GraspIcrMugDense1mm)->Unit(benchmark::kMillisecond);

/// Issue 10's ICR case: the study cylinder (r 4 cm, h 12 cm) sampled at 2.5 mm, three contacts at
/// 120 degrees around its middle, mu 0.5, 8 edges, q 0.5. Arg 0: the own hull (default), 1: qhull.
void BM_GraspIcrCylinder120(benchmark::State& state) {
  object::ObjectOptions oo;
  oo.sampling.spacing = 0.0025;
  const object::ObjectModel m = io::loadObject(std::string(GRASPMAP_SOURCE_DIR) + "/meshes/cylinder_study.obj", oo);
  const object::NeighbourGraph g =
      object::buildNeighbourGraph(m.samples.points, object::defaultNeighbourRadius(m.samples.points));
  const grasp::IcrProblem P{&m.samples, &g, m.center_of_mass, m.torque_scale};
  std::vector<std::uint32_t> proto;
  for (int k = 0; k < 3; ++k) {
    const double a = 2.0 * std::numbers::pi * k / 3.0;
    const Eigen::Vector3d target(0.04 * std::cos(a), 0.04 * std::sin(a), 0.0);
    std::uint32_t best = 0;
    for (std::uint32_t i = 1; i < m.samples.size(); ++i)
      if ((m.samples.points[i] - target).norm() < (m.samples.points[best] - target).norm()) best = i;
    proto.push_back(best);
  }
  grasp::IcrOptions opt{0.5, {0.5, 8}};
  opt.qhull_reference = state.range(0) == 1;
  std::vector<std::size_t> sizes(3, 0);
  int facets = 0;
  for (auto _ : state) {
    const grasp::IcrResult r = grasp::computeIcr(P, proto, opt);
    if (!r.ok) {
      state.SkipWithError(r.failure.c_str());
      return;
    }
    for (std::size_t f = 0; f < 3; ++f) sizes[f] = r.regions[f].size();
    facets = r.hull_facets;
    benchmark::DoNotOptimize(r);
  }
  state.counters["samples"] = static_cast<double>(m.samples.size());
  for (std::size_t f = 0; f < 3; ++f) state.counters["region" + std::to_string(f)] = static_cast<double>(sizes[f]);
  state.counters["hull_facets"] = facets;
}
BENCHMARK(BM_GraspIcrCylinder120)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
}  // namespace

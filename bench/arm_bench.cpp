// The arm: forward kinematics, the Jacobian and IK of the Kinova Gen3 (docs/arm.md).
#include <benchmark/benchmark.h>

#include "graspmap/arm/arm.hpp"
#include "graspmap/arm/reach.hpp"
#include "graspmap/core/random.hpp"
#include "graspmap/io/urdf.hpp"

namespace {

const graspmap::arm::Arm& gen3() {
  static const graspmap::arm::Arm a =
      graspmap::io::loadArmUrdf(std::string(GRASPMAP_SOURCE_DIR) + "/config/arms/kinova_gen3.urdf");
  return a;
}

std::vector<Eigen::VectorXd> randomConfigurations(int n) {
  graspmap::SplitMix64 rng(11);
  const Eigen::VectorXd lo = gen3().lowerLimits(), hi = gen3().upperLimits();
  std::vector<Eigen::VectorXd> qs;
  for (int i = 0; i < n; ++i) {
    Eigen::VectorXd q(7);
    for (int k = 0; k < 7; ++k) q[k] = lo[k] + (hi[k] - lo[k]) * rng.uniform();
    qs.push_back(q);
  }
  return qs;
}

void BM_ArmForwardKinematicsGen3(benchmark::State& state) {
  const auto qs = randomConfigurations(256);
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(graspmap::arm::forwardKinematics(gen3(), qs[i++ % qs.size()]));
}
BENCHMARK(BM_ArmForwardKinematicsGen3);

void BM_ArmJacobianGen3(benchmark::State& state) {
  const auto qs = randomConfigurations(256);
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(graspmap::arm::jacobian(gen3(), qs[i++ % qs.size()]));
}
BENCHMARK(BM_ArmJacobianGen3);

/// IK of poses the arm reaches (FK of random configurations), from the default start.
void BM_ArmIkReachableGen3(benchmark::State& state) {
  const auto qs = randomConfigurations(64);
  std::vector<Eigen::Isometry3d> targets;
  for (const auto& q : qs) targets.push_back(graspmap::arm::forwardKinematics(gen3(), q));
  std::size_t i = 0;
  long long starts = 0, solved = 0;
  for (auto _ : state) {
    const auto r = graspmap::arm::solveIk(gen3(), targets[i++ % targets.size()], Eigen::VectorXd());
    starts += r.starts;
    solved += r.status == graspmap::arm::IkStatus::Converged ? 1 : 0;
  }
  state.counters["starts_per_call"] =
      benchmark::Counter(static_cast<double>(starts), benchmark::Counter::kAvgIterations);
  state.counters["solved"] = benchmark::Counter(static_cast<double>(solved), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_ArmIkReachableGen3)->Unit(benchmark::kMicrosecond);

}  // namespace

namespace {

/// The reachability map's figures in docs/arm.md: build time of the default Gen3 map, recall (the
/// share of 20,000 poses the arm reaches, FK of independent random configurations, whose cell
/// value is > 0), precision (fully reached cells, every 13th, confirmed by IK from scratch at the
/// cell centre) and the lookup time.
void BM_ReachMapGen3Default(benchmark::State& state) {
  for (auto _ : state) {
    const graspmap::arm::ReachMap m = graspmap::arm::buildReachMap(gen3(), graspmap::arm::ReachOptions{});
    graspmap::SplitMix64 rng(12345);
    const Eigen::VectorXd lo = gen3().lowerLimits(), hi = gen3().upperLimits();
    int found = 0;
    const int total = 20000;
    for (int i = 0; i < total; ++i) {
      Eigen::VectorXd q(7);
      for (int k = 0; k < 7; ++k) q[k] = lo[k] + (hi[k] - lo[k]) * rng.uniform();
      if (m.lookup(graspmap::arm::forwardKinematics(gen3(), q)) > 0) ++found;
    }
    int full = 0, confirmed = 0;
    const std::size_t B = m.bins.size();
    for (std::size_t c = 0; c < m.value.size(); c += 13) {
      if (m.value[c] != 255) continue;
      ++full;
      Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
      t.linear() = m.bins[c % B].toRotationMatrix();
      t.translation() = m.voxelCenter(c / B);
      if (graspmap::arm::solveIk(gen3(), t, Eigen::VectorXd()).status == graspmap::arm::IkStatus::Converged)
        ++confirmed;
    }
    state.counters["recall"] = static_cast<double>(found) / total;
    state.counters["full_cells_checked"] = full;
    state.counters["full_cells_confirmed"] = confirmed;
    state.counters["reached_cells"] = static_cast<double>(m.reachedCells());
  }
}
BENCHMARK(BM_ReachMapGen3Default)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace

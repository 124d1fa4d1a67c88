// The arm: forward kinematics, the Jacobian and IK of the Kinova Gen3 (docs/arm.md).
#include <benchmark/benchmark.h>

#include "graspmap/arm/arm.hpp"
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

// Runtime budgets: per-call time of the velocity mapper (1 kHz, budget 1 ms) and of the target
// selector (100 Hz, budget 10 ms) along a replay of config/replay/side_approach.yaml on the
// shipped study map; median and worst reported as counters (microseconds).
// Run: build/bench/graspmap_bench --benchmark_filter=Runtime
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>

#include "graspmap/arm/reach.hpp"
#include "graspmap/fixture/fixture.hpp"
#include "graspmap/io/urdf.hpp"
#include "graspmap/map/map_file.hpp"

namespace {
using namespace graspmap;
using Clock = std::chrono::steady_clock;

/// `filter`: the selector drops candidates the arm cannot reach and verifies the best by IK.
void replaySteps(benchmark::State& state, const fixture::ReachFilter* filter) {
  const map::GraspMap m = map::loadMap(std::string(GRASPMAP_SOURCE_DIR) + "/maps/cylinder_study.gmap");
  const fixture::FixtureConfig cfg{0.10, 0.03, 0.12};
  const Eigen::Quaterniond q0(0.70710678, 0.0, -0.70710678, 0.0);
  std::vector<double> sel_us, map_us;
  for (auto _ : state) {
    fixture::TargetSelector selector(m, cfg);
    if (filter) selector.setReachFilter(*filter);
    fixture::VelocityMapper mapper(cfg);
    fixture::Target target;
    Eigen::Vector3d p(0.3, 0.0, 0.0);
    for (int k = 0; k < 6000; ++k) {
      const Eigen::Vector3d v_user(k < 3000 ? -0.05 : -0.02, 0.0, 0.0);
      if (k % 10 == 0) {
        const auto t0 = Clock::now();
        target = selector.select(p, q0, v_user, q0);
        sel_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
      }
      const auto t1 = Clock::now();
      const fixture::MapperOutput o = mapper.step(p, q0, v_user, m.object.center_of_mass, target, q0);
      map_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t1).count());
      p += 0.001 * o.v_res;
      benchmark::DoNotOptimize(o);
    }
  }
  auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  state.counters["mapper_median_us"] = median(map_us);
  state.counters["mapper_worst_us"] = *std::max_element(map_us.begin(), map_us.end());
  state.counters["selector_median_us"] = median(sel_us);
  state.counters["selector_worst_us"] = *std::max_element(sel_us.begin(), sel_us.end());
}

void BM_RuntimeReplaySteps(benchmark::State& state) {
  replaySteps(state, nullptr);
}
BENCHMARK(BM_RuntimeReplaySteps)->Unit(benchmark::kMillisecond)->Iterations(5);

/// The same with the Kinova Gen3's reach filter (default reachability map settings; the object
/// 0.6 m from the arm's base, the hand coming from the far side).
void BM_RuntimeReplayStepsWithReachFilter(benchmark::State& state) {
  static const arm::ReachMap reach = arm::buildReachMap(
      io::loadArmUrdf(std::string(GRASPMAP_SOURCE_DIR) + "/config/arms/kinova_gen3.urdf"), arm::ReachOptions{});
  fixture::ReachFilter f;
  f.reach = &reach;
  f.object_in_base = Eigen::Isometry3d(Eigen::Translation3d(-0.6, 0.0, 0.25));
  replaySteps(state, &f);
}
BENCHMARK(BM_RuntimeReplayStepsWithReachFilter)->Unit(benchmark::kMillisecond)->Iterations(5);
}  // namespace

// Runtime budgets: per-call time of the velocity mapper (1 kHz, budget 1 ms) and of the target
// selector (100 Hz, budget 10 ms) along a replay of config/replay/side_approach.yaml on the
// shipped study map; median and worst reported as counters (microseconds).
// Run: build/bench/graspmap_bench --benchmark_filter=Runtime
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <limits>

#include "graspmap/arm/reach.hpp"
#include "graspmap/fixture/fixture.hpp"
#include "graspmap/io/urdf.hpp"
#include "graspmap/map/map_file.hpp"

namespace {
using namespace graspmap;
using Clock = std::chrono::steady_clock;

double threadCpuUs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e6 + static_cast<double>(ts.tv_nsec) * 1e-3;
}

/// `filter`: the selector drops candidates the arm cannot reach and verifies the best by IK. With
/// `arm_tracks`, the arm follows the hand by IK at 100 Hz (outside the timed calls) and the selector
/// gets its configuration: the filter then checks the path to each candidate, not only the target.
void replaySteps(benchmark::State& state, const fixture::ReachFilter* filter, bool arm_tracks = false) {
  const map::GraspMap m = map::loadMap(std::string(GRASPMAP_SOURCE_DIR) + "/maps/cylinder_study.gmap");
  const fixture::FixtureConfig cfg{0.10, 0.03, 0.12};
  const Eigen::Quaterniond q0(0.70710678, 0.0, -0.70710678, 0.0);
  std::vector<double> sel_us, sel_cpu_us, map_us;
  std::vector<double> least_us;  // per call of the replay: its least time over the repetitions
  std::size_t waypoints = 0, calls = 0, iterations = 0, max_iterations = 0;
  for (auto _ : state) {
    fixture::TargetSelector selector(m, cfg);
    if (filter) selector.setReachFilter(*filter);
    fixture::VelocityMapper mapper(cfg);
    fixture::Target target;
    Eigen::Vector3d p(0.3, 0.0, 0.0);
    Eigen::Quaterniond q = q0;
    Eigen::VectorXd arm_q;
    auto hand = [&] { return filter->object_in_base * (Eigen::Translation3d(p - q * m.hand.tcp) * q); };
    if (arm_tracks) arm_q = arm::solveIk(filter->reach->arm, hand(), {}, arm::IkOptions{}).q;
    arm::IkOptions track;
    track.restarts = 0;
    track.max_iterations = 40;
    for (int k = 0; k < 6000; ++k) {
      const Eigen::Vector3d v_user(k < 3000 ? -0.05 : -0.02, 0.0, 0.0);
      if (k % 10 == 0) {
        if (arm_tracks) selector.setArmConfiguration(arm_q);
        const auto t0 = Clock::now();
        const double c0 = threadCpuUs();
        target = selector.select(p, q, v_user, q0);
        sel_cpu_us.push_back(threadCpuUs() - c0);
        sel_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
        const std::size_t call = static_cast<std::size_t>(k / 10);
        if (least_us.size() <= call) least_us.resize(call + 1, std::numeric_limits<double>::infinity());
        least_us[call] = std::min(least_us[call], sel_us.back());
        waypoints += selector.filterStats().waypoints;
        iterations += selector.filterStats().ik_iterations;
        max_iterations = std::max(max_iterations, selector.filterStats().ik_iterations);
        ++calls;
      }
      const auto t1 = Clock::now();
      const fixture::MapperOutput o = mapper.step(p, q, v_user, m.object.center_of_mass, target, q0);
      map_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t1).count());
      p += 0.001 * o.v_res;
      if (arm_tracks) {
        q = o.orientation;
        if (k % 10 == 9) {
          const arm::IkResult r = arm::solveIk(filter->reach->arm, hand(), arm_q, track);
          if (r.status == arm::IkStatus::Converged) arm_q = r.q;
        }
      }
      benchmark::DoNotOptimize(o);
    }
  }
  if (arm_tracks) {
    state.counters["path_waypoints_per_call"] = static_cast<double>(waypoints) / std::max<std::size_t>(calls, 1);
    state.counters["path_ik_iterations_per_call"] = static_cast<double>(iterations) / std::max<std::size_t>(calls, 1);
    state.counters["path_ik_iterations_max"] = static_cast<double>(max_iterations);
  }
  auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  state.counters["mapper_median_us"] = median(map_us);
  state.counters["mapper_worst_us"] = *std::max_element(map_us.begin(), map_us.end());
  state.counters["selector_median_us"] = median(sel_us);
  state.counters["selector_worst_us"] = *std::max_element(sel_us.begin(), sel_us.end());
  // The selector's own CPU time (the thread's clock): the worst without the time the shared cores
  // spent on other processes.
  state.counters["selector_worst_cpu_us"] = *std::max_element(sel_cpu_us.begin(), sel_cpu_us.end());
  // The replay is deterministic: every repetition makes the same calls. Each call's least time over
  // the repetitions has the other processes' share removed; the worst of those is the selector's own.
  state.counters["selector_worst_least_us"] = *std::max_element(least_us.begin(), least_us.end());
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

/// The same with the arm tracking the hand: the filter checks the path from the arm's configuration
/// to each candidate (ReachFilter::max_path_waypoints), the hand turns as the mapper commands.
void BM_RuntimeReplayStepsWithPathFilter(benchmark::State& state) {
  static const arm::ReachMap reach = arm::buildReachMap(
      io::loadArmUrdf(std::string(GRASPMAP_SOURCE_DIR) + "/config/arms/kinova_gen3.urdf"), arm::ReachOptions{});
  fixture::ReachFilter f;
  f.reach = &reach;
  f.object_in_base = Eigen::Isometry3d(Eigen::Translation3d(-0.6, 0.0, 0.25));
  replaySteps(state, &f, true);
}
BENCHMARK(BM_RuntimeReplayStepsWithPathFilter)->Unit(benchmark::kMillisecond)->Iterations(5);
}  // namespace

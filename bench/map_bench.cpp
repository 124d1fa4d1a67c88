// Map benchmarks: nearest-valid-voxel table, exact EDT vs brute force on a 100^3 grid.
// Run: build/bench/graspmap_bench --benchmark_filter=Nearest  (figures in docs/PERFORMANCE.md)
#include <benchmark/benchmark.h>

#include <cmath>

#include "graspmap/map/nearest.hpp"
#include "graspmap/map/orientations.hpp"

namespace {
using namespace graspmap::map;

/// 100^3 grid whose valid voxels form a spherical shell (radius 30-32 voxels), as maps do.
std::vector<char> shell(const GridDims& d) {
  std::vector<char> v(d.size());
  for (std::size_t i = 0; i < d.size(); ++i) {
    const auto a = d.ijk(i);
    const double r = std::sqrt((a[0] - 50.0) * (a[0] - 50.0) + (a[1] - 50.0) * (a[1] - 50.0) + (a[2] - 50.0) * (a[2] - 50.0));
    v[i] = r >= 30.0 && r < 32.0;
  }
  return v;
}

void BM_NearestEdt100(benchmark::State& state) {
  const GridDims d{100, 100, 100};
  const auto v = shell(d);
  for (auto _ : state) benchmark::DoNotOptimize(nearestValidEdt(d, v));
}
BENCHMARK(BM_NearestEdt100)->Unit(benchmark::kMillisecond);

void BM_NearestBrute100(benchmark::State& state) {
  const GridDims d{100, 100, 100};
  const auto v = shell(d);
  std::size_t valid = 0;
  for (char c : v) valid += c ? 1 : 0;
  for (auto _ : state) benchmark::DoNotOptimize(nearestValidBrute(d, v));
  state.counters["valid_voxels"] = static_cast<double>(valid);
}
BENCHMARK(BM_NearestBrute100)->Unit(benchmark::kMillisecond)->Iterations(1);

void BM_SuperFibonacci1643(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(superFibonacci(1643));
}
BENCHMARK(BM_SuperFibonacci1643)->Unit(benchmark::kMicrosecond);
}  // namespace

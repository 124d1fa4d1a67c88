// Benchmarks of the foundation: object model on the bundled mug, FK, IK, workspaces.
// Run: build/bench/graspmap_bench  (figures recorded in docs/PERFORMANCE.md)
#include <benchmark/benchmark.h>

#include "graspmap/core/random.hpp"
#include "graspmap/hand/kinematics.hpp"
#include "graspmap/hand/workspace.hpp"
#include "graspmap/io/hand_yaml.hpp"
#include "graspmap/io/object_io.hpp"

namespace {
const std::string kMug = std::string(GRASPMAP_SOURCE_DIR) + "/meshes/025_mug.ply";
const std::string kHand = std::string(GRASPMAP_SOURCE_DIR) + "/config/hands/dlr_hit_ii.yaml";

void BM_LoadMugObjectModel(benchmark::State& state) {
  graspmap::object::ObjectOptions opt;
  for (auto _ : state) benchmark::DoNotOptimize(graspmap::io::loadObject(kMug, opt));
}
BENCHMARK(BM_LoadMugObjectModel)->Unit(benchmark::kMillisecond);

void BM_SampleMug3mm(benchmark::State& state) {
  const auto mesh = graspmap::io::readMesh(kMug);
  for (auto _ : state) benchmark::DoNotOptimize(graspmap::object::sampleSurface(mesh, {0.003, 1, 24}));
}
BENCHMARK(BM_SampleMug3mm)->Unit(benchmark::kMillisecond);

void BM_FingertipFk(benchmark::State& state) {
  const auto hand = graspmap::io::loadHandYaml(kHand);
  Eigen::VectorXd q(3);
  q << 0.1, 0.5, 0.3;
  for (auto _ : state) benchmark::DoNotOptimize(graspmap::hand::fingertipPosition(hand.fingers[1], q));
}
BENCHMARK(BM_FingertipFk);

void BM_PositionIk(benchmark::State& state) {
  const auto hand = graspmap::io::loadHandYaml(kHand);
  const auto& f = hand.fingers[1];
  graspmap::SplitMix64 rng(1);
  std::vector<Eigen::Vector3d> targets;
  for (int i = 0; i < 64; ++i) {
    Eigen::VectorXd q(3);
    for (int k = 0; k < 3; ++k) q[k] = f.lowerLimits()[k] + rng.uniform() * (f.upperLimits()[k] - f.lowerLimits()[k]);
    targets.push_back(graspmap::hand::fingertipPosition(f, q));
  }
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(graspmap::hand::solvePositionIk(f, targets[i++ % targets.size()]));
}
BENCHMARK(BM_PositionIk)->Unit(benchmark::kMicrosecond);

// The generator's IK: Levenberg-Marquardt from the workspace seed of the target's voxel (2 mm).
void BM_PositionIkSeeded(benchmark::State& state) {
  const auto hand = graspmap::io::loadHandYaml(kHand);
  const auto& f = hand.fingers[1];
  const auto ws = graspmap::hand::computeWorkspace(f, {0.002, 0.5});
  graspmap::SplitMix64 rng(1);
  std::vector<Eigen::Vector3d> targets;
  std::vector<Eigen::VectorXd> seeds;
  while (targets.size() < 64) {
    Eigen::VectorXd q(3), seed;
    for (int k = 0; k < 3; ++k) q[k] = f.lowerLimits()[k] + rng.uniform() * (f.upperLimits()[k] - f.lowerLimits()[k]);
    const Eigen::Vector3d p = graspmap::hand::fingertipPosition(f, q);
    if (!ws.seed(p, seed)) continue;
    targets.push_back(p);
    seeds.push_back(seed);
  }
  std::size_t i = 0;
  for (auto _ : state) {
    const std::size_t k = i++ % targets.size();
    benchmark::DoNotOptimize(graspmap::hand::refinePositionIk(f, targets[k], seeds[k], 1e-4));
  }
}
BENCHMARK(BM_PositionIkSeeded)->Unit(benchmark::kMicrosecond);

void BM_Workspace3mm(benchmark::State& state) {
  const auto hand = graspmap::io::loadHandYaml(kHand);
  for (auto _ : state) benchmark::DoNotOptimize(graspmap::hand::computeWorkspace(hand.fingers[1], {0.003, 0.5}));
}
BENCHMARK(BM_Workspace3mm)->Unit(benchmark::kMillisecond);
}  // namespace

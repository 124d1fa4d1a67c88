// Collision of hand parts with the YCB mug: the exact tests (FCL / CGAL) and the grid-filtered ones
// on the same random parts near the surface, and one whole pose of the generator.
#include <benchmark/benchmark.h>

#include "graspmap/collision/hand_collision.hpp"
#include "graspmap/core/files.hpp"
#include "graspmap/core/random.hpp"
#include "graspmap/generate/config.hpp"
#include "graspmap/generate/pose_evaluator.hpp"
#include "graspmap/io/hand_yaml.hpp"
#include "graspmap/io/object_io.hpp"

using namespace graspmap;

namespace {

const object::ObjectModel& mug() {
  static const object::ObjectModel m = [] {
    object::ObjectOptions o;
    o.sampling.spacing = 0.004;
    return io::loadObject(std::string(GRASPMAP_SOURCE_DIR) + "/meshes/025_mug.ply", o);
  }();
  return m;
}

const collision::ObjectCollider& collider() {
  static const collision::ObjectCollider c(mug());
  return c;
}

struct Capsule {
  Eigen::Vector3d a, b;
  double r;
};

/// Capsules of phalanx size within 2 cm of random surface samples (about half of them hit).
const std::vector<Capsule>& capsules() {
  static const std::vector<Capsule> v = [] {
    std::vector<Capsule> out;
    SplitMix64 rng(11);
    for (int i = 0; i < 256; ++i) {
      const auto& s = mug().samples.points[rng.next() % mug().samples.size()];
      const Eigen::Vector3d p = s + 0.02 * Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal());
      const Eigen::Vector3d d = Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()).normalized() * 0.04;
      out.push_back({p, p + d, 0.009});
    }
    return out;
  }();
  return v;
}

void BM_CollisionCapsuleExact(benchmark::State& state) {
  const auto& c = collider();
  std::size_t i = 0;
  for (auto _ : state) {
    const Capsule& k = capsules()[i++ % capsules().size()];
    benchmark::DoNotOptimize(c.capsuleHitsExact(k.a, k.b, k.r));
  }
}
BENCHMARK(BM_CollisionCapsuleExact)->Unit(benchmark::kMicrosecond);

void BM_CollisionCapsuleFiltered(benchmark::State& state) {
  const auto& c = collider();
  std::size_t i = 0;
  for (auto _ : state) {
    const Capsule& k = capsules()[i++ % capsules().size()];
    benchmark::DoNotOptimize(c.capsuleHits(k.a, k.b, k.r));
  }
}
BENCHMARK(BM_CollisionCapsuleFiltered)->Unit(benchmark::kMicrosecond);

/// A palm-sized box (40 x 100 x 90 mm) at the i-th random capsule's start, its z axis along it.
Eigen::Isometry3d palmPose(std::size_t i) {
  const Capsule& k = capsules()[i % capsules().size()];
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), k.b - k.a).toRotationMatrix();
  T.translation() = k.a;
  return T;
}
const Eigen::Vector3d kPalmHalf(0.02, 0.05, 0.045);

void BM_CollisionPalmExact(benchmark::State& state) {
  const auto& c = collider();
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(c.boxHitsExact(palmPose(i++), kPalmHalf));
}
BENCHMARK(BM_CollisionPalmExact)->Unit(benchmark::kMicrosecond);

void BM_CollisionPalmFiltered(benchmark::State& state) {
  const auto& c = collider();
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(c.boxHits(palmPose(i++), kPalmHalf));
}
BENCHMARK(BM_CollisionPalmFiltered)->Unit(benchmark::kMicrosecond);

/// One valid pose of the mug's default map evaluated from its voxel (IK, collision, ICR included).
void BM_PoseEvaluateValidMugPose(benchmark::State& state) {
  generate::GenerateConfig cfg;
  const std::string cfg_path = std::string(GRASPMAP_SOURCE_DIR) + "/config/generate.yaml";
  generate::parseGenerateConfig(readFile(cfg_path, 1 << 20), cfg_path, cfg);
  const hand::HandModel hand = io::loadHandYaml(std::string(GRASPMAP_SOURCE_DIR) + "/config/hands/dlr_hit_ii.yaml");
  const generate::PoseEvaluator ev(mug(), hand, cfg.options);
  auto scratch = ev.makeScratch();
  // Voxel (10, 9, 20), orientation 1051: pose 100 of maps/025_mug.gmap (docs/map-generation.md).
  const std::size_t v = ev.emptyMap().dims.index(10, 9, 20);
  map::PoseRecord rec;
  for (auto _ : state) {
    ev.prepareVoxel(*scratch, v);
    benchmark::DoNotOptimize(ev.evaluate(*scratch, 1051, &rec));
  }
}
BENCHMARK(BM_PoseEvaluateValidMugPose)->Unit(benchmark::kMillisecond);

}  // namespace

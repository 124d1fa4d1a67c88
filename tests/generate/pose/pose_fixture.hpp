#pragma once
/// The per-pose stages' test fixture: the set-up tables of a small cylinder (r 3 cm, h 10 cm,
/// samples 4 mm apart) for the DLR-HIT II at sigma 3 cm and 100 orientations, and poses that
/// reach a given stage. The stages are tested one by one against brute force here; the
/// end-to-end oracles stay in tests/generate/generate_test.cpp.

#include <memory>
#include <vector>

#include "evaluator_tables.hpp"
#include "graspmap/object/mesh.hpp"
#include "graspmap/object/object_model.hpp"
#include "hand_fixtures.hpp"
#include "pose_scratch.hpp"
#include "stages.hpp"

namespace graspmap::test {

inline const object::ObjectModel& stageCylinder() {
  static const object::ObjectModel m = [] {
    object::ObjectOptions opt;
    opt.sampling.spacing = 0.004;
    return object::buildObjectModel(object::makeCylinder(0.03, 0.1, 48), "cylinder", opt);
  }();
  return m;
}

inline generate::GenerateOptions stageOptions() {
  generate::GenerateOptions o;
  o.sigma = 0.03;
  o.orientations = 100;
  o.threads = 1;
  return o;
}

inline const generate::pose::EvaluatorTables& stageTables() {
  static const std::unique_ptr<generate::pose::EvaluatorTables> t = [] {
    auto out = std::make_unique<generate::pose::EvaluatorTables>();
    generate::pose::setUp(*out, stageCylinder(), dlrHand(), stageOptions());
    return out;
  }();
  return *t;
}

inline std::unique_ptr<generate::pose::PoseScratch> stageScratch() {
  auto sc = std::make_unique<generate::pose::PoseScratch>();
  generate::pose::initScratch(stageTables(), *sc);
  return sc;
}

struct StagePose {
  std::size_t voxel = 0, orientation = 0;
};

/// Up to `max` poses (voxel, orientation) that pass the reach and body stages, every `stride`-th
/// near voxel.
inline std::vector<StagePose> bodyClearPoses(std::size_t max, std::size_t stride = 3) {
  namespace pose = generate::pose;
  const pose::EvaluatorTables& t = stageTables();
  auto sc = stageScratch();
  std::vector<StagePose> out;
  for (std::size_t k = 0; k < t.near_voxels.size() && out.size() < max; k += stride) {
    const std::size_t v = t.near_voxels[k];
    if (!pose::prepareVoxel(t, *sc, v)) continue;
    for (std::size_t oi = 0; oi < t.orientations.size() && out.size() < max; ++oi) {
      pose::PoseState P = pose::beginPose(t, *sc, oi, nullptr, "test");
      if (pose::reachStage(t, *sc, P, false) && pose::bodyStage(t, *sc, P)) out.push_back({v, oi});
    }
  }
  return out;
}

/// Prepares the voxel and runs the reach and body stages of the pose (both must pass).
inline generate::pose::PoseState enterPose(generate::pose::PoseScratch& sc, const StagePose& p) {
  namespace pose = generate::pose;
  const pose::EvaluatorTables& t = stageTables();
  EXPECT_TRUE(pose::prepareVoxel(t, sc, p.voxel));
  pose::PoseState P = pose::beginPose(t, sc, p.orientation, nullptr, "test");
  EXPECT_TRUE(pose::reachStage(t, sc, P, false));
  EXPECT_TRUE(pose::bodyStage(t, sc, P));
  return P;
}

}  // namespace graspmap::test

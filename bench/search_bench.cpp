// Completeness of the fast prototype search against the exhaustive one (issue: recall of the map):
// a sample of the poses that reach the grasp search (palm clear, every finger has candidates),
// spread over the grid by a fixed stride through (near voxel, orientation). Reported as counters:
// recall = fraction of the poses where the exhaustive search stores a grasp with epsilon >= 0.005
// at which the fast search stores one too; eps_ratio_median = stored / best epsilon there.
#include <benchmark/benchmark.h>

#include <algorithm>

#include "graspmap/core/files.hpp"
#include "graspmap/generate/config.hpp"
#include "graspmap/generate/pose_evaluator.hpp"
#include "graspmap/io/hand_yaml.hpp"
#include "graspmap/io/object_io.hpp"

using namespace graspmap;

namespace {

void searchRecall(benchmark::State& state, const std::string& mesh, std::size_t sample) {
  const std::string src = GRASPMAP_SOURCE_DIR;
  generate::GenerateConfig cfg;
  generate::parseGenerateConfig(readFile(src + "/config/generate.yaml", 1 << 20), "config/generate.yaml", cfg);
  object::ObjectOptions oo;
  oo.sampling.spacing = cfg.sample_spacing;
  const object::ObjectModel obj = io::loadObject(src + "/meshes/" + mesh, oo);
  const hand::HandModel hand = io::loadHandYaml(src + "/config/hands/dlr_hit_ii.yaml");
  generate::GenerateOptions ex_opt = cfg.options;
  ex_opt.search = generate::SearchMode::Exhaustive;
  const generate::PoseEvaluator fast(obj, hand, cfg.options), ex(obj, hand, ex_opt);
  auto sf = fast.makeScratch();
  auto se = ex.makeScratch();
  for (auto _ : state) {
    std::size_t sampled = 0, ex_found = 0, ex_good = 0, hit = 0, fast_found = 0;
    std::vector<double> ratio;
    // Pass 1: every 101st (near voxel, orientation) of the grid that reaches the search; pass 2:
    // an even subsample of those, `sample` poses.
    const auto& near = fast.nearVoxels();
    const std::size_t total = near.size() * fast.orientationCount();
    struct Pick {
      std::size_t v, oi;
      bool fast_valid;
      float eps;
    };
    std::vector<Pick> reach;
    for (std::size_t k = 0; k < total; k += 101) {
      const std::size_t v = near[k / fast.orientationCount()], oi = k % fast.orientationCount();
      if (!fast.prepareVoxel(*sf, v)) continue;
      map::PoseRecord rf;
      const generate::PoseStatus st = fast.evaluate(*sf, oi, &rf);
      if (st != generate::PoseStatus::Unreachable && st != generate::PoseStatus::PalmCollision)
        reach.push_back({v, oi, st == generate::PoseStatus::Valid, rf.epsilon});
    }
    const std::size_t n = std::min(sample, reach.size());
    for (std::size_t j = 0; j < n; ++j) {
      const Pick& p = reach[j * reach.size() / n];  // evenly spread over the whole grid
      ++sampled;
      map::PoseRecord re;
      ex.prepareVoxel(*se, p.v);
      const bool b = ex.evaluate(*se, p.oi, &re) == generate::PoseStatus::Valid;
      fast_found += p.fast_valid;
      ex_found += b;
      if (b && re.epsilon >= 0.005f) {
        ++ex_good;
        if (p.fast_valid) {
          ++hit;
          ratio.push_back(static_cast<double>(p.eps) / static_cast<double>(re.epsilon));
        }
      }
    }
    state.counters["reaching_search"] = static_cast<double>(reach.size());
    state.counters["fast_valid_of_reaching"] =
        static_cast<double>(std::count_if(reach.begin(), reach.end(), [](const Pick& p) { return p.fast_valid; }));
    std::sort(ratio.begin(), ratio.end());
    state.counters["sampled"] = static_cast<double>(sampled);
    state.counters["exhaustive_valid"] = static_cast<double>(ex_found);
    state.counters["exhaustive_eps_ge_0.005"] = static_cast<double>(ex_good);
    state.counters["fast_valid"] = static_cast<double>(fast_found);
    state.counters["recall"] = ex_good ? static_cast<double>(hit) / static_cast<double>(ex_good) : 0.0;
    state.counters["eps_ratio_median"] = ratio.empty() ? 0.0 : ratio[ratio.size() / 2];
    state.counters["eps_ratio_min"] = ratio.empty() ? 0.0 : ratio.front();
  }
}

void BM_SearchRecallMug(benchmark::State& state) { searchRecall(state, "025_mug.ply", static_cast<std::size_t>(state.range(0))); }
BENCHMARK(BM_SearchRecallMug)->Arg(2000)->Iterations(1)->Unit(benchmark::kSecond);

void BM_SearchRecallStudyCylinder(benchmark::State& state) {
  searchRecall(state, "cylinder_study.obj", static_cast<std::size_t>(state.range(0)));
}
BENCHMARK(BM_SearchRecallStudyCylinder)->Arg(2000)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace

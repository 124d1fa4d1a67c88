#include "graspmap/generate/generate.hpp"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <mutex>
#include <unordered_map>

#include "graspmap/core/error.hpp"
#include "graspmap/core/files.hpp"
#include "graspmap/core/format.hpp"
#include "graspmap/core/require.hpp"
#include "graspmap/generate/pose_evaluator.hpp"
#include "graspmap/map/nearest.hpp"

namespace graspmap::generate {

const char* toString(SearchMode m) noexcept {
  return m == SearchMode::Exhaustive ? "exhaustive" : "fast";
}

SearchMode parseSearchMode(const std::string& text, const std::string& field) {
  if (text == "fast") return SearchMode::Fast;
  if (text == "exhaustive") return SearchMode::Exhaustive;
  throw InputError(field + " = '" + text + "': must be fast or exhaustive");
}

void GenerateOptions::validate() const {
  requireInRange("generate.sigma", sigma, 0.002, 0.5, "m");
  requireInRange("generate.orientations", orientations, 1, 100000);
  requireAbove("generate.mu", mu, 0.0);
  requireInRange("generate.edges", edges, 3, 64);
  requireInRange("generate.quality_fraction", quality_fraction, 0.0, 1.0, {}, Bounds::OpenLow);
  if (icr_spacing != 0.0) requireInRange("generate.icr_spacing", icr_spacing, 0.0005, 0.05, "m");
  if (fingers.size() < 2) throw InputError("generate.fingers: at least two fingers are needed for a precision grasp");
  requireInRange("generate.workspace_resolution", workspace_resolution, 0.001, 0.05, "m");
  requireInRange("generate.sdf_resolution", sdf_resolution, 0.001, 0.05, "m");
  requireInRange("generate.prototype_tries", prototype_tries, 0, 10000);
  requireInRange("generate.prototype_rounds", prototype_rounds, 0, 100);
  requireInRange("generate.prototype_candidates", prototype_candidates, 0, 10000);
  requireInRange("generate.threads", threads, 0, 1024);
}

void RunControl::validate() const {
  if (shard_count < 1 || shard_count > 100000 || shard_index < 0 || shard_index >= shard_count) {
    throw InputError("shard " + std::to_string(shard_index) + "/" + std::to_string(shard_count) +
                     ": need 0 <= I < N, N >= 1");
  }
  if (!(checkpoint_seconds >= 0.0)) {
    throw InputError("run.checkpoint_seconds = " + numberText(checkpoint_seconds) + ": checkpoint interval must be >= 0 s");
  }
}

namespace {

using ScratchPool = tbb::enumerable_thread_specific<PoseEvaluator::ScratchPtr>;

/// The first K near voxels of a checkpoint written by the same run (same provenance and grid): their
/// poses go into per_voxel and K is returned; 0 when there is none. An unreadable or foreign
/// checkpoint is ignored (and overwritten by the next checkpoint).
std::size_t resumeFromCheckpoint(const std::string& path, const std::vector<std::pair<std::string, std::string>>& prov,
                                 std::size_t voxels, const std::vector<std::size_t>& near,
                                 std::vector<std::vector<map::PoseRecord>>& per_voxel) {
  if (path.empty() || !std::filesystem::exists(path)) return 0;
  try {
    const OwnOutputRead own;  // the checkpoint is this run's own output, written again later
    const map::GraspMap ck = map::loadMap(path);
    std::vector<std::pair<std::string, std::string>> ck_prov;
    std::size_t done_near = 0;
    for (const auto& kv : ck.provenance) {
      if (kv.first == "checkpoint.done_near")
        done_near = std::stoull(kv.second);
      else
        ck_prov.push_back(kv);
    }
    if (ck_prov != prov || ck.dims.size() != voxels || done_near > near.size()) return 0;
    for (std::size_t vi = 0; vi < done_near; ++vi) {
      const std::size_t v = near[vi];
      for (std::uint32_t k = 0; k < ck.voxel_count[v]; ++k) per_voxel[vi].push_back(ck.poses[ck.voxel_first[v] + k]);
    }
    return done_near;
  } catch (const InputError&) {
    return 0;
  }
}

/// The pose outcomes by status and the search counters of every thread's scratch, into stats.
void countOutcomes(const PoseEvaluator& evaluator, const ScratchPool& scratch,
                   const std::array<std::size_t, kPoseStatusCount>& counts, GenerateStats& stats) {
  auto count = [&](PoseStatus st) { return counts[static_cast<std::size_t>(st)]; };
  stats.poses_palm_collision = count(PoseStatus::PalmCollision);
  stats.poses_unreachable = count(PoseStatus::Unreachable);
  stats.poses_no_fc = count(PoseStatus::NoForceClosure);
  stats.poses_link_collision = count(PoseStatus::LinkCollision);
  stats.poses_fingers_collide = count(PoseStatus::FingersCollide);
  stats.poses_icr_failed = count(PoseStatus::IcrFailed);
  stats.poses_ik_failed = count(PoseStatus::IkFailed);
  stats.samples_fingertip_blocked = evaluator.fingertipBlockedSamples();
  for (const auto& sc : scratch) {
    const grasp::EnumerateCounters c = evaluator.searchCounters(*sc);
    stats.search_combinations += c.combinations;
    stats.search_pruned += c.pruned;
    stats.search_tested += c.evaluated;
    stats.search_refused += c.refused;
  }
}

}  // namespace

map::GraspMap generateMap(const object::ObjectModel& obj, const hand::HandModel& hand, const GenerateOptions& opt,
                          GenerateStats& stats, const Progress& progress,
                          const std::vector<std::pair<std::string, std::string>>& provenance,
                          const RunControl& control) {
  opt.validate();
  control.validate();
  const auto t0 = std::chrono::steady_clock::now();
  std::unique_ptr<tbb::global_control> limit;
  if (opt.threads > 0) {
    limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                  static_cast<std::size_t>(opt.threads));
  }
  // Set-up (grid, orientations, workspaces, candidate cells, collider).
  const PoseEvaluator evaluator(obj, hand, opt);
  const map::GraspMap& grid = evaluator.emptyMap();
  const std::size_t N = grid.dims.size();
  std::vector<std::size_t> near;
  for (const std::size_t v : evaluator.nearVoxels())
    if (static_cast<int>(v % static_cast<std::size_t>(control.shard_count)) == control.shard_index) near.push_back(v);
  stats = {};
  stats.voxels = N;
  stats.voxels_near = near.size();
  const std::size_t O = evaluator.orientationCount();
  // Bounded work: at 0.1-0.3 M poses/s on 2 cores, 1e10 poses is more than 10 hours per process.
  if (static_cast<double>(near.size()) * static_cast<double>(O) > 1e10) {
    throw InputError("generate: " + std::to_string(near.size()) + " voxels near the object x " + std::to_string(O) +
                     " orientations = " + numberText(static_cast<double>(near.size()) * static_cast<double>(O)) +
                     " poses for this process (limit 1e10): raise generate.sigma, lower generate.orientations, or "
                     "split the run (--shard, MPI)");
  }

  // Per voxel and orientation, the pose's status and record; counted per voxel.
  std::vector<std::vector<map::PoseRecord>> per_voxel(near.size());
  std::array<std::atomic<std::size_t>, kPoseStatusCount> counts{};
  std::atomic<std::size_t> c_unreach_voxel{0}, done{0};
  std::mutex progress_mutex;
  ScratchPool scratch([&] { return evaluator.makeScratch(); });

  auto stopping = [&control] { return control.stop != nullptr && control.stop->load(std::memory_order_relaxed); };
  std::vector<char> finished(near.size(), 0);  // per near voxel: its poses are in per_voxel
  auto evaluate = [&](const tbb::blocked_range<std::size_t>& range) {
    PoseEvaluator::Scratch& sc = *scratch.local();
    std::array<std::size_t, kPoseStatusCount> local{};
    for (std::size_t vi = range.begin(); vi != range.end(); ++vi) {
      if (stopping()) break;  // the voxels left are not started; the finished prefix is saved below
      if (!evaluator.prepareVoxel(sc, near[vi])) {
        local[static_cast<std::size_t>(PoseStatus::Unreachable)] += O;  // every orientation of the voxel
        ++c_unreach_voxel;
      } else {
        map::PoseRecord rec;
        for (std::size_t oi = 0; oi < O; ++oi) {
          const PoseStatus st = evaluator.evaluate(sc, oi, &rec, nullptr, control.brute_candidates);
          ++local[static_cast<std::size_t>(st)];
          if (st == PoseStatus::Valid) per_voxel[vi].push_back(std::move(rec));
        }
      }
      finished[vi] = 1;
      const std::size_t d = ++done;
      if (progress && progress_mutex.try_lock()) {
        progress(d, near.size());
        progress_mutex.unlock();
      }
    }
    for (std::size_t k = 0; k < kPoseStatusCount; ++k) counts[k] += local[k];
  };

  // The provenance of the finished map, and of the checkpoints and shards on the way to it.
  const auto prov = generationProvenance(opt, hand, provenance, control);

  // Accumulation in voxel order (deterministic whatever the scheduling).
  auto assemble = [&](std::size_t upto) {
    map::GraspMap out = grid;
    for (std::size_t vi = 0; vi < upto; ++vi) {
      if (per_voxel[vi].empty()) continue;
      const std::size_t v = near[vi];
      out.voxel_first[v] = static_cast<std::uint32_t>(out.poses.size());
      out.voxel_count[v] = static_cast<std::uint32_t>(per_voxel[vi].size());
      for (const auto& r : per_voxel[vi]) out.poses.push_back(r);
    }
    out.provenance = prov;
    finalizeMap(out, control.nearest_brute);
    return out;
  };

  // Resume from a checkpoint of the same run: its first K near voxels are done.
  const std::size_t start = resumeFromCheckpoint(control.checkpoint_path, prov, N, near, per_voxel);
  done = start;
  const std::size_t chunk = 256;
  auto last_ck = std::chrono::steady_clock::now();
  std::size_t saved = start;  // near voxels [0, saved) are in the checkpoint file
  auto checkpoint = [&](std::size_t upto) {
    map::GraspMap ck = assemble(upto);
    ck.provenance.emplace_back("checkpoint.done_near", std::to_string(upto));
    map::writeMap(ck, control.checkpoint_path);
    saved = upto;
    last_ck = std::chrono::steady_clock::now();
  };
  for (std::size_t b = start; b < near.size(); b += chunk) {
    const std::size_t e = std::min(near.size(), b + chunk);
    if (!stopping()) tbb::parallel_for(tbb::blocked_range<std::size_t>(b, e, 1), evaluate);
    if (stopping()) {
      // Asked to stop: keep the longest prefix of finished voxels (a few voxels past it, finished by
      // other workers, are dropped) and say where it is.
      std::size_t upto = b;
      while (upto < e && finished[upto]) ++upto;
      if (upto < near.size()) {
        if (!control.checkpoint_path.empty() && upto > saved) checkpoint(upto);
        const bool kept = !control.checkpoint_path.empty() && saved > 0;
        throw Interrupted("interrupted after " + std::to_string(upto) + " of " + std::to_string(near.size()) +
                              " voxels near the object; " +
                              (kept ? "checkpoint " + control.checkpoint_path + " holds " + std::to_string(saved) +
                                          ": the same command resumes from it"
                                    : std::string("nothing saved")),
                          upto, near.size(), kept ? control.checkpoint_path : std::string());
      }
    }
    if (!control.checkpoint_path.empty() && e < near.size() &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - last_ck).count() >=
            control.checkpoint_seconds) {
      checkpoint(e);
    }
  }

  map::GraspMap m = assemble(near.size());  // the checkpoint stays until the caller has stored m
  std::array<std::size_t, kPoseStatusCount> totals{};
  for (std::size_t k = 0; k < kPoseStatusCount; ++k) totals[k] = counts[k].load();
  countOutcomes(evaluator, scratch, totals, stats);
  stats.valid_voxels = m.validVoxels();
  stats.poses_evaluated = (near.size() - start) * O;
  stats.voxels_out_of_reach = c_unreach_voxel;
  stats.poses_valid = m.poses.size();
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return m;
}

std::vector<std::pair<std::string, std::string>> generationProvenance(
    const GenerateOptions& opt, const hand::HandModel& hand,
    const std::vector<std::pair<std::string, std::string>>& extra, const RunControl& control) {
  auto num = [](double x) {
    char b[40];
    std::snprintf(b, sizeof b, "%.17g", x);
    return std::string(b);
  };
  std::string finger_list;
  for (const auto& f : opt.fingers) finger_list += (finger_list.empty() ? "" : ",") + f;
  std::vector<std::pair<std::string, std::string>> prov = {
      {"generate.sigma", num(opt.sigma)},
      {"generate.orientations", std::to_string(opt.orientations)},
      {"generate.orientation_set", "super-fibonacci"},
      {"generate.mu", num(opt.mu)},
      {"generate.edges", std::to_string(opt.edges)},
      {"generate.quality_fraction", num(opt.quality_fraction)},
      {"generate.icr_spacing", num(opt.icr_spacing)},
      {"generate.fingers", finger_list},
      {"generate.workspace_resolution", num(opt.workspace_resolution)},
      {"generate.sdf_resolution", num(opt.sdf_resolution)},
      {"generate.prototype_tries", std::to_string(opt.prototype_tries)},
      {"generate.prototype_rounds", std::to_string(opt.prototype_rounds)},
      {"generate.prototype_candidates", std::to_string(opt.prototype_candidates)},
      {"generate.seed", std::to_string(opt.seed)},
      {"hand.name", hand.name}};
  // Only when not the default, so that maps of the fast search keep their bytes.
  if (opt.search != SearchMode::Fast) prov.emplace_back("generate.search", toString(opt.search));
  for (const auto& kv : extra) prov.push_back(kv);
  if (control.nearest_brute) prov.emplace_back("nearest", "brute");
  if (control.shard_count > 1)
    prov.emplace_back("shard", std::to_string(control.shard_index) + "/" + std::to_string(control.shard_count));
  return prov;
}

void finalizeMap(map::GraspMap& m, bool nearest_brute) {
  const std::size_t N = m.dims.size();
  std::vector<char> valid(N, 0);
  for (std::size_t v = 0; v < N; ++v) valid[v] = m.voxel_count[v] > 0 ? 1 : 0;
  const map::NearestTable table =
      nearest_brute ? map::nearestValidBrute(m.dims, valid) : map::nearestValidEdt(m.dims, valid);
  m.nearest.resize(N);
  m.nearest_distance.resize(N);
  for (std::size_t v = 0; v < N; ++v) {
    m.nearest[v] = static_cast<std::int32_t>(table.nearest[v]);
    m.nearest_distance[v] = table.distance2[v] < 0
                                ? -1.0f
                                : static_cast<float>(m.sigma * std::sqrt(static_cast<double>(table.distance2[v])));
  }
  // Zone radii from the bounding box of the stored poses' TCPs (the end-effector point the
  // paper measures from; DESIGN.md section 4).
  Eigen::AlignedBox3d mb;
  for (std::size_t i = 0; i < m.poses.size(); ++i) mb.extend(m.poseTcp(i));
  m.zone_inscribed = mb.isEmpty() ? 0.0 : 0.5 * mb.sizes().minCoeff();
  m.zone_circumscribed = mb.isEmpty() ? 0.0 : 0.5 * mb.sizes().norm();
}

map::GraspMap mergeShards(const std::vector<map::GraspMap>& shards, const std::vector<std::string>& names) {
  if (shards.empty()) throw InputError("merge: no shards given");
  auto split = [&](std::size_t s, int& index, int& count) {
    std::vector<std::pair<std::string, std::string>> rest;
    index = -1;
    count = -1;
    for (const auto& kv : shards[s].provenance) {
      if (kv.first == "shard") {
        const auto slash = kv.second.find('/');
        index = std::stoi(kv.second.substr(0, slash));
        count = std::stoi(kv.second.substr(slash + 1));
      } else {
        rest.push_back(kv);
      }
    }
    if (index < 0) throw InputError(names[s] + ": not a shard (no shard=I/N in its provenance)");
    return rest;
  };
  int i0 = 0, n0 = 0;
  const auto prov0 = split(0, i0, n0);
  std::vector<const map::GraspMap*> by_index(static_cast<std::size_t>(n0), nullptr);
  for (std::size_t s = 0; s < shards.size(); ++s) {
    int i = 0, n = 0;
    const auto prov = split(s, i, n);
    if (n != n0 || prov != prov0 || shards[s].dims.size() != shards[0].dims.size()) {
      throw InputError(names[s] + ": shard of a different run than " + names[0]);
    }
    if (by_index[static_cast<std::size_t>(i)] != nullptr)
      throw InputError(names[s] + ": shard " + std::to_string(i) + "/" + std::to_string(n) + " given twice");
    by_index[static_cast<std::size_t>(i)] = &shards[s];
  }
  for (int i = 0; i < n0; ++i)
    if (by_index[static_cast<std::size_t>(i)] == nullptr)
      throw InputError("merge: shard " + std::to_string(i) + "/" + std::to_string(n0) + " is missing");
  map::GraspMap m = shards[0];
  m.provenance = prov0;
  m.poses.clear();
  const std::size_t N = m.dims.size();
  for (std::size_t v = 0; v < N; ++v) {
    const map::GraspMap& src = *by_index[v % static_cast<std::size_t>(n0)];
    m.voxel_first[v] = static_cast<std::uint32_t>(m.poses.size());
    m.voxel_count[v] = src.voxel_count[v];
    for (std::uint32_t k = 0; k < src.voxel_count[v]; ++k) m.poses.push_back(src.poses[src.voxel_first[v] + k]);
    if (m.voxel_count[v] == 0) m.voxel_first[v] = 0;
  }
  bool brute = false;
  for (const auto& kv : prov0) brute |= kv.first == "nearest" && kv.second == "brute";
  finalizeMap(m, brute);
  return m;
}

}  // namespace graspmap::generate

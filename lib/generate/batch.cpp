#include "graspmap/generate/batch.hpp"

#include <filesystem>
#include <utility>

#include "graspmap/core/files.hpp"

namespace graspmap::generate {

std::vector<const BatchEntry*> shardEntries(const BatchManifest& manifest, const Shard& shard) {
  std::vector<const BatchEntry*> mine;
  for (const BatchEntry& e : manifest.entries)
    if (shard.contains(e.index)) mine.push_back(&e);
  return mine;
}

std::string batchSummaryPath(const std::string& out_dir, const std::optional<Shard>& shard) {
  const std::string name =
      !shard ? "batch-summary.json"
             : "batch-summary-" + std::to_string(shard->index) + "-of-" + std::to_string(shard->count) + ".json";
  return (std::filesystem::path(out_dir) / name).string();
}

void checkBatchOutputs(const std::vector<const BatchEntry*>& entries, const std::string& summary_path) {
  checkOutputFile(summary_path);
  for (const BatchEntry* e : entries) {
    try {
      checkOutputFile(e->map_path);
      checkOutputFile(e->map_path + ".ckpt");
    } catch (const InputError& err) {
      throw InputError(e->where + ": " + err.what());
    }
  }
}

json::Object jobSummary(const std::string& map_path, const std::string& shard, const JobResult& r) {
  if (r.status == JobStatus::Skipped) {
    return json::Object{{"map", map_path}, {"status", "skipped"}, {"reason", "complete map of the same inputs exists"}};
  }
  if (r.status == JobStatus::Rank) return json::Object{{"map", map_path}, {"status", "rank"}};
  const GenerateStats& st = r.stats;
  const double per_s = st.seconds > 0 ? static_cast<double>(st.poses_evaluated) / st.seconds : 0.0;
  return json::Object{{"map", map_path},
                      {"status", "done"},
                      {"shard", shard.empty() ? json::Value(nullptr) : json::Value(shard)},
                      {"mpi_ranks", r.ranks},
                      {"voxels", st.voxels},
                      {"voxels_near", st.voxels_near},
                      {"voxels_out_of_reach", st.voxels_out_of_reach},
                      {"valid_voxels", st.valid_voxels},
                      {"poses_evaluated", st.poses_evaluated},
                      {"poses_valid", st.poses_valid},
                      {"poses_palm_collision", st.poses_palm_collision},
                      {"poses_unreachable", st.poses_unreachable},
                      {"poses_no_force_closure", st.poses_no_fc},
                      {"poses_ik_failed", st.poses_ik_failed},
                      {"poses_link_collision", st.poses_link_collision},
                      {"samples_fingertip_blocked", st.samples_fingertip_blocked},
                      {"poses_fingers_collide", st.poses_fingers_collide},
                      {"poses_icr_failed", st.poses_icr_failed},
                      {"search_combinations", st.search_combinations},
                      {"search_pruned", st.search_pruned},
                      {"search_tested", st.search_tested},
                      {"search_refused", st.search_refused},
                      {"seconds", st.seconds},
                      {"poses_evaluated_per_second", per_s}};
}

std::size_t BatchRun::failed() const {
  std::size_t n = 0;
  for (const auto& r : results) n += r.outcome == BatchOutcome::Failed ? 1 : 0;
  return n;
}

BatchRun runBatch(const std::vector<const BatchEntry*>& entries, const BatchJob& job, const std::atomic<bool>* stop,
                  const BatchReport& report) {
  BatchRun run;
  for (const BatchEntry* e : entries) {
    if (stop != nullptr && stop->load()) {
      run.interrupted.emplace(
          "before " + e->object_path + ": the maps written so far are complete; run the same command again to go on", 0,
          0, "");
      return run;
    }
    BatchEntryResult r;
    r.entry = e;
    try {
      const JobResult result = job(*e);
      r.outcome = result.status == JobStatus::Skipped ? BatchOutcome::Skipped : BatchOutcome::Done;
      r.summary = jobSummary(e->map_path, "", result);
    } catch (const Interrupted& i) {
      run.interrupted = i;
      run.interrupted_entry = e;
      return run;
    } catch (const std::exception& err) {
      r.outcome = BatchOutcome::Failed;
      r.error = err.what();
    }
    if (report) report(r);
    run.results.push_back(std::move(r));
  }
  return run;
}

json::Value batchSummary(const std::string& manifest, const std::string& shard, const BatchRun& run) {
  json::Array done, skipped, failed;
  for (const BatchEntryResult& r : run.results) {
    if (r.outcome == BatchOutcome::Failed) {
      failed.emplace_back(json::Object{{"object", r.entry->object_path}, {"line", r.entry->line}, {"error", r.error}});
      continue;
    }
    json::Object o = r.summary;
    o.emplace_back("object", r.entry->object_path);
    (r.outcome == BatchOutcome::Skipped ? skipped : done).emplace_back(std::move(o));
  }
  return json::Object{{"manifest", manifest},
                      {"shard", shard.empty() ? json::Value(nullptr) : json::Value(shard)},
                      {"done", done},
                      {"skipped", skipped},
                      {"failed", failed}};
}

}  // namespace graspmap::generate

#pragma once
/// A batch of generate jobs (`graspmap batch`, docs/scale-out.md): the entries of a manifest's shard,
/// their outputs checked before any work, one job per entry in manifest order, the failures
/// collected (a failing entry does not stop the others), and the summary file's JSON. The jobs
/// themselves are the caller's (loading an object needs `io`, which this library does not link).

#include <atomic>
#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "graspmap/core/error.hpp"
#include "graspmap/core/json.hpp"
#include "graspmap/core/shard.hpp"
#include "graspmap/generate/batch_manifest.hpp"
#include "graspmap/generate/job.hpp"

namespace graspmap::generate {

/// The entries of `shard` (entry e with e % N == I), in manifest order; all of them for 0/1.
[[nodiscard]] std::vector<const BatchEntry*> shardEntries(const BatchManifest& manifest, const Shard& shard);

/// OUT/batch-summary.json, or OUT/batch-summary-I-of-N.json for a shard.
[[nodiscard]] std::string batchSummaryPath(const std::string& out_dir, const std::optional<Shard>& shard);

/// Checks before the first job (checkOutputFile) that the summary and every entry's map and
/// checkpoint (MAP.ckpt) can be written: InputError "SOURCE:LINE: <path>: <reason>" for an entry's.
/// The output directory must exist (prepareOutputDirectory).
void checkBatchOutputs(const std::vector<const BatchEntry*>& entries, const std::string& summary_path);

/// The JSON summary of one generate job writing `map_path` (`shard`: its --shard text, "" for none):
/// status "done" with the statistics, "skipped" with the reason, or "rank".
[[nodiscard]] json::Object jobSummary(const std::string& map_path, const std::string& shard, const JobResult& result);

enum class BatchOutcome { Done, Skipped, Failed };

/// What one entry's job gave.
struct BatchEntryResult {
  const BatchEntry* entry = nullptr;
  BatchOutcome outcome = BatchOutcome::Done;
  json::Object summary;  ///< jobSummary of the entry's map (done, skipped)
  std::string error;     ///< what() of the failure (failed)
};

/// The results of a batch, in the order the entries ran. `interrupted` is set when the stop flag
/// turned true or a job threw Interrupted: `interrupted_entry` is the entry then running (nullptr
/// when the batch stopped between entries, `interrupted->total == 0`), and later entries did not run.
struct BatchRun {
  std::vector<BatchEntryResult> results;
  std::optional<Interrupted> interrupted;
  const BatchEntry* interrupted_entry = nullptr;
  [[nodiscard]] std::size_t failed() const;
};

/// Runs one entry's generate job (the caller loads the hand and object and calls runGenerateJob with
/// skip_complete); throws for a failure.
using BatchJob = std::function<JobResult(const BatchEntry&)>;
/// Called after each entry's job with its result (the tool's "done OBJ" lines).
using BatchReport = std::function<void(const BatchEntryResult&)>;

/// Runs `job` for each entry in order. An exception other than Interrupted fails that entry (its
/// what() kept) and the batch goes on; `stop` (may be null) turning true before an entry, or an
/// Interrupted from a job, ends the batch with `interrupted` set: the maps done are complete, the
/// one in progress keeps its checkpoint, and a rerun skips the first and resumes the second.
[[nodiscard]] BatchRun runBatch(const std::vector<const BatchEntry*>& entries, const BatchJob& job,
                                const std::atomic<bool>* stop = nullptr, const BatchReport& report = {});

/// The summary file's JSON: {"manifest", "shard" (null for none), "done", "skipped", "failed"}; a
/// done or skipped entry is its jobSummary and "object" (its path), a failed one
/// {"object", "line", "error"}.
[[nodiscard]] json::Value batchSummary(const std::string& manifest, const std::string& shard, const BatchRun& run);

}  // namespace graspmap::generate

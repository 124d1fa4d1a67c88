#include "graspmap/generate/job.hpp"

#include <chrono>
#include <filesystem>
#include <memory>
#include <sstream>

#include "graspmap/core/error.hpp"
#include "graspmap/core/files.hpp"
#include "graspmap/map/map_file.hpp"
#include "graspmap/version.hpp"

namespace graspmap::generate {

namespace {

/// Before any work: the map and its checkpoint (and their temporary files) can be created, and no
/// other run writes this output (the lock, held until the job ends). Stale temporary files of
/// killed runs are removed. With several ranks, rank 0 owns the map and the lock, every rank its
/// checkpoint, and all ranks stop together when one of them cannot write.
std::unique_ptr<OutputLock> takeOutputs(const std::string& out, const std::string& checkpoint, const Ranks& ranks) {
  std::unique_ptr<OutputLock> lock;
  std::string error;
  try {
    if (ranks.rank() == 0) checkOutputFile(out);
    checkOutputFile(checkpoint);
    if (ranks.rank() == 0) lock = std::make_unique<OutputLock>(out);
  } catch (const InputError& e) {
    error = e.what();
  }
  if (!ranks.allTrue(error.empty())) {
    if (!error.empty()) throw InputError(error);
    throw InputError("rank " + std::to_string(ranks.rank()) +
                     ": stopped: another rank cannot write its output (see its message)");
  }
  if (ranks.rank() == 0) removeStaleTemps(out);
  removeStaleTemps(checkpoint);
  return lock;
}

/// True when `path` holds a complete map whose provenance is `provenance` (a damaged or foreign
/// file is not: it is regenerated).
bool holdsCompleteMap(const std::string& path, const std::vector<std::pair<std::string, std::string>>& provenance) {
  if (!std::filesystem::exists(path)) return false;
  try {
    const OwnOutputRead own;  // the map is this job's output, not one of its inputs
    return map::loadMap(path).provenance == provenance;
  } catch (const InputError&) {
    return false;
  }
}

}  // namespace

std::vector<std::pair<std::string, std::string>> jobProvenance(const GenerateJob& job) {
  std::ostringstream scale;
  scale << job.scale;
  return {{"object.file", std::filesystem::path(job.object.path).filename().string()},
          {"object.xxh3", map::xxh3Hex(job.object.bytes)},
          {"object.scale", scale.str()},
          {"object.sample_spacing", std::to_string(job.sample_spacing)},  // provenance text kept as in format 2 maps
          {"hand.file", std::filesystem::path(job.hand.path).filename().string()},
          {"hand.xxh3", map::xxh3Hex(job.hand.bytes)},
          {"config.file", std::filesystem::path(job.config.path).filename().string()},
          {"config.xxh3", map::xxh3Hex(job.config.bytes)},
          {"tool.version", GRASPMAP_VERSION_STRING},
          {"format.version", std::to_string(map::kFormatVersion)}};
}

JobResult runGenerateJob(const GenerateJob& job, const hand::HandModel& hand, const ObjectLoader& load_object,
                         const Progress& progress, const Ranks& ranks) {
  job.options.validate();
  RunControl rc = job.control;
  if (ranks.size() > 1) {
    if (rc.shard_count != 1) throw InputError("a sharded job and several ranks do not combine: the ranks split the work");
    rc.shard_index = ranks.rank();
    rc.shard_count = ranks.size();
  }
  rc.checkpoint_path =
      ranks.size() > 1 ? job.output + ".ckpt-rank" + std::to_string(ranks.rank()) : job.output + ".ckpt";
  rc.validate();
  JobResult result;
  result.ranks = ranks.size();
  result.checkpoint = rc.checkpoint_path;
  const std::unique_ptr<OutputLock> lock = takeOutputs(job.output, rc.checkpoint_path, ranks);
  const auto extra = jobProvenance(job);
  if (job.skip_complete && holdsCompleteMap(job.output, generationProvenance(job.options, hand, extra, rc))) {
    result.status = JobStatus::Skipped;
    return result;
  }
  const object::ObjectModel obj = load_object();
  const auto t0 = std::chrono::steady_clock::now();
  GenerateStats& st = result.stats;
  map::GraspMap m = generateMap(obj, hand, job.options, st, progress, extra, rc);
  if (ranks.size() > 1) {
    // Every rank computed its shard; rank 0 gathers them, merges and writes the one map.
    const std::vector<std::string> parts = ranks.gather(map::serializeMap(m));
    const std::size_t evaluated = ranks.sum(st.poses_evaluated);
    if (ranks.rank() != 0) {
      // Rank 0 reports whether it stored the map; only then is this rank's checkpoint redundant.
      if (ranks.sum(0) == 0) std::filesystem::remove(rc.checkpoint_path);
      result.status = JobStatus::Rank;
      return result;
    }
    std::vector<map::GraspMap> shards;
    std::vector<std::string> names;
    for (std::size_t r = 0; r < parts.size(); ++r) {
      names.push_back("rank " + std::to_string(r));
      shards.push_back(map::parseMap(parts[r], names.back()));
    }
    m = mergeShards(shards, names);
    st.poses_evaluated = evaluated;
    st.valid_voxels = m.validVoxels();
    st.poses_valid = m.poses.size();
    st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  // Only once the map is stored are the checkpoints redundant: a write that fails (disk full)
  // leaves them for the rerun. With several ranks every rank waits for rank 0's answer.
  try {
    map::writeMap(m, job.output);
  } catch (...) {
    if (ranks.size() > 1) (void)ranks.sum(1);
    throw;
  }
  if (ranks.size() > 1) (void)ranks.sum(0);
  std::filesystem::remove(rc.checkpoint_path);
  result.status = JobStatus::Done;
  return result;
}

}  // namespace graspmap::generate

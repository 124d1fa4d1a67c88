#pragma once
/// A generate job: one map file made from an object, a hand and a configuration, resumable from its
/// checkpoint, skippable when the file already holds the complete map of the same inputs, and
/// splittable over the ranks of a distributed run (gathered and merged by rank 0). What
/// `graspmap generate` and every entry of `graspmap batch` run.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "graspmap/generate/generate.hpp"

namespace graspmap::generate {

/// One input file as read: its name (only the file name part enters the provenance) and its bytes
/// (their xxh3 does).
struct JobFile {
  std::string path;
  std::string bytes;
};

/// Collective operations across the ranks of a distributed run; every rank calls each of them in
/// the same order. The default is a single rank (no communication).
class Ranks {
 public:
  virtual ~Ranks() = default;
  [[nodiscard]] virtual int rank() const { return 0; }
  [[nodiscard]] virtual int size() const { return 1; }
  /// Rank 0 receives every rank's bytes in rank order; the other ranks get an empty vector.
  [[nodiscard]] virtual std::vector<std::string> gather(const std::string& bytes) const { return {bytes}; }
  /// The sum of `value` over the ranks (on every rank).
  [[nodiscard]] virtual std::size_t sum(std::size_t value) const { return value; }
  /// True on every rank when `ok` is true on every rank.
  [[nodiscard]] virtual bool allTrue(bool ok) const { return ok; }
};

struct GenerateJob {
  JobFile object;  ///< hashed into the provenance; the model itself comes from the job's loader
  JobFile hand;    ///< hashed; the model is given to runGenerateJob
  JobFile config;  ///< hashed (path and bytes empty when there is none)
  double scale = 1.0;            ///< of the object file's coordinates
  double sample_spacing = 0.003; ///< m, of the object's surface samples
  GenerateOptions options;
  /// Shard, checkpoint interval, nearest-voxel method and stop flag. The checkpoint path is the
  /// job's: OUTPUT.ckpt, or OUTPUT.ckpt-rankR on rank R of several; with several ranks the ranks
  /// are the shards (a shard_count > 1 here is refused).
  RunControl control;
  std::string output;  ///< the map file
  /// When the output already holds a complete map of the same inputs, nothing is generated.
  bool skip_complete = false;
};

enum class JobStatus : std::uint8_t {
  Done,     ///< the map was generated and written
  Skipped,  ///< the output already held the complete map of the same inputs
  Rank,     ///< a rank other than 0 of several: its shard went to rank 0, which wrote the map
};

struct JobResult {
  JobStatus status = JobStatus::Done;
  GenerateStats stats;  ///< of the whole map on rank 0 (poses evaluated: summed over the ranks)
  int ranks = 1;
  std::string checkpoint;  ///< the checkpoint path the job used
};

/// The provenance entries the job adds after generateMap's parameters: object, hand and config file
/// names and xxh3, the scale and sample spacing, the tool and format versions.
[[nodiscard]] std::vector<std::pair<std::string, std::string>> jobProvenance(const GenerateJob& job);

/// Loads the object model (called once, after the skip check, on every rank).
using ObjectLoader = std::function<object::ObjectModel()>;

/// Runs the job: takes the output (checks that the map and the checkpoint can be written on every
/// rank, holds the output's lock until the end, removes stale temporary files), skips a complete map
/// when asked, generates (resuming from the checkpoint), gathers and merges the ranks' shards on
/// rank 0, writes the map atomically and only then removes the checkpoint(s). Throws InputError for
/// unusable inputs or outputs and Interrupted when control.stop turned true (the checkpoint holds the
/// work done). The map is byte-identical to generateMap's for the same inputs.
[[nodiscard]] JobResult runGenerateJob(const GenerateJob& job, const hand::HandModel& hand, const ObjectLoader& load_object,
                                       const Progress& progress = {}, const Ranks& ranks = Ranks());

}  // namespace graspmap::generate

#pragma once
/// Map generation (DESIGN.md section 3 steps 4-6): voxelised search of hand poses with
/// force-closure precision grasps, their quality, reachable ICR sizes and q_goal.

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "graspmap/hand/hand_model.hpp"
#include "graspmap/map/map_file.hpp"
#include "graspmap/object/object_model.hpp"

namespace graspmap::generate {

/// How the prototype grasp of a pose is searched: the deterministic randomized search (fast), or
/// every combination of takeable candidates (exhaustive: the oracle; slow).
enum class SearchMode : std::uint8_t { Fast, Exhaustive };
[[nodiscard]] const char* toString(SearchMode m) noexcept;
/// "fast" or "exhaustive"; throws InputError naming `field` otherwise.
[[nodiscard]] SearchMode parseSearchMode(const std::string& text, const std::string& field);

struct GenerateOptions {
  double sigma = 0.02;      ///< voxel edge (m)
  int orientations = 1643;  ///< hand orientations per voxel (super-Fibonacci set; 1643: <= 20 deg apart)
  double mu = 0.5;
  int edges = 8;
  double quality_fraction = 0.5;  ///< q of the reachable ICR
  /// Spacing (m) of the dense surface the reachable ICRs grow on, around the prototype found on the
  /// coarse samples (docs/map-generation.md, "Reachable ICR"); 0: the regions grow on the coarse
  /// samples themselves. Point clouds have no surface to densify: their regions use the cloud's
  /// samples whatever this is.
  double icr_spacing = 0.001;
  std::vector<std::string> fingers{"thumb", "index", "middle"};
  double workspace_resolution = 0.002;  ///< m
  double sdf_resolution = 0.004;        ///< collision pre-filter grid (m); the decisions are exact
  /// Fast prototype search (over the contacts the fingers can take, after the opposition sweep):
  /// random draws, coordinate-ascent sweeps, replacements per finger and sweep (0: every contact).
  int prototype_tries = 16;
  int prototype_rounds = 2;
  int prototype_candidates = 0;
  SearchMode search = SearchMode::Fast;
  int threads = 0;  ///< 0: all cores
  std::uint64_t seed = 1;
  /// Throws InputError naming the option and the rule.
  void validate() const;
};

struct GenerateStats {
  std::size_t voxels = 0;
  std::size_t voxels_near = 0;          ///< voxels within the hand's reach of the object
  std::size_t voxels_out_of_reach = 0;  ///< near voxels where some finger reaches no sample at any orientation
  std::size_t valid_voxels = 0;
  std::size_t poses_evaluated = 0;  ///< hand poses examined (voxels near the object x orientations)
  std::size_t poses_palm_collision = 0;
  std::size_t poses_unreachable =
      0;                        ///< some finger reaches no surface sample (includes the out-of-reach voxels' poses)
  std::size_t poses_no_fc = 0;  ///< prototype search found no force-closure grasp
  std::size_t poses_link_collision = 0;  ///< a phalanx meets the object at q_goal
  std::size_t samples_fingertip_blocked =
      0;  ///< samples whose fingertip in contact penetrates elsewhere (never candidates)
  std::size_t poses_fingers_collide = 0;  ///< two fingers meet at q_goal
  std::size_t poses_icr_failed = 0;       ///< the reachable ICR could not be built
  std::size_t poses_ik_failed = 0;
  std::size_t poses_valid = 0;
  /// The fast search's pruned enumeration: combinations visited, cut by the support masks, tested.
  std::uint64_t search_combinations = 0;
  std::uint64_t search_pruned = 0;
  std::uint64_t search_tested = 0;   ///< combinations not cut by the masks
  std::uint64_t search_refused = 0;  ///< of those, refused by the fingers' check before any exact test
  double seconds = 0.0;
};

/// Called from one thread at a time with (voxels done, voxels total).
using Progress = std::function<void(std::size_t, std::size_t)>;

/// How a run is split and made restartable; none of it changes the resulting map.
struct RunControl {
  int shard_index = 0;  ///< this run evaluates the voxels v with v % shard_count == shard_index
  int shard_count = 1;
  /// When set, progress is saved there (a partial map) at most every `checkpoint_seconds` and a
  /// rerun with the same inputs resumes from it. It is left in place when the run completes: the
  /// caller removes it once the map is stored (a failed final write then loses nothing).
  std::string checkpoint_path;
  double checkpoint_seconds = 30.0;
  /// Nearest-valid-voxel table by brute force instead of the exact EDT (for comparison; the
  /// distances are the same, ties may pick another voxel, so the bytes can differ).
  bool nearest_brute = false;
  /// Test every surface sample for reachability at every pose instead of only those in the cells
  /// the rotated workspace touches (the oracle of that pruning: the maps are byte-identical).
  bool brute_candidates = false;
  /// When set and it turns true (e.g. from a signal handler: lock-free, async-signal-safe), the run
  /// stops within one voxel per worker, saves the longest finished prefix of voxels to the checkpoint
  /// (when checkpoint_path is set) and throws Interrupted. A flag that turns true only after the last
  /// voxel does not stop the run.
  const std::atomic<bool>* stop = nullptr;
  void validate() const;
};

/// Deterministic: the map is a pure function of (object, hand, options) whatever the thread
/// count, shard split or interruption. `provenance` entries are appended after the parameters.
/// With shard_count > 1 the result is a shard: a partial map with provenance `shard=I/N`.
[[nodiscard]] map::GraspMap generateMap(const object::ObjectModel& object, const hand::HandModel& hand,
                                        const GenerateOptions& options, GenerateStats& stats,
                                        const Progress& progress = {},
                                        const std::vector<std::pair<std::string, std::string>>& provenance = {},
                                        const RunControl& control = {});

/// The provenance generateMap writes for these inputs: every parameter, then `extra`, then
/// `shard=I/N` for a shard. Lets a caller tell whether an existing map came from the same inputs.
[[nodiscard]] std::vector<std::pair<std::string, std::string>> generationProvenance(
    const GenerateOptions& options, const hand::HandModel& hand,
    const std::vector<std::pair<std::string, std::string>>& extra, const RunControl& control = {});

/// Recomputes what derives from the voxels' pose lists: the nearest-valid-voxel table (exact EDT)
/// and the zone radii (from the bounding box of the poses' TCPs; needs map.hand.tcp).
void finalizeMap(map::GraspMap& map, bool nearest_brute = false);

/// Merges the N shards of one run (any order) into the map a single run gives, byte for byte.
/// Throws InputError when shards are missing, repeated or from different runs.
[[nodiscard]] map::GraspMap mergeShards(const std::vector<map::GraspMap>& shards,
                                        const std::vector<std::string>& names);

}  // namespace graspmap::generate

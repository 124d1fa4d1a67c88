#pragma once
/// Results of the physics check of a map's poses (`graspmap physics -o FILE.gphys`): a versioned,
/// checksummed sidecar file tied to one map by the xxh3 of the map file's bytes. Light (no MuJoCo):
/// `info`, `export` and the runtime selector read it. Format byte by byte in docs/physics.md
/// ("Results file").

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace graspmap::map {

/// One pose's outcome (as physics::GraspCheckResult, in single precision). Codes of `failure`:
/// 0 none, 1 penetration at the start, 2 penetration at q_goal, 3 simulation unstable, 4 contact
/// buffers full, 5 moved under a push, 6 turned under a push, 7 moved under a torque, 8 turned
/// under a torque, 9 no clear pre-grasp.
struct PhysicsPoseResult {
  std::uint32_t pose = 0;  ///< index into the map's poses
  bool pass = false;
  std::uint8_t failure = 0;
  std::int8_t failure_direction = -1;  ///< 0..5 = +x, -x, +y, -y, +z, -z; -1 none
  bool simulated = false;
  bool torque_tested = false;
  bool torque_pass = false;
  std::uint8_t torque_failure = 0;
  std::int8_t torque_failure_direction = -1;
  std::uint16_t contacts = 0;                            ///< hand-object contacts in the closed state
  float penetration_start = 0, penetration_goal = 0;     ///< m
  float closing_displacement = 0, closing_rotation = 0;  ///< m, rad
  float closing_settle_time = 0;                         ///< s
  float pregrasp_backoff = 0;  ///< m, the largest fingertip back-off of the pre-grasp (format 2)
  float pregrasp_opening = 0;  ///< the largest fraction a finger was opened towards the open hand (format 2)
  std::array<float, 6> displacement{}, rotation{}, settle_time{};  ///< per push direction: m, rad, s
  std::array<float, 6> torque_displacement{}, torque_rotation{};   ///< per torque direction: m, rad
  /// Robustness (format 3, `physics --robustness`): of `robustness_trials` executions from perturbed
  /// hand poses (physics/robustness.hpp), how many held; 0 trials: not measured.
  std::uint8_t robustness_trials = 0, robustness_held = 0;
  /// held / trials, or -1 when not measured.
  [[nodiscard]] double robustness() const;
  [[nodiscard]] float worstDisplacement() const;
  [[nodiscard]] float worstRotation() const;
  bool operator==(const PhysicsPoseResult& o) const = default;
};

struct PhysicsResults {
  std::string map_xxh3;         ///< of the map file's bytes, 16 hex digits
  std::uint32_t map_poses = 0;  ///< the map's pose count (record indices are below it)
  std::vector<double> mu;       ///< friction values, one result set each
  /// Settings of the run as ordered key/value text (density, force, thresholds, tool version, ...).
  std::vector<std::pair<std::string, std::string>> settings;
  std::vector<std::uint32_t> poses;  ///< checked pose indices, ascending, unique
  /// results[m][k]: friction mu[m], pose poses[k] (results[m][k].pose == poses[k]).
  std::vector<std::vector<PhysicsPoseResult>> results;
  /// Index of `value` in mu (exact match), or -1.
  [[nodiscard]] int muIndex(double value) const;
  /// Passed / checked for friction index m.
  [[nodiscard]] std::size_t passed(std::size_t m) const;
  /// Throws InputError naming `source` when the sizes disagree or a record is out of range.
  void validate(const std::string& source) const;
  bool operator==(const PhysicsResults& o) const = default;
};

/// Bytes of the file (deterministic).
[[nodiscard]] std::string serializePhysicsResults(const PhysicsResults& r);
/// Parses and checks bytes: magic, version, every length, the checksum, the content. Throws
/// InputError "<source>: ..." that says which check failed ("not a graspmap physics results file
/// (bad magic)", "truncated", "corrupted: checksum mismatch", "format version 9 is newer than this
/// tool's 3", "format version 1 ... rerun graspmap physics"). Version 2 files (no robustness) are read
/// with robustness_trials = 0.
[[nodiscard]] PhysicsResults parsePhysicsResults(const std::string& bytes, const std::string& source);
/// Reads and parses the file.
[[nodiscard]] PhysicsResults loadPhysicsResults(const std::string& path);
/// Throws InputError "<source>: physics results of another map (xxh3 A; <map> has B)" unless the
/// results belong to the map whose file bytes have xxh3 `map_xxh3` and which has `map_poses` poses.
void checkResultsMatchMap(const PhysicsResults& r, const std::string& source, const std::string& map_xxh3,
                          std::size_t map_poses, const std::string& map_name);

/// Failure codes 0 .. kPhysicsFailureCodes - 1 (physics::Failure).
inline constexpr std::uint8_t kPhysicsFailureCodes = 10;
/// Name of a failure code ("none", "penetration at the start", ..., "no clear pre-grasp"),
/// "unknown" from kPhysicsFailureCodes on.
[[nodiscard]] const char* failureName(std::uint8_t code) noexcept;

/// The results of one `graspmap physics --shard I/N` run per element (any order), merged into the
/// results of the same run unsharded: the same bytes when serialised. Each must carry the setting
/// "physics.shard" = "I/N" as its last setting (removed from the merge), the same N, every I from 0
/// to N - 1 exactly once, and otherwise identical map, friction values and settings; the poses of
/// all shards together must be "physics.selected" many (the unsharded selection), none twice.
/// Throws InputError naming the file (`names[k]`) and the rule broken.
[[nodiscard]] PhysicsResults mergePhysicsShards(const std::vector<PhysicsResults>& shards,
                                                const std::vector<std::string>& names);

/// Per map pose: 0 when it was checked with friction index m and failed, 1 otherwise (passed or not
/// checked): the runtime selector's mask for skipping failed poses.
[[nodiscard]] std::vector<std::uint8_t> passMask(const PhysicsResults& r, std::size_t m);

}  // namespace graspmap::map

#pragma once
/// Statistics of a physics results file against its map (light: `graspmap info --physics`,
/// docs/physics.md "Report"): pass rate overall and by epsilon decile, failures by reason and push
/// direction, and the rank correlation between the analytic quality (epsilon, s_ricr) and the
/// physical outcome (worst displacement; worst normalised motion).

#include <array>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "graspmap/core/json.hpp"
#include "graspmap/map/map_file.hpp"
#include "graspmap/map/physics_results.hpp"

namespace graspmap::io {

struct PhysicsDecile {
  double epsilon_min = 0.0, epsilon_max = 0.0;  ///< of the poses in the decile
  std::size_t poses = 0, passed = 0;
  std::size_t robust_poses = 0;   ///< poses of the decile with a robustness figure
  double robustness_mean = -1.0;  ///< their mean held fraction; -1 without any
};

struct PhysicsSummary {
  double mu = 0.0;
  std::size_t checked = 0, passed = 0;
  std::vector<std::pair<std::string, std::size_t>> failures;  ///< by reason (map::failureName), in code order
  std::array<std::size_t, 6> failed_direction{};              ///< first failing push direction, +x, -x, ...
  /// The checked poses sorted by epsilon (ties: pose index) in ten groups of equal size (the first
  /// groups one larger when the count is not a multiple of ten); fewer groups for fewer than ten poses.
  std::vector<PhysicsDecile> deciles;
  /// Spearman rank correlation (average ranks for ties) over the simulated poses between epsilon
  /// (or the total s_ricr sample count) and the worst displacement of the pushes (m), and the worst
  /// normalised motion max(displacement / limit, rotation / limit) (>= 1 for a failed grasp). NaN
  /// with fewer than two poses or a constant series. A predictive quality gives a negative value.
  double spearman_epsilon_displacement = 0.0, spearman_ricr_displacement = 0.0;
  double spearman_epsilon_motion = 0.0, spearman_ricr_motion = 0.0;
  std::size_t simulated = 0;  ///< poses the correlations are over (not refused before simulating)
  std::size_t torque_tested = 0, torque_passed = 0;
  /// Voxels: the map's valid ones, those with a checked pose, those with a checked pose that holds.
  std::size_t voxels_valid = 0, voxels_checked = 0, voxels_holding = 0;
  /// Robustness (results with robustness trials): poses measured, their mean held fraction, poses by
  /// held count (index = executions held; sized by the largest trial count), and the Spearman
  /// correlation of the held fraction with epsilon and with the total s_ricr (positive: predictive).
  std::size_t robust_poses = 0;
  double robustness_mean = -1.0;
  std::vector<std::size_t> robust_by_held;
  double spearman_epsilon_robustness = 0.0, spearman_ricr_robustness = 0.0;
};

/// Rank correlation of two equally long series (average ranks for ties); NaN when undefined.
[[nodiscard]] double spearman(const std::vector<double>& a, const std::vector<double>& b);

/// The summary for friction index `m` of `results` (which must belong to `map`: checked by the caller
/// with map::checkResultsMatchMap). The limits of the normalised motion are the results' settings
/// physics.max_displacement and physics.max_rotation (0.05 m and 15 deg when absent).
[[nodiscard]] PhysicsSummary summarizePhysics(const map::GraspMap& map, const map::PhysicsResults& results,
                                              std::size_t m);

[[nodiscard]] json::Value physicsSummaryJson(const PhysicsSummary& s);
/// Human-readable lines (each ending in '\n').
[[nodiscard]] std::string physicsSummaryText(const PhysicsSummary& s);

/// map::PhysicsResults columns for the poses CSV: per friction value mu, physics_pass_mu<mu> (1, 0,
/// empty when not checked), physics_failure_mu<mu> (code), physics_worst_displacement_mu<mu> (m) and
/// physics_worst_rotation_mu<mu> (rad), physics_robustness_mu<mu> (held fraction, empty when not
/// measured). `header` gives the header part (",physics_pass_mu0.5,...").
[[nodiscard]] std::string physicsCsvColumns(const map::PhysicsResults& results, std::size_t pose, bool header);

}  // namespace graspmap::io

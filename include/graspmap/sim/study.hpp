#pragma once
/// The simulated user study of the paper's Sec. IV (docs/runtime.md, docs/study.md): simulated
/// participants approach the map's object from three placements under the three conditions and the
/// two command mappings; the result is laid out like the paper's Table I. Object frame of the map;
/// SI units. Light: the map reader and the runtime only.

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "graspmap/core/json.hpp"
#include "graspmap/core/random.hpp"
#include "graspmap/map/map_file.hpp"
#include "graspmap/sim/human_operator.hpp"
#include "graspmap/sim/sim.hpp"

namespace graspmap::sim {

/// The simulated operator of the study: the simple one (straight at the centre at a calibrated
/// speed, docs/runtime.md) or the human-like submovement model (human_operator.hpp, docs/study.md).
enum class StudyOperator : std::uint8_t { Simple, Human };

/// The human-like operator's calibrated centre (docs/study.md, "Calibration"): fitted on the
/// manual, undistorted cell of Table I only (TTC 8.8 s and translation 0.8 m); the study sets its
/// object radius, side, alignment and seed per trial.
[[nodiscard]] HumanOperatorModel calibratedHumanOperator();

struct StudyOptions {
  int participants = 18;  ///< simulated participants (paper: 18), in [1, 1000]
  int repetitions = 2;    ///< trials per placement, mapping and condition (the paper's protocol: 2), in [1, 100]
  std::uint64_t seed = 1; ///< of the participants' parameters and their operators' noise
  /// The arm that carries the hand in every trial (sim::ArmSetup; the paper's failure mode: targets
  /// the arm cannot reach); none: the hand moves freely.
  std::optional<ArmSetup> arm;
  /// SimConfig::pose_mask of every trial (not owned; nullptr: every pose).
  const std::vector<std::uint8_t>* pose_mask = nullptr;
  StudyOperator op = StudyOperator::Simple;
  DistortionReading distortion = DistortionReading::PerCommand;  ///< SimConfig::distortion of every trial
  /// The human-like participants' centre (op = Human); calibratedHumanOperator() unless changed.
  HumanOperatorModel human = calibratedHumanOperator();
  /// Throws InputError naming the field (study.participants, study.repetitions), the value and the rule.
  void validate() const;
};

/// The protocol's constants (docs/runtime.md "Simulated operator and study").
inline constexpr double kStudyDistance = 0.3;           ///< m from the centre of mass to the start TCP
inline constexpr double kCalibratedOperatorSpeed = 0.0272;  ///< m/s: v_max's centre (manual, undistorted -> 8.8 s)
/// The human-like operator's two calibrated constants (manual, undistorted -> 8.8 s and 0.8 m).
inline constexpr double kHumanFittsSlope = 0.2;    ///< s/bit
inline constexpr double kHumanDirectionSd = 0.48;  ///< sd of a submovement's direction error (per axis)
inline constexpr int kStudyPlacements = 3;
inline constexpr int kStudyMappings = 2;
inline constexpr int kStudyConditions = 3;

/// Start placements of the TCP at kStudyDistance from the centre of mass: easy straight ahead of the
/// hand (z_hand = -x), medium in the same horizontal plane 60 deg to the side, difficult 60 deg to
/// the side and higher (0.4 up per unit horizontally); unit directions, easy, medium, difficult.
[[nodiscard]] const std::array<Eigen::Vector3d, kStudyPlacements>& studyPlacementDirections();
/// The hand orientation at the start of every trial: z_hand along -x (towards the object from the
/// easy placement).
[[nodiscard]] Eigen::Quaterniond studyStartOrientation();
/// Mappings (undistorted, distorted) and conditions (manual, trigger-when-near, trigger-when-far) in
/// the table's column order.
[[nodiscard]] const std::array<Mapping, kStudyMappings>& studyMappings();
[[nodiscard]] const std::array<Condition, kStudyConditions>& studyConditions();
/// The fixture zones of every study trial: the paper's d1 = 0.10, d2 = 0.03, d3 = 0.12 m.
[[nodiscard]] fixture::FixtureConfig studyZones(const map::GraspMap& map);

/// The paper's measures, in the order of its Table I.
enum class StudyMeasure : std::uint8_t { TimeToComplete, PathLength, SuccessRate };
/// The paper's Table I mean for a measure, mapping and condition (the reference for trends).
[[nodiscard]] double paperTableI(StudyMeasure measure, Mapping mapping, Condition condition);

/// One simulated participant, drawn from the seed's generator: speed, reaction delay and noise
/// around the calibrated operator model.
[[nodiscard]] OperatorModel drawParticipant(SplitMix64& prng);
/// One human-like participant around `centre`: Fitts' slope x exp(0.2 N), gain sd x exp(0.15 N),
/// reaction time 0.25 + 0.03 N s clamped to [0.15, 0.4] s (three draws, in that order).
[[nodiscard]] HumanOperatorModel drawHumanParticipant(SplitMix64& prng, const HumanOperatorModel& centre);

/// One trial as run: who, where, under what, its operator seed and its metrics.
struct StudyTrial {
  int participant = 0;
  int placement = 0;  ///< index into studyPlacementDirections()
  int repetition = 0;
  Mapping mapping = Mapping::Undistorted;
  Condition condition = Condition::Manual;
  std::uint64_t operator_seed = 0;
  Eigen::Vector3d start = Eigen::Vector3d::Zero();  ///< TCP at the start (object frame, m)
  Metrics metrics;
};

/// The outcomes of one (mapping, condition) cell.
struct StudyCell {
  std::vector<double> ttc, path, success;   ///< per participant: mean s, mean m, % of trials
  std::vector<double> collisions, contact;  ///< per participant: blocked steps per trial; % of trials with contact
  double first_contact_sum = 0.0;           ///< s, over all trials with contact
  int first_contact_n = 0;
  int trials = 0;
  int arm_failures = 0;            ///< trials that failed because the arm cannot reach the target (or start)
  std::int64_t arm_blocked = 0;    ///< 100 Hz checks at which the arm could not follow the hand
  std::int64_t arm_retargets = 0;  ///< targets dropped because the arm could not follow (Metrics::arm_retargets)
};

struct StudyResult {
  StudyOptions options;
  std::array<std::array<StudyCell, kStudyConditions>, kStudyMappings> cells;  ///< [mapping][condition]
  std::size_t trials = 0;
};

/// Called after each trial (in run order); for tests and progress.
using StudyObserver = std::function<void(const StudyTrial&)>;

/// Runs the whole protocol: for each participant (drawn in order), each mapping, condition,
/// placement and repetition one trial of sim::simulate; participants x 2 x 3 x 3 x repetitions
/// trials in all. Deterministic for a seed.
[[nodiscard]] StudyResult runStudy(const map::GraspMap& map, const StudyOptions& options,
                                   const StudyObserver& observer = {});

/// The table in the paper's layout (mean (sd) over participants) and the contact measures beyond it.
[[nodiscard]] std::string studyTable(const StudyResult& result);
/// study.csv: measure,mapping,condition,mean,sd,paper_mean.
[[nodiscard]] std::string studyCsv(const StudyResult& result);
/// study.json: map name, options and one row per measure, mapping and condition.
[[nodiscard]] json::Value studyJson(const StudyResult& result, const std::string& map_name);

}  // namespace graspmap::sim

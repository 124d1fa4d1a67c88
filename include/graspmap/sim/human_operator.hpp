#pragma once
/// A human-like simulated operator for the study (docs/study.md, "The human-like operator"): the
/// command is a sequence of discrete aimed submovements planned from a delayed view, as in people's
/// aimed movements (Woodworth 1899; Meyer et al. 1988, the stochastic optimised-submovement
/// model), each with a duration from Fitts' law (Fitts 1954), a minimum-jerk speed profile (Flash &
/// Hogan 1985) and an endpoint error proportional to its amplitude (over- and undershoot along it,
/// a direction error across it); the next submovement is planned one reaction time after the last
/// one ended, from where the hand is then seen. Light: Eigen and core only. Object frame, SI units.

#include <Eigen/Core>
#include <cstdint>

#include "graspmap/sim/sim.hpp"

namespace graspmap::sim {

/// The operator works in two phases. (1) Target acquisition: submovements towards the pre-grasp
/// point, `standoff` m outside a sphere of `object_radius` about the goal, on the side `palm_side`
/// (manual: the side the palm faces the object from, since the user cannot turn the hand) or on
/// the side the hand is seen on (zero: assisted, the fixture turns the hand); a straight way that
/// would hit that sphere goes by a via point around it. (2) With `align` (manual): fine alignment
/// at the pre-grasp point, corrective submovements until the seen TCP is within `align_tolerance`
/// of it, and the trigger is pressed only then and only when the object was seen green. Without
/// `align` it holds the hand and presses as soon as the object was seen green. "Seen" is
/// `reaction_time` s ago, with an error drawn at each plan (`perception_sd` per axis, plus
/// `depth_sd` + `depth_relative` x distance to the subgoal along the line of sight `view_axis`).
/// When the hand is seen stopped against the object the submovement is given up and the next one
/// pulls the hand `back_off` m straight back. Submovements shorter than `homing_radius` are
/// steered by the delayed view (online correction); 0 (the default) steers none.
struct HumanOperatorModel {
  double reaction_time = 0.25;   ///< s: visual feedback delay, pause before a correction, press delay
  double fitts_a = 0.2;          ///< s: Fitts' intercept
  double fitts_b = 0.2;          ///< s/bit: Fitts' slope (calibrated, study.hpp)
  double fitts_w = 0.01;         ///< m: the effective target width of the index of difficulty
  double gain = 1.0;             ///< planned length / seen distance (mean)
  double gain_sd = 0.3;          ///< sd of that gain per submovement (over- and undershoot)
  double direction_sd = 0.48;    ///< sd per axis of the error across the movement, x its length (calibrated)
  double perception_sd = 0.002;  ///< m per axis: error of the seen TCP position at a plan
  double depth_sd = 0.0;         ///< m: further error along the line of sight
  double depth_relative = 0.0;   ///< further error along the line of sight per m to the subgoal
  Eigen::Vector3d view_axis = Eigen::Vector3d::UnitX();  ///< unit: the line of sight
  double object_radius = 0.04;                           ///< m: the object's size as the operator sees it
  double standoff = 0.04;                                ///< m between that sphere and the pre-grasp TCP
  double back_off = 0.02;  ///< m the hand is pulled back after it was seen stopped at contact
  Eigen::Vector3d palm_side = Eigen::Vector3d::Zero();  ///< unit, or zero: the side the hand is seen on
  bool align = false;                                   ///< fine alignment before pressing (manual)
  double align_tolerance = 0.01;                        ///< m: the seen error that ends the fine alignment
  double homing_radius = 0.0;                           ///< m: submovements shorter than this are steered by the view
  double press_time = 0.1;                              ///< s the trigger button is held
  std::uint64_t seed = 1;
  /// Throws InputError naming the field (operator.fitts_a, ...), the value and the rule.
  void validate() const;
};

/// Fitts' law: a + b log2(1 + A / W) for a submovement of amplitude A (m), in s.
[[nodiscard]] double fittsDuration(const HumanOperatorModel& model, double amplitude);

/// The minimum-jerk speed of a point-to-point movement of length A in time T at the normalised
/// time s in [0, 1]: 30 s^2 (1 - s)^2 A / T (its peak, at s = 1/2, is 1.875 A / T); 0 outside.
[[nodiscard]] double minimumJerkSpeed(double s, double amplitude, double duration);

/// The operator for one trial towards `goal` (the object's centre of mass), deterministic for
/// model.seed. It commands velocities (the SpaceMouse is a rate control): the minimum-jerk
/// velocity of each planned displacement.
[[nodiscard]] Operator makeHumanOperator(const HumanOperatorModel& model, const Eigen::Vector3d& goal);

}  // namespace graspmap::sim

#include "graspmap/sim/human_operator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "graspmap/core/error.hpp"
#include "graspmap/sim/study.hpp"
#include "test_helpers.hpp"

using namespace graspmap;

namespace {

/// Drives an operator in free space (the hand goes where it is commanded, 1 kHz, never green, never
/// blocked) for `seconds` from p0; the commands, one per step.
std::vector<Eigen::Vector3d> drive(const sim::Operator& op, Eigen::Vector3d p, double seconds) {
  std::vector<Eigen::Vector3d> v;
  const double dt = 0.001;
  for (int k = 0; k * dt <= seconds; ++k) {
    const auto [cmd, press] = op(sim::OperatorInput{k * dt, p, false, false});
    EXPECT_FALSE(press);  // never green: never pressed
    v.push_back(cmd);
    p += dt * cmd;
  }
  return v;
}

/// A noise-free operator: every submovement lands on its subgoal.
sim::HumanOperatorModel exactOperator() {
  sim::HumanOperatorModel m;
  m.gain_sd = 0.0;
  m.direction_sd = 0.0;
  m.perception_sd = 0.0;
  return m;
}

}  // namespace

TEST(Sim, HumanOperatorIsDeterministicForItsSeed) {
  sim::HumanOperatorModel m = sim::calibratedHumanOperator();  // all of its noise
  m.seed = 7;
  const Eigen::Vector3d goal(0, 0, 0), start(0.3, 0, 0);
  const auto a = drive(sim::makeHumanOperator(m, goal), start, 5.0);
  const auto b = drive(sim::makeHumanOperator(m, goal), start, 5.0);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) ASSERT_EQ(a[k], b[k]) << "step " << k;
  m.seed = 8;
  const auto c = drive(sim::makeHumanOperator(m, goal), start, 5.0);
  double differ = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) differ = std::max(differ, (a[k] - c[k]).norm());
  EXPECT_GT(differ, 0.01);  // m/s: another seed, other submovements
}

TEST(Sim, FittsDurationIsAPlusBTimesLog2OfOnePlusAOverW) {
  sim::HumanOperatorModel m;
  m.fitts_a = 0.2;
  m.fitts_b = 0.2;
  m.fitts_w = 0.01;
  EXPECT_DOUBLE_EQ(sim::fittsDuration(m, 0.0), 0.2);
  EXPECT_NEAR(sim::fittsDuration(m, 0.01), 0.4, 1e-15);  // 1 bit
  EXPECT_NEAR(sim::fittsDuration(m, 0.07), 0.8, 1e-15);  // 3 bits
  EXPECT_NEAR(sim::fittsDuration(m, 0.15), 1.0, 1e-15);  // 4 bits
}

TEST(Sim, MinimumJerkSpeedPeaksAt1875DOverTAndCoversTheDistance) {
  const double D = 0.22, T = 1.1;
  EXPECT_DOUBLE_EQ(sim::minimumJerkSpeed(0.5, D, T), 1.875 * D / T);
  EXPECT_EQ(sim::minimumJerkSpeed(0.0, D, T), 0.0);
  EXPECT_EQ(sim::minimumJerkSpeed(1.0, D, T), 0.0);
  EXPECT_EQ(sim::minimumJerkSpeed(-0.1, D, T), 0.0);
  EXPECT_EQ(sim::minimumJerkSpeed(1.1, D, T), 0.0);
  double peak = 0.0, covered = 0.0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    const double v = sim::minimumJerkSpeed((i + 0.5) / n, D, T);
    peak = std::max(peak, v);
    covered += v * T / n;
  }
  EXPECT_NEAR(covered, D, 1e-9);
  EXPECT_NEAR(peak, 1.875 * D / T, 1e-9);
}

TEST(Sim, HumanSubmovementIsAMinimumJerkMoveAfterTheReactionTime) {
  // Noise-free, from 0.3 m straight out on +x: the first submovement goes to the pre-grasp point
  // 0.04 + 0.04 m from the goal, D = 0.22 m, in T = 0.2 + 0.2 log2(1 + 22) s, along -x.
  const sim::HumanOperatorModel m = exactOperator();
  const Eigen::Vector3d start(0.3, 0, 0);
  const auto v = drive(sim::makeHumanOperator(m, Eigen::Vector3d::Zero()), start, 3.0);
  const double D = 0.22, T = sim::fittsDuration(m, D);
  EXPECT_NEAR(T, 0.2 + 0.2 * std::log2(23.0), 1e-15);
  double peak = 0.0, covered = 0.0;
  int first = -1, last = -1;
  for (int k = 0; k < static_cast<int>(v.size()); ++k) {
    if (v[k].norm() == 0.0) continue;
    if (first < 0) first = k;
    last = k;
    peak = std::max(peak, v[k].norm());
    covered += 0.001 * v[k].norm();
    EXPECT_NEAR(v[k].normalized().x(), -1.0, 1e-12) << "step " << k;
  }
  EXPECT_EQ(first, 251);  // nothing during the reaction time (0.25 s; speed 0 at the move's start)
  EXPECT_NEAR((last - 250) * 0.001, T, 0.002);
  EXPECT_NEAR(peak, 1.875 * D / T, 1e-5);  // closed form of the minimum-jerk peak
  EXPECT_NEAR(covered, D, 1e-6);
  // It lands on the aim: no correction follows.
  for (int k = last + 1; k < static_cast<int>(v.size()); ++k) ASSERT_EQ(v[k].norm(), 0.0) << "step " << k;
}

TEST(Sim, HumanOperatorGoesAroundTheObjectToThePalmSide) {
  // The palm side is +x; from -x the straight way would cross the object: it goes by a via point.
  sim::HumanOperatorModel m = exactOperator();
  m.palm_side = Eigen::Vector3d::UnitX();
  Eigen::Vector3d p(-0.3, 0, 0);
  const auto op = sim::makeHumanOperator(m, Eigen::Vector3d::Zero());
  double closest = 1.0;
  for (int k = 0; k <= 15000; ++k) {
    const auto [cmd, press] = op(sim::OperatorInput{k * 0.001, p, false, false});
    p += 0.001 * cmd;
    closest = std::min(closest, p.norm());
  }
  EXPECT_LT((p - Eigen::Vector3d(0.08, 0, 0)).norm(), 1e-3) << p.transpose();
  EXPECT_GE(closest, 0.08 - 1e-9);  // never inside the pre-grasp sphere
}

TEST(Sim, HumanOperatorPressesWhenAlignedAndSeenGreenAndBacksOffAfterContact) {
  sim::HumanOperatorModel m = exactOperator();
  m.align = true;
  m.palm_side = Eigen::Vector3d::UnitX();
  // At the pre-grasp point and green: the press comes one reaction time after green is shown.
  auto op = sim::makeHumanOperator(m, Eigen::Vector3d::Zero());
  const Eigen::Vector3d aim(0.08, 0, 0);
  double pressed_at = -1.0;
  for (int k = 0; k <= 1000 && pressed_at < 0; ++k) {
    const auto [cmd, press] = op(sim::OperatorInput{k * 0.001, aim, true, false});
    EXPECT_EQ(cmd.norm(), 0.0);
    if (press) pressed_at = k * 0.001;
  }
  EXPECT_NEAR(pressed_at, 0.25, 1e-9);
  // Aligned but never green: no press. Stopped at contact while moving: it pulls back, away from
  // the goal, one reaction time after the stop.
  op = sim::makeHumanOperator(m, Eigen::Vector3d::Zero());
  Eigen::Vector3d p(0.3, 0, 0);
  bool backed = false;
  for (int k = 0; k <= 4000; ++k) {
    const double t = k * 0.001;
    const bool blocked = t >= 0.6 && t < 0.601;  // one step stopped at contact
    const auto [cmd, press] = op(sim::OperatorInput{t, p, false, blocked});
    EXPECT_FALSE(press);
    if (t > 0.85 && t < 0.9 && cmd.x() > 0.0) backed = true;  // moving out (+x), away from the goal
    if (!blocked) p += 0.001 * cmd;
  }
  EXPECT_TRUE(backed);
}

TEST(Sim, HumanOperatorFieldsOutsideTheirRangeNameTheFieldValueAndRule) {
  sim::HumanOperatorModel m;
  EXPECT_NO_THROW(m.validate());
  m.fitts_b = -1;
  EXPECT_THROW_MSG(m.validate(), InputError, "operator.fitts_b = -1: must be in [0, 10]");
  m = {};
  m.palm_side = {1, 1, 0};
  EXPECT_THROW_MSG(m.validate(), InputError, "operator.palm_side = (1, 1, 0): must be a unit vector or zero");
  m = {};
  m.view_axis = Eigen::Vector3d::Zero();
  EXPECT_THROW_MSG((void)sim::makeHumanOperator(m, Eigen::Vector3d::Zero()), InputError,
                   "operator.view_axis = (0, 0, 0): must be a unit vector");
}

TEST(Sim, Eq12FixedReadingIsOneLinearMatrixPushingAwayFromTheStart) {
  const Eigen::Vector3d to_goal(-0.3, 0.1, -0.2);
  const Eigen::Matrix3d M = sim::fixedDistortion(to_goal);
  EXPECT_EQ(M.diagonal(), Eigen::Vector3d::Ones());
  // A command straight at the goal: every off-diagonal term pushes away from it on its axis.
  const Eigen::Vector3d v = to_goal;
  for (int i = 0; i < 3; ++i) {
    const double added = (M * v)[i] - v[i];
    EXPECT_LT(added * to_goal[i], 0.0) << "axis " << i;
  }
  EXPECT_NEAR(std::abs(M(0, 1)), 0.3, 1e-15);
  // Linear: the reversed command is pushed the other way (the per-command reading pushes it away too).
  EXPECT_EQ(M * (-v), -(M * v));
  EXPECT_NE(sim::distort(-v, to_goal), -sim::distort(v, to_goal));
}

TEST(Study, HumanParticipantsVaryAroundTheCalibratedCentre) {
  const sim::HumanOperatorModel c = sim::calibratedHumanOperator();
  EXPECT_EQ(c.fitts_b, sim::kHumanFittsSlope);
  EXPECT_EQ(c.direction_sd, sim::kHumanDirectionSd);
  EXPECT_EQ(sim::kHumanFittsSlope, 0.2);
  EXPECT_EQ(sim::kHumanDirectionSd, 0.48);
  SplitMix64 prng(3);
  std::vector<double> b, rt;
  for (int i = 0; i < 4001; ++i) {
    const sim::HumanOperatorModel m = sim::drawHumanParticipant(prng, c);
    EXPECT_GE(m.reaction_time, 0.15);
    EXPECT_LE(m.reaction_time, 0.4);
    EXPECT_EQ(m.direction_sd, c.direction_sd);
    b.push_back(m.fitts_b);
    rt.push_back(m.reaction_time);
  }
  std::nth_element(b.begin(), b.begin() + 2000, b.end());
  std::nth_element(rt.begin(), rt.begin() + 2000, rt.end());
  EXPECT_NEAR(b[2000], 0.2, 0.2 * 0.02);  // Fitts' slope x exp(0.2 N): median at the centre
  EXPECT_NEAR(rt[2000], 0.25, 0.003);     // 0.25 + 0.03 N s
}

namespace {

const map::GraspMap& fullStudyMap() {
  static const map::GraspMap m = map::loadMap(test::sourceDir() + "/maps/cylinder_study.gmap");
  return m;
}

double cellMean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

}  // namespace

TEST(Study, HumanOperatorIsCalibratedOnTheManualUndistortedCell) {
  // The protocol (18 participants, 2 repetitions, seed 1) on the study map: the one cell fitted
  // (docs/study.md, "Calibration") within 10 % of the paper's 8.8 s and 0.8 m, at the documented values.
  sim::StudyOptions o;
  o.op = sim::StudyOperator::Human;
  const sim::StudyResult r = sim::runStudy(fullStudyMap(), o);
  const sim::StudyCell& cell = r.cells[0][0];  // undistorted, manual
  const double ttc = cellMean(cell.ttc), path = cellMean(cell.path), success = cellMean(cell.success);
  EXPECT_NEAR(ttc, 8.8, 0.88);
  EXPECT_NEAR(path, 0.8, 0.08);
  EXPECT_NEAR(ttc, 8.79, 0.02);
  EXPECT_NEAR(path, 0.790, 0.002);
  EXPECT_NEAR(success, 100.0 * 107 / 108, 1e-9);  // one trial ran out of time (paper: 99.1 %)
  // The per-command reading of Eq. 12 (the default) makes the distorted manual cell diverge
  // (docs/study.md): most of its trials run out of time.
  EXPECT_LT(cellMean(r.cells[1][0].success), 20.0);
}

TEST(Study, HumanOperatorWithTheFixedDistortionPredictsTheDistortedCells) {
  sim::StudyOptions o;
  o.op = sim::StudyOperator::Human;
  o.distortion = sim::DistortionReading::Fixed;
  const sim::StudyResult r = sim::runStudy(fullStudyMap(), o);
  EXPECT_NEAR(cellMean(r.cells[0][0].ttc), 8.79, 0.02);  // the undistorted cells do not depend on it
  const sim::StudyCell& manual = r.cells[1][0];
  EXPECT_NEAR(cellMean(manual.ttc), 10.5, 0.05);    // paper 9.4 s
  EXPECT_NEAR(cellMean(manual.path), 1.10, 0.005);  // paper 0.9 m
  EXPECT_GE(cellMean(manual.success), 95.0);        // paper 100 %
  // Assistance shortens the time in both mappings, trigger-when-far most (paper's ordering).
  for (int mi = 0; mi < 2; ++mi) {
    EXPECT_LT(cellMean(r.cells[mi][1].ttc), cellMean(r.cells[mi][0].ttc));
    EXPECT_LT(cellMean(r.cells[mi][2].ttc), cellMean(r.cells[mi][1].ttc));
    EXPECT_LT(cellMean(r.cells[mi][2].path), cellMean(r.cells[mi][0].path));
  }
}

TEST(Study, SimpleOperatorIsTheDefaultAndUnchanged) {
  EXPECT_EQ(sim::StudyOptions{}.op, sim::StudyOperator::Simple);
  EXPECT_EQ(sim::StudyOptions{}.distortion, sim::DistortionReading::PerCommand);
  const map::GraspMap m = map::loadMap(test::sourceDir() + "/maps/cylinder_study_coarse.gmap");
  sim::StudyOptions o{2, 1, 5, {}};
  o.op = sim::StudyOperator::Simple;
  const sim::StudyResult r = sim::runStudy(m, o);
  // The means of the study before the human-like operator existed (graspmap study, this map,
  // --participants 2 --repetitions 1 --seed 5 at 8662255).
  EXPECT_DOUBLE_EQ(cellMean(r.cells[0][0].ttc), 8.950333333333333);
  EXPECT_DOUBLE_EQ(cellMean(r.cells[0][1].ttc), 10.381666666666666);
  // Trigger-when-far since the buffer-zone trigger (d_msr <= d1 + d2, issue 32): 6.442166666666667
  // with the surface reading of 0.13 m, which fired earlier.
  EXPECT_DOUBLE_EQ(cellMean(r.cells[0][2].ttc), 7.9315);
  EXPECT_DOUBLE_EQ(cellMean(r.cells[1][0].ttc), 11.253666666666666);
  EXPECT_DOUBLE_EQ(cellMean(r.cells[1][0].path), 0.2954218009587434);
  EXPECT_EQ(sim::studyTable(r), sim::studyTable(sim::runStudy(m, {2, 1, 5, {}})));
}

#include "graspmap/sim/study.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numbers>
#include <set>
#include <sstream>
#include <tuple>

#include "csv_strict.hpp"
#include "eigen_testing.hpp"
#include "graspmap/core/error.hpp"
#include "graspmap/sim/study_stats.hpp"
#include "test_helpers.hpp"

using namespace graspmap;

namespace {

const map::GraspMap& studyMap() {
  static const map::GraspMap m = map::loadMap(test::sourceDir() + "/maps/cylinder_study_coarse.gmap");
  return m;
}

struct Recorded {
  sim::StudyResult result;
  std::vector<sim::StudyTrial> trials;
};

Recorded record(const sim::StudyOptions& o) {
  Recorded r;
  r.result = sim::runStudy(studyMap(), o, [&](const sim::StudyTrial& t) { r.trials.push_back(t); });
  return r;
}

}  // namespace

TEST(Study, RunsOneTrialPerParticipantMappingConditionPlacementAndRepetition) {
  const sim::StudyOptions o{3, 2, 7, {}};
  const Recorded r = record(o);
  const std::size_t expected = 3u * 2u * 3u * 3u * 2u;
  EXPECT_EQ(r.trials.size(), expected);
  EXPECT_EQ(r.result.trials, expected);
  // Every (participant, mapping, condition, placement) has exactly `repetitions` trials, 0..R-1.
  std::map<std::tuple<int, int, int, int>, std::set<int>> reps;
  for (const auto& t : r.trials) {
    reps[{t.participant, static_cast<int>(t.mapping), static_cast<int>(t.condition), t.placement}].insert(t.repetition);
  }
  EXPECT_EQ(reps.size(), 3u * 2u * 3u * 3u);
  for (const auto& [key, set] : reps) EXPECT_EQ(set, (std::set<int>{0, 1}));
  // One per-participant mean per cell.
  for (const auto& row : r.result.cells)
    for (const auto& cell : row) {
      EXPECT_EQ(cell.ttc.size(), 3u);
      EXPECT_EQ(cell.path.size(), 3u);
      EXPECT_EQ(cell.success.size(), 3u);
      EXPECT_EQ(cell.collisions.size(), 3u);
      EXPECT_EQ(cell.contact.size(), 3u);
    }
}

TEST(Study, TrialsStartAtThreeTenthsOfAMetreInTheThreePlacements) {
  const Recorded r = record({1, 1, 1, {}});
  const Eigen::Vector3d c = studyMap().object.center_of_mass;
  for (const auto& t : r.trials) {
    EXPECT_NEAR((t.start - c).norm(), 0.3, 1e-12);
    EXPECT_EIGEN_NEAR(t.start, c + 0.3 * sim::studyPlacementDirections()[t.placement], 1e-15);
  }
  const auto& d = sim::studyPlacementDirections();
  // Easy: straight ahead of the hand, whose z axis points along -x at the start.
  EXPECT_EIGEN_NEAR(d[0], Eigen::Vector3d::UnitX(), 1e-15);
  EXPECT_EIGEN_NEAR(sim::studyStartOrientation() * Eigen::Vector3d::UnitZ(), -Eigen::Vector3d::UnitX(), 1e-15);
  // Medium: same horizontal plane, 60 deg to the side.
  EXPECT_NEAR(d[1].z(), 0.0, 1e-15);
  EXPECT_NEAR(std::acos(d[1].dot(d[0])), std::numbers::pi / 3, 1e-12);
  // Difficult: the medium azimuth, higher (0.12 m at 0.3 m before normalising).
  EXPECT_GT(d[2].z(), 0.0);
  EXPECT_NEAR(std::atan2(d[2].y(), d[2].x()), std::numbers::pi / 3, 1e-12);
  EXPECT_NEAR(d[2].z() / std::hypot(d[2].x(), d[2].y()), 0.4, 1e-12);
  for (const auto& v : d) EXPECT_NEAR(v.norm(), 1.0, 1e-15);
}

TEST(Study, EveryTrialHasItsOwnOperatorSeedDrawnFromTheStudySeed) {
  const Recorded a = record({2, 2, 11, {}});
  std::set<std::uint64_t> seeds;
  for (const auto& t : a.trials) seeds.insert(t.operator_seed);
  EXPECT_EQ(seeds.size(), a.trials.size());
  // The generator's order: per participant its three parameters, then one seed per trial.
  SplitMix64 prng(11);
  std::size_t k = 0;
  for (int p = 0; p < 2; ++p) {
    (void)sim::drawParticipant(prng);
    for (int n = 0; n < 2 * 3 * 3 * 2; ++n, ++k) {
      ASSERT_LT(k, a.trials.size());
      EXPECT_EQ(a.trials[k].participant, p);
      EXPECT_EQ(a.trials[k].operator_seed, prng.next()) << "trial " << k;
    }
  }
  const Recorded b = record({2, 2, 12, {}});
  EXPECT_NE(a.trials.front().operator_seed, b.trials.front().operator_seed);
}

TEST(Study, TheSameSeedGivesTheSameTableCsvAndJson) {
  const sim::StudyResult a = sim::runStudy(studyMap(), {2, 1, 5, {}});
  const sim::StudyResult b = sim::runStudy(studyMap(), {2, 1, 5, {}});
  const sim::StudyResult c = sim::runStudy(studyMap(), {2, 1, 6, {}});
  EXPECT_EQ(sim::studyTable(a), sim::studyTable(b));
  EXPECT_EQ(sim::studyCsv(a), sim::studyCsv(b));
  EXPECT_EQ(sim::studyJson(a, "m").dump(2), sim::studyJson(b, "m").dump(2));
  EXPECT_NE(sim::studyCsv(a), sim::studyCsv(c));
}

TEST(Study, ParticipantsVaryAroundTheCalibratedOperator) {
  SplitMix64 prng(3);
  std::vector<double> v;
  for (int i = 0; i < 4001; ++i) {
    const sim::OperatorModel m = sim::drawParticipant(prng);
    EXPECT_GE(m.delay, 0.1);
    EXPECT_GE(m.noise, 0.0);
    EXPECT_GT(m.v_max, 0.0);
    v.push_back(m.v_max);
  }
  // v_max = 0.0272 exp(0.15 N): its median is the calibrated speed.
  std::nth_element(v.begin(), v.begin() + 2000, v.end());
  EXPECT_NEAR(v[2000], sim::kCalibratedOperatorSpeed, 0.0272 * 0.01);
  EXPECT_EQ(sim::kCalibratedOperatorSpeed, 0.0272);
}

TEST(Study, TableIHoldsThePapersMeans) {
  using M = sim::StudyMeasure;
  using sim::Condition;
  using sim::Mapping;
  EXPECT_EQ(sim::paperTableI(M::TimeToComplete, Mapping::Undistorted, Condition::Manual), 8.8);
  EXPECT_EQ(sim::paperTableI(M::TimeToComplete, Mapping::Distorted, Condition::Manual), 9.4);
  EXPECT_EQ(sim::paperTableI(M::TimeToComplete, Mapping::Undistorted, Condition::TriggerWhenFar), 6.7);
  EXPECT_EQ(sim::paperTableI(M::PathLength, Mapping::Distorted, Condition::Manual), 0.9);
  EXPECT_EQ(sim::paperTableI(M::SuccessRate, Mapping::Undistorted, Condition::Manual), 99.1);
  EXPECT_EQ(sim::paperTableI(M::SuccessRate, Mapping::Distorted, Condition::TriggerWhenNear), 94.4);
  // The CSV's paper_mean column carries them for the paper's measures and is empty for the others.
  const std::string csv = sim::studyCsv(sim::runStudy(studyMap(), {1, 1, 1, {}}));
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "measure,mapping,condition,mean,sd,paper_mean");
  int rows = 0, with_paper = 0;
  while (std::getline(in, line)) {
    ++rows;
    if (line.back() != ',') ++with_paper;
  }
  EXPECT_EQ(rows, 36);
  EXPECT_EQ(with_paper, 18);
  EXPECT_NE(csv.find("\"Time to Complete, TTC [s]\",distorted,Trigger-when-far,"), std::string::npos) << csv;
}

TEST(Study, CsvIsRfc4180WithSixFieldsInEveryRow) {
  // The measure names hold commas ("Time to Complete, TTC [s]"): quoted, every row has the header's
  // six fields (unquoted they gave 7), and the names read back as written.
  const auto rows = test::parseCsvStrict(sim::studyCsv(sim::runStudy(studyMap(), {2, 1, 4, {}})));
  ASSERT_EQ(rows.size(), 37u);
  for (std::size_t k = 0; k < rows.size(); ++k) EXPECT_EQ(rows[k].size(), 6u) << "row " << k;
  EXPECT_EQ(rows[1][0], "Time to Complete, TTC [s]");
  EXPECT_EQ(rows[1][1], "undistorted");
  EXPECT_EQ(rows[1][2], "Manual");
  EXPECT_DOUBLE_EQ(std::stod(rows[1][5]), 8.8);
  EXPECT_EQ(rows[36][0], "First contact time [s]");
  EXPECT_EQ(rows[36][5], "");
}

TEST(Study, TableHasThePapersLayoutAndTheContactMeasures) {
  const std::string t = sim::studyTable(sim::runStudy(studyMap(), {1, 1, 1, {}}));
  EXPECT_EQ(std::count(t.begin(), t.end(), '\n'), 8);
  for (const char* s : {"| Undistorted", "| Distorted", "Trigger-when-near", "Time to Complete, TTC [s]",
                        "Translational Movement [m]", "Task Success Rate [%]", "Blocked steps per trial",
                        "Trials with contact [%]", "First contact time [s]"}) {
    EXPECT_NE(t.find(s), std::string::npos) << s << "\n" << t;
  }
}

TEST(Study, OptionsOutsideTheirRangeNameTheFieldValueAndRule) {
  EXPECT_THROW_MSG((sim::StudyOptions{0, 4, 1, {}}.validate()), InputError,
                   "study.participants = 0: must be in [1, 1000]");
  EXPECT_THROW_MSG((sim::StudyOptions{1001, 4, 1, {}}.validate()), InputError, "study.participants = 1001");
  EXPECT_THROW_MSG((sim::StudyOptions{18, 0, 1, {}}.validate()), InputError,
                   "study.repetitions = 0: must be in [1, 100]");
  EXPECT_THROW_MSG((sim::StudyOptions{18, 101, 1, {}}.validate()), InputError, "study.repetitions = 101");
  EXPECT_THROW_MSG((void)sim::runStudy(studyMap(), {0, 1, 1, {}}), InputError, "study.participants = 0");
  EXPECT_NO_THROW(sim::StudyOptions{}.validate());
  EXPECT_EQ(sim::StudyOptions{}.participants, 18);  // the paper's protocol
  EXPECT_EQ(sim::StudyOptions{}.repetitions, 2);    // 18 x 3 x 2 = 108 trials per cell (99.1 % = 107/108)
}

TEST(Study, PerParticipantRowsAreTheParticipantsMeansOverTheirTrials) {
  const sim::StudyOptions o{3, 1, 11, {}};
  const Recorded r = record(o);
  // Independently of the cells: each participant's mean over the trials the observer saw.
  std::map<std::tuple<int, int, int>, std::array<double, 4>> sums;  // ttc, path, successes, trials
  for (const auto& t : r.trials) {
    auto& s = sums[{t.participant, static_cast<int>(t.mapping), static_cast<int>(t.condition)}];
    s[0] += t.metrics.time_to_complete;
    s[1] += t.metrics.path_length;
    s[2] += t.metrics.success ? 1 : 0;
    s[3] += 1;
  }
  const auto rows = test::parseCsvStrict(sim::studyParticipantsCsv(r.result));
  ASSERT_EQ(rows.size(), 1u + 3u * 2u * 3u);
  EXPECT_EQ(rows[0], (std::vector<std::string>{"participant", "mapping", "condition", "trials", "ttc_s", "path_m",
                                               "success_pct", "blocked_steps_per_trial", "contact_pct"}));
  const std::map<std::string, int> conditions{{"manual", 0}, {"trigger-when-near", 1}, {"trigger-when-far", 2}};
  for (std::size_t k = 1; k < rows.size(); ++k) {
    ASSERT_EQ(rows[k].size(), rows[0].size()) << "row " << k;
    const int mapping = rows[k][1] == "undistorted" ? 0 : 1;
    const auto& s = sums.at({std::stoi(rows[k][0]), mapping, conditions.at(rows[k][2])});
    EXPECT_EQ(std::stoi(rows[k][3]), 3);
    EXPECT_NEAR(std::stod(rows[k][4]), s[0] / s[3], 1e-4);
    EXPECT_NEAR(std::stod(rows[k][5]), s[1] / s[3], 1e-5);
    EXPECT_NEAR(std::stod(rows[k][6]), 100.0 * s[2] / s[3], 1e-4);
  }
  const json::Value j = sim::studyParticipantsJson(r.result, "m.gmap");
  const std::string dumped = j.dump();
  EXPECT_NE(dumped.find("\"rows\""), std::string::npos);
  EXPECT_NE(dumped.find("\"tests\""), std::string::npos);
  EXPECT_NE(dumped.find("\"ttc_s\""), std::string::npos);
}

TEST(Study, ThePapersTestsAreComputedOnTheParticipantsMeans) {
  const sim::StudyOptions o{4, 1, 3, {}};
  const sim::StudyResult r = sim::runStudy(studyMap(), o);
  const std::vector<sim::StudyTest> tests = sim::studyTests(r);
  // Per measure: 2 one-way ANOVAs, 3 effects of the two-way one, 6 t-tests (none for success).
  ASSERT_EQ(tests.size(), 2u * (2 + 3 + 6) + (2 + 3));
  int with_paper = 0;
  for (const auto& t : tests) with_paper += t.paper.empty() ? 0 : 1;
  EXPECT_EQ(with_paper, 16);
  // The undistorted TTC ANOVA and manual vs trigger-when-far t-test, from the cells directly.
  const auto& u = r.cells[0];
  const sim::AnovaEffect e = sim::oneWayRepeatedMeasures({u[0].ttc, u[1].ttc, u[2].ttc}, "assistance");
  EXPECT_EQ(tests[0].test, "anova");
  EXPECT_EQ(tests[0].mapping, "undistorted");
  EXPECT_DOUBLE_EQ(tests[0].statistic, e.f);
  EXPECT_DOUBLE_EQ(tests[0].p, e.p);
  EXPECT_EQ(tests[0].df1, 2);
  EXPECT_EQ(tests[0].df2, 6);
  EXPECT_EQ(tests[0].paper, "F(2, 34) > 7.0, p < 0.005");
  EXPECT_EQ(tests[6].effect, "manual - trigger-when-far");
  EXPECT_EQ(tests[6].mapping, "undistorted");
  const sim::PairedTTest t = sim::pairedTTest(u[0].ttc, u[2].ttc);
  EXPECT_DOUBLE_EQ(tests[6].statistic, t.t);
  EXPECT_DOUBLE_EQ(tests[6].p, t.p);
  EXPECT_EQ(tests[6].paper, "t(17) = 3.79, p < 0.005");
  EXPECT_EQ(tests[6].paper_significant, 1);
  // The tests' CSV: the paper's values hold commas, quoted per RFC 4180.
  const auto rows = test::parseCsvStrict(sim::studyTestsCsv(tests));
  ASSERT_EQ(rows.size(), tests.size() + 1);
  for (const auto& row : rows) EXPECT_EQ(row.size(), 10u);
  EXPECT_EQ(rows[1][8], "F(2, 34) > 7.0, p < 0.005");
  EXPECT_NE(sim::studyTestsTable(tests).find("t(3) = "), std::string::npos);
  EXPECT_THROW_MSG((void)sim::studyTests(sim::runStudy(studyMap(), {1, 1, 3, {}})), InputError,
                   "at least two participants");
}

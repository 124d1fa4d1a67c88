#pragma once
/// The simulated study per participant and the paper's tests on it (Sec. IV-B, docs/study.md
/// "Per participant and the paper's tests"): one row per participant, mapping and condition, and
/// on those means the repeated-measures ANOVAs (assistance per control mode, as the paper; and
/// mapping x assistance) and the two-sided paired t-tests the paper's text reports, each beside the
/// paper's value.

#include <string>
#include <vector>

#include "graspmap/core/json.hpp"
#include "graspmap/sim/stats.hpp"
#include "graspmap/sim/study.hpp"

namespace graspmap::sim {

/// One of the paper's tests computed on the simulated participants' means.
struct StudyTest {
  StudyMeasure measure = StudyMeasure::TimeToComplete;
  std::string test;        ///< "anova" or "paired-t"
  std::string mapping;     ///< "undistorted", "distorted" or "both" (the two-way ANOVA)
  std::string effect;      ///< ANOVA: the effect; t-test: "manual - trigger-when-far" etc.
  double statistic = 0.0;  ///< F or t (t > 0: the first condition has the larger mean)
  int df1 = 0, df2 = 0;    ///< F(df1, df2); t(df1), df2 = 0
  double p = 0.0;
  std::string paper;           ///< the paper's report, "" when it reports none
  int paper_significant = -1;  ///< 1 significant, 0 n.s., -1 not reported
};

/// The tests in the order of the paper's text: for each measure (TTC, path, success) the one-way
/// ANOVA of assistance per mapping, the two-way mapping x assistance ANOVA (main effects and
/// interaction), then per mapping the t-tests manual vs trigger-when-near, manual vs
/// trigger-when-far and trigger-when-near vs trigger-when-far (not for the success rate: the paper
/// reports none). Needs at least two participants (throws InputError otherwise).
[[nodiscard]] std::vector<StudyTest> studyTests(const StudyResult& result);

/// The tests as a text table: the simulated F or t with df and p beside the paper's, and whether
/// the verdict at p < 0.05 is the paper's.
[[nodiscard]] std::string studyTestsTable(const std::vector<StudyTest>& tests);
/// study_tests.csv: measure,test,mapping,effect,statistic,df1,df2,p,paper,paper_significant (RFC 4180).
[[nodiscard]] std::string studyTestsCsv(const std::vector<StudyTest>& tests);

/// study_participants.csv (RFC 4180): participant,mapping,condition,trials,ttc_s,path_m,success_pct,
/// blocked_steps_per_trial,contact_pct; one row per participant, mapping and condition.
[[nodiscard]] std::string studyParticipantsCsv(const StudyResult& result);
/// study_participants.json: the map, options, the rows as in the CSV and the tests.
[[nodiscard]] json::Value studyParticipantsJson(const StudyResult& result, const std::string& map_name);

}  // namespace graspmap::sim

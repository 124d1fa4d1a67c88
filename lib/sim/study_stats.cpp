#include "graspmap/sim/study_stats.hpp"

#include <cmath>
#include <cstdio>

#include "graspmap/core/error.hpp"
#include "graspmap/core/format.hpp"

namespace graspmap::sim {

namespace {

constexpr const char* kMeasureKeys[3] = {"ttc", "path", "success"};
constexpr const char* kConditionKeys[kStudyConditions] = {"manual", "trigger-when-near", "trigger-when-far"};

/// What the paper's Sec. IV-B reports for a test (its text; "" when it reports none).
struct PaperValue {
  StudyMeasure measure;
  const char* test;
  const char* mapping;
  const char* effect;
  const char* text;
  int significant;
};

constexpr PaperValue kPaper[] = {
    {StudyMeasure::TimeToComplete, "anova", "undistorted", "assistance", "F(2, 34) > 7.0, p < 0.005", 1},
    {StudyMeasure::TimeToComplete, "anova", "distorted", "assistance", "F(2, 34) > 7.0, p < 0.005", 1},
    {StudyMeasure::TimeToComplete, "paired-t", "undistorted", "manual - trigger-when-near", "t(17) = 1.84, n.s.", 0},
    {StudyMeasure::TimeToComplete, "paired-t", "undistorted", "manual - trigger-when-far", "t(17) = 3.79, p < 0.005",
     1},
    {StudyMeasure::TimeToComplete, "paired-t", "distorted", "manual - trigger-when-near", "t(17) > 2.70, p < 0.015", 1},
    {StudyMeasure::TimeToComplete, "paired-t", "distorted", "manual - trigger-when-far", "t(17) > 2.88, p < 0.01", 1},
    {StudyMeasure::TimeToComplete, "paired-t", "distorted", "trigger-when-near - trigger-when-far",
     "t(17) = 0.45, n.s.", 0},
    {StudyMeasure::PathLength, "anova", "undistorted", "assistance", "F(2, 34) = 9.96, p < 0.001", 1},
    {StudyMeasure::PathLength, "anova", "distorted", "assistance", "F(2, 34) = 23.45, p < 0.001", 1},
    {StudyMeasure::PathLength, "paired-t", "undistorted", "manual - trigger-when-far", "t(17) > 4.96, p < 0.001", 1},
    {StudyMeasure::PathLength, "paired-t", "undistorted", "trigger-when-near - trigger-when-far",
     "|t(17)| < 1.85, n.s.", 0},
    {StudyMeasure::PathLength, "paired-t", "distorted", "manual - trigger-when-near", "t(17) = 4.38, p < 0.001", 1},
    {StudyMeasure::PathLength, "paired-t", "distorted", "manual - trigger-when-far", "t(17) > 4.96, p < 0.001", 1},
    {StudyMeasure::PathLength, "paired-t", "distorted", "trigger-when-near - trigger-when-far", "|t(17)| < 1.85, n.s.",
     0},
    {StudyMeasure::SuccessRate, "anova", "undistorted", "assistance", "F < 3.3, n.s.", 0},
    {StudyMeasure::SuccessRate, "anova", "distorted", "assistance", "F < 3.3, n.s.", 0},
};

void attachPaper(StudyTest& t) {
  for (const PaperValue& v : kPaper) {
    if (v.measure == t.measure && t.test == v.test && t.mapping == v.mapping && t.effect == v.effect) {
      t.paper = v.text;
      t.paper_significant = v.significant;
    }
  }
}

/// The per-participant means of a measure in a cell.
const std::vector<double>& values(const StudyCell& c, StudyMeasure m) {
  return m == StudyMeasure::TimeToComplete ? c.ttc : m == StudyMeasure::PathLength ? c.path : c.success;
}

StudyTest fromAnova(StudyMeasure m, const std::string& mapping, const AnovaEffect& e) {
  StudyTest t;
  t.measure = m;
  t.test = "anova";
  t.mapping = mapping;
  t.effect = e.name;
  t.statistic = e.f;
  t.df1 = e.df;
  t.df2 = e.df_error;
  t.p = e.p;
  attachPaper(t);
  return t;
}

std::string number(const char* f, double v) {
  if (std::isnan(v)) return "-";
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

std::string statisticText(const StudyTest& t) {
  char b[96];
  if (t.test == "anova") {
    std::snprintf(b, sizeof b, "F(%d, %d) = %s", t.df1, t.df2, number("%.2f", t.statistic).c_str());
  } else {
    std::snprintf(b, sizeof b, "t(%d) = %s", t.df1, number("%.2f", t.statistic).c_str());
  }
  return b;
}

}  // namespace

std::vector<StudyTest> studyTests(const StudyResult& result) {
  if (result.options.participants < 2) throw InputError("study tests: need at least two participants");
  std::vector<StudyTest> out;
  const auto& mappings = studyMappings();
  for (int mi = 0; mi < 3; ++mi) {
    const auto m = static_cast<StudyMeasure>(mi);
    std::vector<std::vector<std::vector<double>>> y(kStudyMappings);
    for (int a = 0; a < kStudyMappings; ++a) {
      for (int c = 0; c < kStudyConditions; ++c) y[a].push_back(values(result.cells[a][c], m));
      out.push_back(fromAnova(m, toString(mappings[a]), oneWayRepeatedMeasures(y[a], "assistance")));
    }
    for (const AnovaEffect& e : twoWayRepeatedMeasures(y, "mapping", "assistance"))
      out.push_back(fromAnova(m, "both", e));
    if (m == StudyMeasure::SuccessRate) continue;  // the paper reports no t-test of the success rate
    constexpr int kPairs[3][2] = {{0, 1}, {0, 2}, {1, 2}};
    for (int a = 0; a < kStudyMappings; ++a)
      for (const auto& pair : kPairs) {
        const PairedTTest r = pairedTTest(y[a][pair[0]], y[a][pair[1]]);
        StudyTest t;
        t.measure = m;
        t.test = "paired-t";
        t.mapping = toString(mappings[a]);
        t.effect = std::string(kConditionKeys[pair[0]]) + " - " + kConditionKeys[pair[1]];
        t.statistic = r.t;
        t.df1 = r.df;
        t.p = r.p;
        attachPaper(t);
        out.push_back(t);
      }
  }
  return out;
}

std::string studyTestsTable(const std::vector<StudyTest>& tests) {
  std::string s;
  char b[512];
  std::snprintf(b, sizeof b, "%-8s %-12s %-38s %-20s %-9s | %-27s %s\n", "measure", "mapping", "test", "simulated", "p",
                "paper", "same verdict (p < 0.05)");
  s += b;
  for (const StudyTest& t : tests) {
    const std::string what = (t.test == "anova" ? "ANOVA " : "t ") + t.effect;
    std::string verdict = "-";
    if (t.paper_significant >= 0 && !std::isnan(t.p))
      verdict = ((t.p < 0.05) == (t.paper_significant == 1)) ? "yes" : "no";
    const std::string p = std::isnan(t.p) ? "-" : t.p < 1e-4 ? "< 0.0001" : number("%.4f", t.p);
    std::snprintf(b, sizeof b, "%-8s %-12s %-38s %-20s %-9s | %-27s %s\n", kMeasureKeys[static_cast<int>(t.measure)],
                  t.mapping.c_str(), what.c_str(), statisticText(t).c_str(), p.c_str(),
                  t.paper.empty() ? "(not reported)" : t.paper.c_str(), verdict.c_str());
    s += b;
  }
  return s;
}

std::string studyTestsCsv(const std::vector<StudyTest>& tests) {
  std::string s = "measure,test,mapping,effect,statistic,df1,df2,p,paper,paper_significant\n";
  for (const StudyTest& t : tests) {
    char b[160];
    std::snprintf(b, sizeof b, ",%.6g,%d,%d,%.6g,", t.statistic, t.df1, t.df2, t.p);
    s += std::string(kMeasureKeys[static_cast<int>(t.measure)]) + "," + t.test + "," + csvField(t.mapping) + "," +
         csvField(t.effect) + b + csvField(t.paper) + "," +
         (t.paper_significant < 0 ? std::string() : std::to_string(t.paper_significant)) + "\n";
  }
  return s;
}

std::string studyParticipantsCsv(const StudyResult& result) {
  std::string s = "participant,mapping,condition,trials,ttc_s,path_m,success_pct,blocked_steps_per_trial,contact_pct\n";
  const int trials = kStudyPlacements * result.options.repetitions;
  for (int p = 0; p < result.options.participants; ++p)
    for (int mi = 0; mi < kStudyMappings; ++mi)
      for (int ci = 0; ci < kStudyConditions; ++ci) {
        const StudyCell& c = result.cells[mi][ci];
        const auto k = static_cast<std::size_t>(p);
        char b[256];
        std::snprintf(b, sizeof b, "%d,%s,%s,%d,%.6g,%.6g,%.6g,%.6g,%.6g\n", p, toString(studyMappings()[mi]),
                      kConditionKeys[ci], trials, c.ttc[k], c.path[k], c.success[k], c.collisions[k], c.contact[k]);
        s += b;
      }
  return s;
}

json::Value studyParticipantsJson(const StudyResult& result, const std::string& map_name) {
  json::Array rows;
  const int trials = kStudyPlacements * result.options.repetitions;
  for (int p = 0; p < result.options.participants; ++p)
    for (int mi = 0; mi < kStudyMappings; ++mi)
      for (int ci = 0; ci < kStudyConditions; ++ci) {
        const StudyCell& c = result.cells[mi][ci];
        const auto k = static_cast<std::size_t>(p);
        rows.emplace_back(json::Object{{"participant", p},
                                       {"mapping", toString(studyMappings()[mi])},
                                       {"condition", kConditionKeys[ci]},
                                       {"trials", trials},
                                       {"ttc_s", c.ttc[k]},
                                       {"path_m", c.path[k]},
                                       {"success_pct", c.success[k]},
                                       {"blocked_steps_per_trial", c.collisions[k]},
                                       {"contact_pct", c.contact[k]}});
      }
  auto finite = [](double v) { return std::isfinite(v) ? json::Value(v) : json::Value(nullptr); };
  json::Array tests;
  if (result.options.participants >= 2) {
    for (const StudyTest& t : studyTests(result)) {
      json::Object o{{"measure", kMeasureKeys[static_cast<int>(t.measure)]},
                     {"test", t.test},
                     {"mapping", t.mapping},
                     {"effect", t.effect},
                     {"statistic", finite(t.statistic)},
                     {"df1", t.df1},
                     {"df2", t.df2},
                     {"p", finite(t.p)},
                     {"paper", t.paper.empty() ? json::Value(nullptr) : json::Value(t.paper)},
                     {"paper_significant",
                      t.paper_significant < 0 ? json::Value(nullptr) : json::Value(t.paper_significant == 1)}};
      tests.emplace_back(std::move(o));
    }
  }
  return json::Object{{"map", map_name},
                      {"participants", result.options.participants},
                      {"repetitions", result.options.repetitions},
                      {"seed", static_cast<long long>(result.options.seed)},
                      {"rows", rows},
                      {"tests", tests}};
}

}  // namespace graspmap::sim

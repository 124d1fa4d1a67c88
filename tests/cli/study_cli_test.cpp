// graspmap study --per-participant (docs/study.md, "Per participant and the paper's tests"): the
// files it writes, read back by a strict RFC 4180 reader and by Python's JSON parser, against each
// other and against the protocol's counts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "../sim/csv_strict.hpp"
#include "graspmap/core/files.hpp"
#include "test_helpers.hpp"

using graspmap::test::has;
using graspmap::test::runCommand;
using graspmap::test::runTool;
using graspmap::test::sourceDir;
using graspmap::test::TempDir;

namespace {

/// The rows of study_participants.json as CSV lines (participant,mapping,condition,trials, then the
/// five measures with repr()), written by Python's strict JSON parser; "parse error" when the file
/// is not one JSON document.
std::string jsonRowsByPython(const TempDir& dir, const std::string& json_file) {
  const std::string script =
      dir.write("rows.py",
                "import json, sys\n"
                "try:\n"
                "    d = json.load(open(sys.argv[1]))\n"
                "except ValueError:\n"
                "    print('parse error')\n"
                "    sys.exit(0)\n"
                "keys = ['ttc_s', 'path_m', 'success_pct', 'blocked_steps_per_trial', 'contact_pct']\n"
                "print(d['participants'], d['repetitions'], len(d['tests']))\n"
                "for r in d['rows']:\n"
                "    print(','.join([str(r['participant']), r['mapping'], r['condition'], str(r['trials'])] +\n"
                "                   [repr(float(r[k])) for k in keys]))\n");
  const auto r = runCommand("/usr/bin/python3 " + script + " " + json_file);
  return r.exit_code == 0 ? r.out : "python failed: " + r.err;
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::size_t a = 0;
  for (std::size_t b; (b = text.find('\n', a)) != std::string::npos; a = b + 1) out.push_back(text.substr(a, b - a));
  return out;
}

}  // namespace

// The files are written, each CSV is RFC 4180 with one row per participant and cell (participants x
// 2 mappings x 3 conditions) or per test, the JSON parses and holds the same values as the CSV, and
// the tests are printed beside the paper's values.
TEST(Cli, StudyPerParticipantWritesTheRowsAndThePapersTests) {
  TempDir dir;
  const std::string map = sourceDir() + "/maps/cylinder_study_coarse.gmap";
  const int participants = 3;
  const auto r = runTool("study --map " + map + " --participants " + std::to_string(participants) +
                         " --repetitions 1 --seed 4 --per-participant -o " + dir.file("st"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* name :
       {"study.csv", "study.json", "study_participants.csv", "study_participants.json", "study_tests.csv"})
    EXPECT_TRUE(std::filesystem::exists(dir.file(std::string("st/") + name))) << name;
  // The tests on stdout, after the table, beside the paper's reports.
  EXPECT_TRUE(has(r.out, "| Undistorted")) << r.out;
  EXPECT_TRUE(has(r.out, "F(2, 34) > 7.0, p < 0.005")) << r.out;
  EXPECT_TRUE(has(r.out, "t(17) = 3.79, p < 0.005")) << r.out;
  EXPECT_TRUE(has(r.out, "t(2) = ")) << "the simulated t-tests have participants - 1 = 2 df\n" << r.out;

  const auto rows = graspmap::test::parseCsvStrict(graspmap::readFile(dir.file("st/study_participants.csv")));
  ASSERT_EQ(rows.size(), 1u + participants * 2u * 3u);
  ASSERT_EQ(rows[0].size(), 9u);
  EXPECT_EQ(rows[0][0], "participant");
  // Every (participant, mapping, condition) exactly once, 3 placements x 1 repetition each.
  std::vector<std::string> seen;
  for (std::size_t k = 1; k < rows.size(); ++k) {
    ASSERT_EQ(rows[k].size(), 9u) << "row " << k;
    seen.push_back(rows[k][0] + "/" + rows[k][1] + "/" + rows[k][2]);
    EXPECT_EQ(rows[k][3], "3") << "row " << k;
    const double success = std::stod(rows[k][6]);
    EXPECT_TRUE(success >= 0.0 && success <= 100.0) << rows[k][6];
  }
  std::sort(seen.begin(), seen.end());
  EXPECT_TRUE(std::adjacent_find(seen.begin(), seen.end()) == seen.end()) << "a cell twice";

  const std::vector<std::string> py = lines(jsonRowsByPython(dir, dir.file("st/study_participants.json")));
  ASSERT_EQ(py.size(), rows.size()) << (py.empty() ? "" : py[0]);
  EXPECT_EQ(py[0], std::to_string(participants) + " 1 27") << "27 tests: 2 x (2 + 3 + 6) + (2 + 3)";
  for (std::size_t k = 1; k < rows.size(); ++k) {
    const auto j = graspmap::test::parseCsvStrict(py[k] + "\n");
    ASSERT_EQ(j.size(), 1u);
    ASSERT_EQ(j[0].size(), 9u) << py[k];
    for (std::size_t f = 0; f < 4; ++f) EXPECT_EQ(j[0][f], rows[k][f]) << "row " << k;
    for (std::size_t f = 4; f < 9; ++f) {  // the CSV has 6 significant digits, the JSON full precision
      const double c = std::stod(rows[k][f]), v = std::stod(j[0][f]);
      EXPECT_NEAR(c, v, 1e-5 * std::max(1.0, std::abs(v))) << "row " << k << " field " << rows[0][f];
    }
  }

  const auto tests = graspmap::test::parseCsvStrict(graspmap::readFile(dir.file("st/study_tests.csv")));
  ASSERT_EQ(tests.size(), 1u + 27u);
  for (const auto& t : tests) EXPECT_EQ(t.size(), 10u);
  int quoted_paper = 0;  // the paper's reports hold commas: read back whole
  for (const auto& t : tests) quoted_paper += t[8] == "F(2, 34) > 7.0, p < 0.005" ? 1 : 0;
  EXPECT_GE(quoted_paper, 1);
}

// --per-participant needs two participants for its tests: one error line, nothing written.
TEST(Cli, StudyPerParticipantRefusesOneParticipant) {
  TempDir dir;
  const auto r = runTool("study --map " + sourceDir() +
                         "/maps/cylinder_study_coarse.gmap --participants 1 --repetitions 1 "
                         "--per-participant -o " +
                         dir.file("st"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "error: --per-participant: the paper's tests need --participants >= 2 (given 1)\n");
  EXPECT_EQ(r.out, "");
  EXPECT_FALSE(std::filesystem::exists(dir.file("st")));
}

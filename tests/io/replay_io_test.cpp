#include "graspmap/io/replay_io.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "graspmap/core/error.hpp"
#include "graspmap/core/files.hpp"
#include "eigen_testing.hpp"
#include "test_helpers.hpp"

using namespace graspmap;

namespace {

const std::string kScript =
    "start:\n  position: [0.3, 0.0, 0.1]\n  orientation: [0, 0, 0, 2]\n"
    "condition: manual\nmapping: distorted\nzones: {d1: 0.1, d3: 0.2}\n"
    "commands:\n  - {t: 0.0, v: [-0.05, 0.0, 0.0]}\n  - {t: 3.0, v: [0, -0.02, 0.0]}\ntrigger: 4.0\ntime_limit: 15\n";

sim::StepRecord step(double t, double x) {
  sim::StepRecord r{};
  r.t = t;
  r.p = {x, 0.0, 0.0};
  r.q = Eigen::Quaterniond::Identity();
  r.wrist = {x, 0.0, -0.1};
  r.zone = fixture::Zone::Outer;
  r.alpha = 0.0;
  r.v_user = r.v_res = {-0.05, 0, 0};
  r.target = -1;
  r.lambda = 0.0;
  r.blocked = t > 0.0015;
  return r;
}

}  // namespace

TEST(ReplayIo, ScriptFieldsAreReadInTheObjectFrame) {
  const sim::ReplayScript s = io::parseReplayScript(kScript, "s.yaml");
  EXPECT_EIGEN_NEAR(s.start_position, Eigen::Vector3d(0.3, 0, 0.1), 0.0);
  EXPECT_EQ(s.start_orientation.coeffs(), Eigen::Quaterniond(0, 0, 0, 1).coeffs());  // (w, x, y, z), normalised
  EXPECT_EQ(s.condition, sim::Condition::Manual);
  EXPECT_EQ(s.mapping, sim::Mapping::Distorted);
  EXPECT_EQ(s.d1, 0.1);
  EXPECT_FALSE(s.d2.has_value());
  EXPECT_EQ(s.d3, 0.2);
  ASSERT_EQ(s.commands.size(), 2u);
  EXPECT_EQ(s.commands[1].t, 3.0);
  EXPECT_EIGEN_NEAR(s.commands[1].v, Eigen::Vector3d(0, -0.02, 0), 0.0);
  EXPECT_EQ(s.trigger, 4.0);
  EXPECT_EQ(s.time_limit, 15.0);
  EXPECT_FALSE(s.op.has_value());
}

TEST(ReplayIo, TheBundledScriptsParse) {
  for (const char* name : {"side_approach.yaml", "operator_distorted.yaml"}) {
    const std::string path = test::sourceDir() + "/config/replay/" + name;
    EXPECT_NO_THROW((void)io::parseReplayScript(readFile(path), path)) << name;
  }
}

TEST(ReplayIo, RefusalsNameTheFileTheLineAndTheField) {
  auto parse = [](const std::string& text) { (void)io::parseReplayScript(text, "s.yaml"); };
  EXPECT_THROW_MSG(parse("commands: [{t: 0, v: [0, 0, 0]}]\n"), InputError, "s.yaml: script.start: missing (required)");
  EXPECT_THROW_MSG(parse("start: {position: [0, 0, 0]}\n"), InputError,
                   "script: give either commands (with trigger) or operator, not neither");
  EXPECT_THROW_MSG(parse("start: {position: [0, 0, 0]}\ncondition: auto\ncommands: [{t: 0, v: [0, 0, 0]}]\n"), InputError,
                   "must be manual, trigger-when-near or trigger-when-far");
  EXPECT_THROW_MSG(parse("start: {position: [0, 0, 0]}\ncommands:\n  - {t: 1, v: [0, 0, 0]}\n  - {t: 0.5, v: [0, 0, 0]}\n"),
                   InputError, "script.commands[1].t");
  EXPECT_THROW_MSG(parse("start: {position: [0, 0, 0]}\ncommands: [{t: 0, v: [3, 0, 0]}]\n"), InputError,
                   "speed above 2 m/s");
  EXPECT_THROW_MSG(parse("start: {position: [0, 0, 0]}\ntime_limit: 0\ncommands: [{t: 0, v: [0, 0, 0]}]\n"), InputError,
                   "must be in (0, 600] s");
  EXPECT_THROW_MSG(parse("start: {position: [0, 0, 0], orientation: [0, 0, 0, 0]}\ncommands: [{t: 0, v: [0, 0, 0]}]\n"),
                   InputError, "quaternion (w, x, y, z) is zero");
  EXPECT_THROW_MSG(parse("start: {position: [0, 0, 0]}\noperator: {v_max: 0.05, slow_radius: 0.08, delay: 0.2, noise: 0.2}\n"),
                   InputError, "seed");
}

TEST(ReplayIo, TrajectoryCsvHasOneRowPerStepWithTheHeadersColumns) {
  const std::vector<sim::StepRecord> trace{step(0.0, 0.3), step(0.001, 0.29995), step(0.002, 0.2999)};
  const std::string csv = io::trajectoryCsv(trace);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 4);
  EXPECT_EQ(csv.rfind("t,x,y,z,qw,qx,qy,qz,zone,alpha,vux,vuy,vuz,vrx,vry,vrz,target,lambda,wx,wy,wz,blocked\n", 0), 0u);
  const std::size_t second = csv.find('\n') + 1;
  const std::string row = csv.substr(second, csv.find('\n', second) - second);
  EXPECT_EQ(std::count(row.begin(), row.end(), ','), 21);
  EXPECT_EQ(row.rfind("0.000,0.3,0,0,1,0,0,0,", 0), 0u) << row;
  EXPECT_EQ(row.substr(row.size() - 2), ",0");  // not blocked
  EXPECT_EQ(csv.substr(csv.size() - 3), ",1\n");  // the last step was blocked
}

TEST(ReplayIo, TrajectorySvgIsOneSvgDocumentWithTheTargetWhenGiven) {
  const std::vector<sim::StepRecord> trace{step(0.0, 0.3), step(0.001, 0.29)};
  const fixture::FixtureConfig zones;
  const Eigen::Vector3d target(0.05, 0, 0);
  const std::string with = io::trajectorySvg(trace, Eigen::Vector3d::Zero(), zones, &target);
  const std::string without = io::trajectorySvg(trace, Eigen::Vector3d::Zero(), zones, nullptr);
  EXPECT_EQ(with.rfind("<svg xmlns='http://www.w3.org/2000/svg'", 0), 0u);
  EXPECT_EQ(with.substr(with.size() - 7), "</svg>\n");
  EXPECT_GT(with.size(), without.size());
}

// A replay script or scene with a second document (here `time_limit: 5` after '---') would run with
// the first one's values: refused, naming the line of the second document.
TEST(ReplayIo, ASecondDocumentIsRefused) {
  EXPECT_THROW_MSG((void)io::parseReplayScript(kScript + "---\ntime_limit: 5\n", "s.yaml"), InputError,
                   "s.yaml:13: a second YAML document (after '---' or '...'): the file must hold one");
  EXPECT_THROW_MSG(
      (void)io::parseScene("object_in_base: {position: [0.5, 0, 0]}\n...\nobject_in_base: {position: [9, 0, 0]}\n",
                           "scene.yaml"),
      InputError, "scene.yaml:3: a second YAML document");
}

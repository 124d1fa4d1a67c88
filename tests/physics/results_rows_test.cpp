#include "graspmap/physics/results_rows.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "test_helpers.hpp"

using namespace graspmap;

namespace {

/// A failed check: moved by the push along -y, with every field set to a value of its own.
physics::GraspCheckResult failedResult() {
  physics::GraspCheckResult r;
  r.pass = false;
  r.failure = physics::Failure::Moved;
  r.failure_direction = 3;  // -y
  r.reason = "moved 0.06 m under the push along -y (limit 0.05 m)";
  r.penetration_start = 0.0005;
  r.penetration_goal = 0.00025;
  r.closing_displacement = 0.001;
  r.closing_rotation = 0.02;
  r.closing_settle_time = 0.125;
  r.contacts_closed = 70000;  // above the record's 16 bits
  r.simulated = true;
  r.steps = 12345;
  for (std::size_t d = 0; d < 6; ++d) {
    r.pushes[d].max_displacement = 0.01 * static_cast<double>(d + 1);
    r.pushes[d].max_rotation = 0.1 * static_cast<double>(d + 1);
    r.pushes[d].settle_time = 0.5;
    r.torques[d].max_displacement = 0.002;
    r.torques[d].max_rotation = 0.25;
  }
  r.torque_tested = true;
  r.torque_pass = true;
  return r;
}

std::size_t fields(const std::string& line) {
  std::size_t n = 1;
  bool quoted = false;
  for (const char c : line) {
    if (c == '"') quoted = !quoted;
    n += (c == ',' && !quoted) ? 1 : 0;
  }
  return n;
}

}  // namespace

TEST(PhysicsRows, TheCsvRowHasTheHeadersColumnsAndValues) {
  const physics::GraspCheckResult r = failedResult();
  const physics::PoseRow row{17, 4, 0.0625, 9, 0.5};
  for (const bool torque : {false, true}) {
    const std::string header = physics::physicsCsvHeader(torque);
    const std::string line = physics::physicsCsvRow(row, r, torque);
    ASSERT_EQ(header.back(), '\n');
    ASSERT_EQ(line.back(), '\n');
    EXPECT_EQ(fields(header), torque ? 18u + 18u + 2u + 12u : 18u + 18u);
    EXPECT_EQ(fields(line), fields(header)) << line;
  }
  const std::string line = physics::physicsCsvRow(row, r, false);
  EXPECT_EQ(line.rfind("17,4,0.0625,9,0.5,0," + std::to_string(static_cast<int>(physics::Failure::Moved)) +
                           ",-y,\"moved 0.06 m under the push along -y (limit 0.05 m)\",0.0005,0.00025,0,0,0.001,0.02,"
                           "0.125,70000,12345,0.01,0.1,0.5,0.02,0.2,0.5,",
                       0),
            0u)
      << line;
  EXPECT_EQ(line.substr(line.size() - 14), ",0.06,0.6,0.5\n");
  const std::string with_torque = physics::physicsCsvRow(row, r, true);
  EXPECT_EQ(with_torque.substr(line.size() - 1, 12), ",1,\"\",0.002,");
}

TEST(PhysicsRows, TheJsonRowNamesTheFailureAndEveryPush) {
  const physics::GraspCheckResult r = failedResult();
  const std::string json = json::Value(physics::physicsJsonRow({17, 4, 0.0625, 9, 0.5}, r, false)).dump(-1);
  EXPECT_EQ(json.rfind("{\"pose\":17,\"voxel\":4,\"epsilon\":0.0625,\"pass\":false,\"failure\":\"" +
                           std::string(physics::toString(physics::Failure::Moved)) + "\",\"reason\":\"moved 0.06 m",
                       0),
            0u)
      << json;
  EXPECT_NE(
      json.find("\"contacts\":70000,\"steps\":12345,\"pushes\":[{\"direction\":\"+x\",\"max_displacement\":0.01,"),
      std::string::npos)
      << json;
  EXPECT_EQ(std::count(json.begin(), json.end(), '{'), 7);  // the row and its six pushes
  EXPECT_EQ(json.find("torque"), std::string::npos);
  const std::string with_torque = json::Value(physics::physicsJsonRow({17, 4, 0.0625, 9, 0.5}, r, true)).dump(-1);
  EXPECT_NE(with_torque.find("\"torque_pass\":true,\"torque_reason\":\"\",\"torques\":[{\"direction\":\"+x\""),
            std::string::npos);
}

TEST(PhysicsRows, TheRecordKeepsTheCheckAndCapsTheContacts) {
  const physics::GraspCheckResult r = failedResult();
  const map::PhysicsPoseResult p = physics::physicsRecord(17, r);
  EXPECT_EQ(p.pose, 17u);
  EXPECT_FALSE(p.pass);
  EXPECT_EQ(p.failure, static_cast<std::uint8_t>(physics::Failure::Moved));
  EXPECT_EQ(p.failure_direction, 3);
  EXPECT_EQ(p.contacts, 65535);
  EXPECT_TRUE(p.torque_tested);
  EXPECT_TRUE(p.torque_pass);
  EXPECT_FLOAT_EQ(p.displacement[5], 0.06f);
  EXPECT_FLOAT_EQ(p.rotation[0], 0.1f);
  EXPECT_FLOAT_EQ(p.torque_rotation[2], 0.25f);
  EXPECT_FLOAT_EQ(p.closing_settle_time, 0.125f);
}

TEST(PhysicsRows, ThePoseRowReadsTheMap) {
  map::GraspMap m;
  m.voxel_first = {0, 2};
  m.voxel_count = {2, 1};
  for (int i = 0; i < 3; ++i) {
    map::PoseRecord p;
    p.epsilon = 0.25f * static_cast<float>(i);
    p.ricr_samples = {1, 2, static_cast<std::uint32_t>(i)};
    m.poses.push_back(p);
  }
  const physics::PoseRow row = physics::poseRow(m, {0, 0, 1}, 2, 0.7);
  EXPECT_EQ(row.pose, 2u);
  EXPECT_EQ(row.voxel, 1u);
  EXPECT_EQ(row.epsilon, 0.5);
  EXPECT_EQ(row.ricr_samples, 5u);
  EXPECT_EQ(row.mu, 0.7);
}

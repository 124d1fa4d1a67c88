// The physics results sidecar (include/graspmap/map/physics_results.hpp): round trip, damage refused.
#include "graspmap/map/physics_results.hpp"

#include <gtest/gtest.h>
#include <xxhash.h>

#include "graspmap/core/error.hpp"
#include "graspmap/core/files.hpp"
#include "test_helpers.hpp"

namespace graspmap::map {
namespace {

PhysicsResults sample() {
  PhysicsResults r;
  r.map_xxh3 = "0123456789abcdef";
  r.map_poses = 100;
  r.mu = {0.3, 0.5};
  r.settings = {{"physics.density", "500"}, {"tool.version", "0.1.0"}};
  r.poses = {3, 17, 99};
  for (std::size_t m = 0; m < r.mu.size(); ++m) {
    std::vector<PhysicsPoseResult> set;
    for (std::size_t k = 0; k < r.poses.size(); ++k) {
      PhysicsPoseResult p;
      p.pose = r.poses[k];
      p.pass = (k + m) % 2 == 0;
      p.failure = p.pass ? 0 : (k == 1 ? 9 : 6);  // 9: no clear pre-grasp (format 2)
      p.failure_direction = p.pass ? -1 : static_cast<std::int8_t>(k);
      p.simulated = true;
      p.torque_tested = m == 1;
      p.torque_pass = k == 0;
      p.torque_failure = p.torque_tested && !p.torque_pass ? 8 : 0;
      p.torque_failure_direction = p.torque_failure ? 2 : -1;
      p.contacts = static_cast<std::uint16_t>(5 + k);
      p.penetration_start = 1e-4f;
      p.penetration_goal = 2e-4f;
      p.closing_displacement = 1e-3f * static_cast<float>(k);
      p.closing_rotation = 0.01f;
      p.closing_settle_time = 0.05f;
      p.pregrasp_backoff = 0.005f * static_cast<float>(2 + k);
      p.pregrasp_opening = k == 2 ? 0.5f : 0.0f;
      for (std::size_t d = 0; d < 6; ++d) {
        p.displacement[d] = 0.001f * static_cast<float>(d + k);
        p.rotation[d] = 0.01f * static_cast<float>(d);
        p.settle_time[d] = 0.1f;
        p.torque_displacement[d] = 0.002f;
        p.torque_rotation[d] = 0.3f;
      }
      p.robustness_trials = k == 2 ? 0 : 8;  // pose 99: not measured
      p.robustness_held = static_cast<std::uint8_t>(k == 2 ? 0 : 3 + k + m);
      set.push_back(p);
    }
    r.results.push_back(set);
  }
  return r;
}

TEST(PhysicsResults, RoundTripIsExactAndDeterministic) {
  const PhysicsResults r = sample();
  const std::string bytes = serializePhysicsResults(r);
  EXPECT_EQ(serializePhysicsResults(r), bytes);
  EXPECT_EQ(bytes.size(),
            8u + 4 + 4 + 8 + 4 + 4 + 2 * 8 + 4 + (4 + 15 + 4 + 3) + (4 + 12 + 4 + 5) + 4 + 3 * 4 + 2 * 3 * 160 + 8);
  const PhysicsResults back = parsePhysicsResults(bytes, "r.gphys");
  EXPECT_EQ(back, r);
  EXPECT_EQ(back.passed(0), 2u);
  EXPECT_EQ(back.passed(1), 1u);
  EXPECT_EQ(back.muIndex(0.5), 1);
  EXPECT_EQ(back.muIndex(0.8), -1);
  EXPECT_FLOAT_EQ(back.results[0][2].worstDisplacement(), 0.001f * 7);
  EXPECT_DOUBLE_EQ(back.results[1][1].robustness(), 5.0 / 8.0);
  EXPECT_DOUBLE_EQ(back.results[0][2].robustness(), -1.0);
}

// A version 2 file (156-byte records without the robustness counts) is read, its poses as not
// measured: the same verdicts, robustness_trials 0. Built here from a version 3 file by dropping
// each record's last 4 bytes and rewriting the version and the checksum.
TEST(PhysicsResults, Version2FilesAreReadWithoutRobustness) {
  PhysicsResults r = sample();
  const std::string v3 = serializePhysicsResults(r);
  const std::size_t records = 2 * 3, head = v3.size() - 8 - records * 160;
  std::string v2 = v3.substr(0, head);
  for (std::size_t k = 0; k < records; ++k) v2 += v3.substr(head + k * 160, 156);
  v2[8] = 2;
  const std::uint64_t sum = XXH3_64bits(v2.data(), v2.size());
  v2.append(reinterpret_cast<const char*>(&sum), 8);
  const PhysicsResults back = parsePhysicsResults(v2, "old.gphys");
  for (auto& set : r.results) {
    for (auto& p : set) p.robustness_trials = p.robustness_held = 0;
  }
  EXPECT_EQ(back, r);
  // The same bytes under the version 3 label are short by 4 bytes a record: refused.
  std::string mislabelled = v2;
  mislabelled[8] = 3;
  EXPECT_THROW((void)parsePhysicsResults(mislabelled, "old.gphys"), InputError);
}

TEST(PhysicsResults, DamageIsRefusedWithItsReason) {
  const std::string bytes = serializePhysicsResults(sample());
  EXPECT_THROW_MSG((void)parsePhysicsResults("", "r.gphys"), InputError,
                   "r.gphys: not a graspmap physics results file (bad magic)");
  EXPECT_THROW_MSG((void)parsePhysicsResults("GRASPMAP" + bytes.substr(8), "r.gphys"), InputError, "bad magic");
  // Every truncation is refused (a prefix is never a valid file).
  for (std::size_t n = 8; n < bytes.size(); n += 7) {
    EXPECT_THROW((void)parsePhysicsResults(bytes.substr(0, n), "r.gphys"), InputError) << n;
  }
  EXPECT_THROW_MSG((void)parsePhysicsResults(bytes.substr(0, bytes.size() - 200), "r.gphys"), InputError, "truncated");
  // One flipped byte in the records or the settings: the checksum.
  for (const std::size_t at : {std::size_t{70}, bytes.size() / 2, bytes.size() - 9}) {
    std::string bad = bytes;
    bad[at] = static_cast<char>(bad[at] ^ 0x10);
    SCOPED_TRACE(at);
    EXPECT_THROW_MSG((void)parsePhysicsResults(bad, "r.gphys"), InputError, "corrupted: checksum mismatch");
  }
  std::string newer = bytes;
  newer[8] = 9;
  EXPECT_THROW_MSG((void)parsePhysicsResults(newer, "r.gphys"), InputError,
                   "format version 9 is newer than this tool's 3");
  // Version 1 (the protocol before the collision-free pre-grasp and the 1 mm start gate): its
  // verdicts are not today's, refused by name whatever its content.
  std::string older = bytes;
  older[8] = 1;
  EXPECT_THROW_MSG((void)parsePhysicsResults(older, "r.gphys"), InputError,
                   "r.gphys: format version 1 holds verdicts of the protocol before the collision-free pre-grasp and "
                   "the 1 mm start gate (format 2): rerun graspmap physics");
  EXPECT_THROW_MSG((void)parsePhysicsResults(bytes + "x", "r.gphys"), InputError, "r.gphys:");
}

TEST(PhysicsResults, BelongsToOneMap) {
  const PhysicsResults r = sample();
  checkResultsMatchMap(r, "r.gphys", "0123456789abcdef", 100, "m.gmap");
  EXPECT_THROW_MSG(checkResultsMatchMap(r, "r.gphys", "fedcba9876543210", 100, "m.gmap"), InputError,
                   "r.gphys: physics results of another map (map xxh3 0123456789abcdef, 100 poses; m.gmap has xxh3 "
                   "fedcba9876543210, 100 poses)");
  EXPECT_THROW_MSG(checkResultsMatchMap(r, "r.gphys", "0123456789abcdef", 101, "m.gmap"), InputError, "of another map");
}

TEST(PhysicsResults, InvalidContentIsRefusedOnWrite) {
  PhysicsResults r = sample();
  r.poses[1] = 100;
  EXPECT_THROW_MSG((void)serializePhysicsResults(r), InputError, "pose 100 out of range (the map has 100 poses)");
  r = sample();
  r.results[0][0].failure = 5;  // but pass = true
  EXPECT_THROW_MSG((void)serializePhysicsResults(r), InputError, "pass and failure disagree");
  r = sample();
  r.results[0][1].failure = kPhysicsFailureCodes;  // one past "no clear pre-grasp"
  EXPECT_THROW_MSG((void)serializePhysicsResults(r), InputError, "pose 17: unknown failure code");
  EXPECT_STREQ(failureName(9), "no clear pre-grasp");
  EXPECT_STREQ(failureName(kPhysicsFailureCodes), "unknown");
  r = sample();
  r.results.pop_back();
  EXPECT_THROW_MSG((void)serializePhysicsResults(r), InputError, "1 result sets for 2 friction values");
  r = sample();
  r.results[1][0].robustness_held = 9;  // of 8 trials
  EXPECT_THROW_MSG((void)serializePhysicsResults(r), InputError, "pose 3: more robustness trials held than run");
}

TEST(PhysicsResults, ShardsMergeBackIntoTheWholeRun) {
  // The sample (poses 3, 17, 99) split 2 ways by selection order: {3, 99} and {17}.
  PhysicsResults whole = sample();
  whole.settings.emplace_back("physics.selected", "3");
  auto part = [&](std::size_t i) {
    PhysicsResults r = whole;
    r.poses.clear();
    for (auto& set : r.results) set.clear();
    for (std::size_t k = i; k < whole.poses.size(); k += 2) {
      r.poses.push_back(whole.poses[k]);
      for (std::size_t m = 0; m < r.mu.size(); ++m) r.results[m].push_back(whole.results[m][k]);
    }
    r.settings.emplace_back("physics.shard", std::to_string(i) + "/2");
    return r;
  };
  const PhysicsResults a = part(0), b = part(1);
  EXPECT_EQ(serializePhysicsResults(mergePhysicsShards({b, a}, {"b", "a"})), serializePhysicsResults(whole));
  EXPECT_THROW_MSG((void)mergePhysicsShards({a}, {"a"}), InputError, "physics-merge: shard 1/2 is missing");
  PhysicsResults twice = b;
  twice.poses[0] = 3;
  for (auto& set : twice.results) set[0].pose = 3;
  EXPECT_THROW_MSG((void)mergePhysicsShards({a, twice}, {"a", "t"}), InputError, "pose 3 is also in");
  PhysicsResults fa = a, fb = b;
  fa.settings[2].second = fb.settings[2].second = "4";
  EXPECT_THROW_MSG((void)mergePhysicsShards({fa, fb}, {"a", "b"}), InputError,
                   "physics-merge: the shards hold 3 poses, the run selected 4");
  PhysicsResults bad = b;
  bad.settings.back().second = "1/x";
  EXPECT_THROW_MSG((void)mergePhysicsShards({a, bad}, {"a", "bad"}), InputError,
                   "bad: physics.shard = '1/x': expected I/N with integers 0 <= I < N <= 100000");
}

TEST(PhysicsResults, PassMaskDropsTheFailedPosesOnly) {
  const PhysicsResults r = sample();
  const std::vector<std::uint8_t> mask = passMask(r, 0);
  ASSERT_EQ(mask.size(), 100u);
  EXPECT_EQ(mask[3], 1);   // passed
  EXPECT_EQ(mask[17], 0);  // failed
  EXPECT_EQ(mask[99], 1);  // passed
  EXPECT_EQ(mask[50], 1);  // not checked
  EXPECT_EQ(std::count(mask.begin(), mask.end(), 0), 1);
}

TEST(PhysicsResults, WrittenAtomicallyAndLoaded) {
  test::TempDir dir;
  writeFileAtomic(dir.file("r.gphys"), serializePhysicsResults(sample()));
  EXPECT_EQ(loadPhysicsResults(dir.file("r.gphys")), sample());
  EXPECT_THROW_MSG((void)loadPhysicsResults(dir.file("missing.gphys")), InputError, "missing.gphys");
}

}  // namespace
}  // namespace graspmap::map

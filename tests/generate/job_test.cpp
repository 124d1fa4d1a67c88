#include "graspmap/generate/job.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <barrier>
#include <exception>
#include <filesystem>
#include <thread>

#include "graspmap/core/error.hpp"
#include "graspmap/core/files.hpp"
#include "graspmap/map/map_file.hpp"
#include "graspmap/object/object_model.hpp"
#include "hand_fixtures.hpp"
#include "test_helpers.hpp"

using namespace graspmap;

namespace {

const object::ObjectModel& cylinder() {
  static const object::ObjectModel m = [] {
    object::ObjectOptions opt;
    opt.sampling.spacing = 0.006;
    return object::buildObjectModel(object::makeCylinder(0.03, 0.1, 48), "cylinder", opt);
  }();
  return m;
}

const hand::HandModel& dlr() {
  static const hand::HandModel h = test::dlrHand();
  return h;
}

generate::GenerateJob smallJob(const std::string& output) {
  generate::GenerateJob job;
  job.object = {"/somewhere/cylinder.obj", "object bytes"};
  job.hand = {"hands/dlr.yaml", "hand bytes"};
  job.scale = 0.001;
  job.sample_spacing = 0.004;
  job.options.sigma = 0.04;
  job.options.orientations = 8;
  job.options.workspace_resolution = 0.006;
  job.options.sdf_resolution = 0.01;
  job.options.threads = 1;
  job.control.checkpoint_seconds = 0;
  job.output = output;
  return job;
}

/// Counts the loads: a skipped job never loads its object.
struct Loader {
  int calls = 0;
  generate::ObjectLoader fn() {
    return [this] {
      ++calls;
      return cylinder();
    };
  }
};

/// The map generateMap gives for the job's inputs, serialised: what the job must write.
std::string directMap(const generate::GenerateJob& job) {
  generate::GenerateStats st;
  return map::serializeMap(
      generate::generateMap(cylinder(), dlr(), job.options, st, {}, generate::jobProvenance(job), job.control));
}

/// In-process ranks on threads: each collective deposits every rank's value, then all read them.
class ThreadRanks final : public generate::Ranks {
 public:
  struct Shared {
    explicit Shared(int n) : size(n), barrier(n), bytes(static_cast<std::size_t>(n)), values(static_cast<std::size_t>(n)) {}
    int size;
    std::barrier<> barrier;
    std::vector<std::string> bytes;
    std::vector<std::size_t> values;
  };
  ThreadRanks(Shared& s, int rank) : s_(s), rank_(rank) {}
  [[nodiscard]] int rank() const override { return rank_; }
  [[nodiscard]] int size() const override { return s_.size; }
  [[nodiscard]] std::vector<std::string> gather(const std::string& bytes) const override {
    s_.bytes[static_cast<std::size_t>(rank_)] = bytes;
    s_.barrier.arrive_and_wait();
    std::vector<std::string> all = rank_ == 0 ? s_.bytes : std::vector<std::string>{};
    s_.barrier.arrive_and_wait();
    return all;
  }
  [[nodiscard]] std::size_t sum(std::size_t value) const override {
    s_.values[static_cast<std::size_t>(rank_)] = value;
    s_.barrier.arrive_and_wait();
    std::size_t total = 0;
    for (const std::size_t v : s_.values) total += v;
    s_.barrier.arrive_and_wait();
    return total;
  }
  [[nodiscard]] bool allTrue(bool ok) const override { return sum(ok ? 0 : 1) == 0; }

 private:
  Shared& s_;
  int rank_;
};

/// Runs the job on `n` thread ranks; the results (or the exceptions' messages) per rank.
struct RankOutcome {
  std::optional<generate::JobResult> result;
  std::string error;
};
std::vector<RankOutcome> runOnRanks(const generate::GenerateJob& job, int n) {
  ThreadRanks::Shared shared(n);
  std::vector<RankOutcome> out(static_cast<std::size_t>(n));
  std::vector<std::thread> threads;
  for (int r = 0; r < n; ++r) {
    threads.emplace_back([&, r] {
      const ThreadRanks ranks(shared, r);
      try {
        out[static_cast<std::size_t>(r)].result =
            generate::runGenerateJob(job, dlr(), [] { return cylinder(); }, {}, ranks);
      } catch (const std::exception& e) {
        out[static_cast<std::size_t>(r)].error = e.what();
      }
    });
  }
  for (auto& t : threads) t.join();
  return out;
}

}  // namespace

TEST(GenerateJob, ProvenanceNamesTheFilesByNameAndHashesTheirBytes) {
  const generate::GenerateJob job = smallJob("m.gmap");
  const auto p = generate::jobProvenance(job);
  std::vector<std::string> keys;
  for (const auto& kv : p) keys.push_back(kv.first);
  EXPECT_EQ(keys, (std::vector<std::string>{"object.file", "object.xxh3", "object.scale", "object.sample_spacing",
                                            "hand.file", "hand.xxh3", "config.file", "config.xxh3", "tool.version",
                                            "format.version"}));
  EXPECT_EQ(p[0].second, "cylinder.obj");
  EXPECT_EQ(p[1].second, map::xxh3Hex("object bytes"));
  EXPECT_EQ(p[2].second, "0.001");
  EXPECT_EQ(p[3].second, "0.004000");  // the text of format 2 maps
  EXPECT_EQ(p[4].second, "dlr.yaml");
  EXPECT_EQ(p[6].second, "");  // no configuration file
  EXPECT_EQ(p[7].second, map::xxh3Hex(""));
  EXPECT_EQ(p[9].second, std::to_string(map::kFormatVersion));
  generate::GenerateJob other = job;
  other.hand.bytes = "other hand bytes";
  EXPECT_NE(generate::jobProvenance(other)[5].second, p[5].second);
}

TEST(GenerateJob, WritesTheMapGenerateMapGivesAndRemovesItsCheckpoint) {
  test::TempDir dir;
  const generate::GenerateJob job = smallJob(dir.file("m.gmap"));
  Loader loader;
  const generate::JobResult r = generate::runGenerateJob(job, dlr(), loader.fn());
  EXPECT_EQ(r.status, generate::JobStatus::Done);
  EXPECT_EQ(loader.calls, 1);
  EXPECT_EQ(r.ranks, 1);
  EXPECT_EQ(r.checkpoint, dir.file("m.gmap.ckpt"));
  EXPECT_FALSE(std::filesystem::exists(r.checkpoint));
  EXPECT_FALSE(std::filesystem::exists(dir.file("m.gmap.lock")));
  EXPECT_TRUE(readFile(job.output) == directMap(job));
  EXPECT_GT(r.stats.poses_evaluated, 0u);
  EXPECT_GT(r.stats.poses_valid, 0u);  // a map with grasps, not an empty grid
  EXPECT_EQ(r.stats.poses_valid, map::loadMap(job.output).poses.size());
}

TEST(GenerateJob, SkipsACompleteMapOfTheSameInputsWithoutLoadingTheObject) {
  test::TempDir dir;
  generate::GenerateJob job = smallJob(dir.file("m.gmap"));
  Loader loader;
  (void)generate::runGenerateJob(job, dlr(), loader.fn());
  const std::string first = readFile(job.output);
  job.skip_complete = true;
  EXPECT_EQ(generate::runGenerateJob(job, dlr(), loader.fn()).status, generate::JobStatus::Skipped);
  EXPECT_EQ(loader.calls, 1);
  // Other input bytes: another map is due, the file is regenerated.
  job.object.bytes = "edited object";
  EXPECT_EQ(generate::runGenerateJob(job, dlr(), loader.fn()).status, generate::JobStatus::Done);
  EXPECT_EQ(loader.calls, 2);
  // A damaged file is regenerated, not trusted.
  std::string bytes = readFile(job.output);
  bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 1);
  (void)dir.write("m.gmap", bytes);
  EXPECT_EQ(generate::runGenerateJob(job, dlr(), loader.fn()).status, generate::JobStatus::Done);
  EXPECT_EQ(loader.calls, 3);
  EXPECT_TRUE(readFile(job.output) == directMap(job));
  EXPECT_FALSE(readFile(job.output) == first);
}

TEST(GenerateJob, AnInterruptedJobKeepsItsCheckpointAndTheRerunResumesToTheSameMap) {
  test::TempDir dir;
  generate::GenerateJob job = smallJob(dir.file("m.gmap"));
  std::atomic<bool> stop{false};
  job.control.stop = &stop;
  Loader loader;
  bool interrupted = false;
  try {
    (void)generate::runGenerateJob(job, dlr(), loader.fn(), [&](std::size_t done, std::size_t) {
      if (done >= 2) stop = true;  // as a signal handler would, part-way
    });
  } catch (const Interrupted& e) {
    interrupted = true;
    EXPECT_EQ(e.checkpoint, dir.file("m.gmap.ckpt"));
    EXPECT_GE(e.done, 2u);
    EXPECT_LT(e.done, e.total);
  }
  ASSERT_TRUE(interrupted);
  EXPECT_FALSE(std::filesystem::exists(job.output));
  EXPECT_TRUE(std::filesystem::exists(dir.file("m.gmap.ckpt")));
  job.control.stop = nullptr;
  const generate::JobResult r = generate::runGenerateJob(job, dlr(), loader.fn());
  EXPECT_EQ(r.status, generate::JobStatus::Done);
  EXPECT_FALSE(std::filesystem::exists(dir.file("m.gmap.ckpt")));
  EXPECT_TRUE(readFile(job.output) == directMap(job));
  generate::GenerateStats whole;
  (void)generate::generateMap(cylinder(), dlr(), job.options, whole);
  EXPECT_LT(r.stats.poses_evaluated, whole.poses_evaluated);  // resumed, not redone
}

TEST(GenerateJob, TwoRanksWriteTheSingleRankMapFromRankZero) {
  test::TempDir dir;
  const generate::GenerateJob job = smallJob(dir.file("m.gmap"));
  const auto out = runOnRanks(job, 2);
  ASSERT_TRUE(out[0].result) << out[0].error;
  ASSERT_TRUE(out[1].result) << out[1].error;
  EXPECT_EQ(out[0].result->status, generate::JobStatus::Done);
  EXPECT_EQ(out[1].result->status, generate::JobStatus::Rank);
  EXPECT_EQ(out[0].result->ranks, 2);
  EXPECT_EQ(out[1].result->checkpoint, dir.file("m.gmap.ckpt-rank1"));
  EXPECT_TRUE(readFile(job.output) == directMap(job));
  EXPECT_FALSE(std::filesystem::exists(dir.file("m.gmap.ckpt-rank0")));
  EXPECT_FALSE(std::filesystem::exists(dir.file("m.gmap.ckpt-rank1")));
  // Every rank's evaluations are counted.
  generate::GenerateStats st;
  (void)generate::generateMap(cylinder(), dlr(), job.options, st);
  EXPECT_EQ(out[0].result->stats.poses_evaluated, st.poses_evaluated);
}

TEST(GenerateJob, ARankThatCannotWriteStopsEveryRankBeforeTheWork) {
  test::TempDir dir;
  const generate::GenerateJob job = smallJob(dir.file("m.gmap"));
  std::filesystem::create_directory(dir.file("m.gmap.ckpt-rank1"));  // rank 1's checkpoint cannot be written
  const auto out = runOnRanks(job, 2);
  EXPECT_FALSE(out[0].result);
  EXPECT_FALSE(out[1].result);
  EXPECT_EQ(out[0].error, "rank 0: stopped: another rank cannot write its output (see its message)");
  EXPECT_NE(out[1].error.find("m.gmap.ckpt-rank1: Is a directory"), std::string::npos) << out[1].error;
  EXPECT_FALSE(std::filesystem::exists(job.output));
}

TEST(GenerateJob, AShardedJobOnSeveralRanksIsRefused) {
  test::TempDir dir;
  generate::GenerateJob job = smallJob(dir.file("m.gmap"));
  job.control.shard_count = 2;
  const auto out = runOnRanks(job, 2);
  for (const auto& o : out) EXPECT_NE(o.error.find("a sharded job and several ranks do not combine"), std::string::npos);
  job.options.sigma = 0;
  EXPECT_THROW_MSG((void)generate::runGenerateJob(job, dlr(), [] { return cylinder(); }), InputError,
                   "generate.sigma = 0");
}

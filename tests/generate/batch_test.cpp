#include "graspmap/generate/batch.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "graspmap/core/error.hpp"
#include "test_helpers.hpp"

using namespace graspmap;
using generate::BatchOutcome;
using graspmap::test::TempDir;

namespace {

generate::BatchManifest manifestOf(const std::string& text, const std::string& out_dir = "/maps") {
  generate::BatchManifestContext context;
  context.source = "m.txt";
  context.out_dir = out_dir;
  return generate::parseBatchManifest(text, "/data", context);
}

std::vector<std::size_t> indices(const std::vector<const generate::BatchEntry*>& entries) {
  std::vector<std::size_t> out;
  for (const auto* e : entries) out.push_back(e->index);
  return out;
}

generate::JobResult done(std::size_t voxels) {
  generate::JobResult r;
  r.status = generate::JobStatus::Done;
  r.stats.voxels = voxels;
  r.stats.poses_evaluated = 100;
  r.stats.seconds = 4.0;
  return r;
}

}  // namespace

TEST(Batch, ShardEntriesTakeEveryNthEntryAndTheShardsCoverTheManifestOnce) {
  const auto m = manifestOf("a.obj\n# c\nb.obj\nc.obj\n\nd.obj\ne.obj\n");
  EXPECT_EQ(indices(generate::shardEntries(m, Shard{0, 1})), (std::vector<std::size_t>{0, 1, 2, 3, 4}));
  EXPECT_EQ(indices(generate::shardEntries(m, Shard{0, 2})), (std::vector<std::size_t>{0, 2, 4}));
  EXPECT_EQ(indices(generate::shardEntries(m, Shard{1, 2})), (std::vector<std::size_t>{1, 3}));
  EXPECT_EQ(indices(generate::shardEntries(m, Shard{6, 7})), (std::vector<std::size_t>{}));
  EXPECT_EQ(generate::shardEntries(m, Shard{1, 2})[1]->name, "d");
}

TEST(Batch, TheSummaryPathNamesTheShard) {
  EXPECT_EQ(generate::batchSummaryPath("/out", std::nullopt), "/out/batch-summary.json");
  EXPECT_EQ(generate::batchSummaryPath("/out", Shard{1, 4}), "/out/batch-summary-1-of-4.json");
  EXPECT_EQ(generate::batchSummaryPath("", Shard{0, 1}), "batch-summary-0-of-1.json");
}

TEST(Batch, OutputsAreCheckedBeforeTheWorkNamingTheEntrysLine) {
  TempDir dir;
  const auto m = manifestOf("a.obj\nb.obj\n", dir.path().string());
  const auto all = generate::shardEntries(m, Shard{0, 1});
  EXPECT_NO_THROW(generate::checkBatchOutputs(all, dir.file("batch-summary.json")));
  std::filesystem::create_directory(dir.file("b.gmap.ckpt"));  // the second entry's checkpoint cannot be written
  EXPECT_THROW_MSG(generate::checkBatchOutputs(all, dir.file("batch-summary.json")), InputError,
                   "m.txt:2: " + dir.file("b.gmap.ckpt") + ": Is a directory");
  // Only the shard's entries are checked.
  EXPECT_NO_THROW(generate::checkBatchOutputs(generate::shardEntries(m, Shard{0, 2}), dir.file("s.json")));
  std::filesystem::create_directory(dir.file("summary"));
  EXPECT_THROW_MSG(generate::checkBatchOutputs({}, dir.file("summary")), InputError, "Is a directory");
  EXPECT_TRUE(std::filesystem::is_empty(dir.file("summary")));
}

TEST(Batch, AFailingEntryIsRecordedAndTheOthersGoOn) {
  const auto m = manifestOf("a.obj\nb.obj\nc.obj --name cc\n");
  const auto all = generate::shardEntries(m, Shard{0, 1});
  std::vector<std::string> reported, ran;
  const auto job = [&](const generate::BatchEntry& e) {
    ran.push_back(e.name);
    if (e.name == "b") throw InputError(e.object_path + ": No such file or directory");
    if (e.name == "cc") {
      generate::JobResult r;
      r.status = generate::JobStatus::Skipped;
      return r;
    }
    return done(12);
  };
  const generate::BatchRun run = generate::runBatch(
      all, job, nullptr, [&](const generate::BatchEntryResult& r) { reported.push_back(r.entry->name); });
  EXPECT_EQ(ran, (std::vector<std::string>{"a", "b", "cc"}));
  EXPECT_EQ(reported, ran);
  ASSERT_EQ(run.results.size(), 3u);
  EXPECT_FALSE(run.interrupted);
  EXPECT_EQ(run.failed(), 1u);
  EXPECT_EQ(run.results[0].outcome, BatchOutcome::Done);
  EXPECT_EQ(run.results[1].outcome, BatchOutcome::Failed);
  EXPECT_EQ(run.results[1].error, "/data/b.obj: No such file or directory");
  EXPECT_EQ(run.results[2].outcome, BatchOutcome::Skipped);
  const std::string json = generate::batchSummary("m.txt", "", run).dump(-1);
  EXPECT_EQ(json.rfind("{\"manifest\":\"m.txt\",\"shard\":null,\"done\":[{\"map\":\"/maps/a.gmap\","
                       "\"status\":\"done\",\"shard\":null,\"mpi_ranks\":1,\"voxels\":12,",
                       0),
            0u)
      << json;
  const auto tail = json.find("\"poses_evaluated_per_second\":25,\"object\":\"/data/a.obj\"}],");
  ASSERT_NE(tail, std::string::npos) << json;
  EXPECT_EQ(json.substr(tail + 57),
            "\"skipped\":[{\"map\":\"/maps/cc.gmap\",\"status\":\"skipped\",\"reason\":\"complete map of the same "
            "inputs exists\",\"object\":\"/data/c.obj\"}],\"failed\":[{\"object\":\"/data/b.obj\",\"line\":2,"
            "\"error\":\"/data/b.obj: No such file or directory\"}]}");
  EXPECT_NE(generate::batchSummary("m.txt", "0/2", run).dump(-1).find("\"shard\":\"0/2\""), std::string::npos);
}

TEST(Batch, TheJobSummaryCarriesTheStatisticsOfADoneMap) {
  const std::string json = json::Value(generate::jobSummary("m.gmap", "1/2", done(12))).dump(-1);
  EXPECT_NE(json.find("\"map\":\"m.gmap\",\"status\":\"done\",\"shard\":\"1/2\",\"mpi_ranks\":1,\"voxels\":12"),
            std::string::npos)
      << json;
  EXPECT_NE(json.find("\"seconds\":4,\"poses_evaluated_per_second\":25}"), std::string::npos) << json;
  EXPECT_NE(json::Value(generate::jobSummary("m.gmap", "", done(1))).dump(-1).find("\"shard\":null"),
            std::string::npos);
  generate::JobResult rank;
  rank.status = generate::JobStatus::Rank;
  EXPECT_EQ(json::Value(generate::jobSummary("m.gmap", "", rank)).dump(-1), "{\"map\":\"m.gmap\",\"status\":\"rank\"}");
}

TEST(Batch, TheStopFlagOrAnInterruptedJobEndsTheBatch) {
  const auto m = manifestOf("a.obj\nb.obj\nc.obj\n");
  const auto all = generate::shardEntries(m, Shard{0, 1});
  std::atomic<bool> stop{false};
  int jobs = 0;
  // The flag turns true during the first job: the second does not start.
  const auto stopping = [&](const generate::BatchEntry&) {
    ++jobs;
    stop.store(true);
    return done(1);
  };
  const generate::BatchRun a = generate::runBatch(all, stopping, &stop);
  EXPECT_EQ(jobs, 1);
  ASSERT_EQ(a.results.size(), 1u);
  ASSERT_TRUE(a.interrupted);
  EXPECT_EQ(a.interrupted->total, 0u);
  EXPECT_EQ(a.interrupted_entry, nullptr);
  EXPECT_EQ(std::string(a.interrupted->what()),
            "before /data/b.obj: the maps written so far are complete; run the same command again to go on");
  // A job interrupted in the middle: its entry is named, with the job's progress.
  const auto interrupted = [&](const generate::BatchEntry& e) -> generate::JobResult {
    if (e.name == "b") throw Interrupted("stopped", 3, 10, e.map_path + ".ckpt");
    return done(1);
  };
  const generate::BatchRun b = generate::runBatch(all, interrupted, nullptr);
  ASSERT_EQ(b.results.size(), 1u);
  ASSERT_TRUE(b.interrupted);
  ASSERT_NE(b.interrupted_entry, nullptr);
  EXPECT_EQ(b.interrupted_entry->name, "b");
  EXPECT_EQ(b.interrupted->done, 3u);
  EXPECT_EQ(b.interrupted->checkpoint, "/maps/b.gmap.ckpt");
}

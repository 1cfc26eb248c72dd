// SPDX-License-Identifier: MIT
// Sweep plans (pipeline/commands/sweep.hpp): --shard i/N is parsed strictly; the shards of a
// sweep partition its tasks (each task in exactly one shard, k mod N = i); the sweep's hash
// ignores output.file and nothing else; a plan journals what finishes and a resumed plan leaves
// only the rest to compute.
#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "command_support.hpp"
#include "pipeline/commands/registry.hpp"
#include "pipeline/commands/sweep.hpp"

namespace admix::pipeline {
namespace {

namespace fs = std::filesystem;

const fs::path kQuickstart = fs::path(ADMIX_SOURCE_DIR) / "configs" / "quickstart.toml";

config::Config quickstart(const std::vector<std::string>& sets = {}) {
  return config::load_config(make_impact_command().schema(), kQuickstart, sets);
}

TEST(Sweep, ShardSpecIsParsedStrictly) {
  const ShardSpec s = parse_shard("2/5");
  EXPECT_EQ(s.index, 2);
  EXPECT_EQ(s.count, 5);
  for (const char* bad : {"5/5", "-1/5", "1/0", "1", "1/", "/4", "a/4", "1/4x", "1//4", " 1/4"})
    EXPECT_THROW(parse_shard(bad), std::invalid_argument) << bad;
}

TEST(Sweep, ShardsPartitionTheTasks) {
  const config::Config cfg = quickstart();
  std::multiset<int> all;
  for (int i = 0; i < 4; ++i) {
    CommonOptions opts;
    opts.shard = std::to_string(i) + "/4";
    SweepPlan plan(cfg, opts, "impact", 10, test_support::scratch_file("sweep", "part_" + std::to_string(i) + ".h5"));
    EXPECT_TRUE(plan.shard());
    for (const int k : plan.pending()) {
      EXPECT_EQ(k % 4, i);
      all.insert(k);
    }
  }
  EXPECT_EQ(all, (std::multiset<int>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9}));
}

TEST(Sweep, HashIgnoresTheOutputFileOnly) {
  const auto h = sweep_hash(quickstart());
  EXPECT_EQ(h, sweep_hash(quickstart({"output.file=\"elsewhere.h5\""})));
  EXPECT_NE(h, sweep_hash(quickstart({"impact.seed=1"})));
  EXPECT_NE(h, sweep_hash(quickstart({"impact.n_directions=5"})));
}

TEST(Sweep, ResumedPlanLeavesOnlyTheUnfinishedTasks) {
  const config::Config cfg = quickstart();
  const fs::path out = test_support::scratch_file("sweep", "resumed.h5");
  const fs::path journal = out.string() + ".ckpt";
  {
    SweepPlan plan(cfg, CommonOptions{}, "impact", 6, out);
    EXPECT_EQ(plan.pending(), (std::vector<int>{0, 1, 2, 3, 4, 5}));
    plan.finished(4, {1, 2, 3});
    plan.finished(1, {});
  }  // killed: the journal stays
  ASSERT_TRUE(fs::exists(journal));
  CommonOptions again;
  again.resume = journal;
  SweepPlan plan(cfg, again, "impact", 6, out);
  EXPECT_EQ(plan.pending(), (std::vector<int>{0, 2, 3, 5}));
  for (const int k : plan.pending()) plan.finished(k, {static_cast<std::uint8_t>(k)});
  const Outcomes all = plan.collect();
  ASSERT_EQ(all.size(), 6u);
  EXPECT_EQ(all.at(4), (std::vector<std::uint8_t>{1, 2, 3}));
  EXPECT_EQ(all.at(5), (std::vector<std::uint8_t>{5}));
  plan.done();
  EXPECT_FALSE(fs::exists(journal));
  // A journal resumed under another share (a shard) is refused.
  { SweepPlan first(cfg, CommonOptions{}, "impact", 6, out); }
  CommonOptions shard = again;
  shard.shard = "0/2";
  EXPECT_THROW(SweepPlan(cfg, shard, "impact", 6, out), std::invalid_argument);
}

}  // namespace
}  // namespace admix::pipeline

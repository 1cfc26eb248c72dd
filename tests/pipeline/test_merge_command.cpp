// SPDX-License-Identifier: MIT
// `admix merge OUT SHARDS...` (pipeline/commands/merge_command.cpp) on the shards of `admix
// impact --shard i/N` and `admix dispersion --shard i/N`: the merged file equals one run's,
// dataset by dataset (wall-clock datasets aside), whatever the order of the shards; a missing or
// duplicate shard, shards of another config or count, and files that are no shards are bad input
// (exit 2) named in the message, and nothing is written.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "command_support.hpp"
#include "h5_diff_support.hpp"
#include "pipeline/io/h5.hpp"
#include "pipeline/io/impact_table.hpp"

namespace admix::pipeline {
namespace {

namespace fs = std::filesystem;
using test_support::admix;

fs::path scratch(const std::string& name) { return test_support::scratch_file("merge_command", name); }

const fs::path kQuickstart = fs::path(ADMIX_SOURCE_DIR) / "configs" / "quickstart.toml";

std::vector<std::string> impact(const fs::path& out, std::vector<std::string> more = {}) {
  std::vector<std::string> a{"impact", kQuickstart.string(), "-o", out.string(), "--quiet", "--threads", "2"};
  for (const char* s : {"agglomerate.n_primaries=30", "agglomerate.max_steps=30000", "impact.speeds=[0.5, 4.0]",
                        "impact.n_directions=4", "impact.max_steps=8000", "impact.check_interval=1000",
                        "impact.stable_checks=2", "snapshots.interval=1000", "snapshots.impacts=2"})
    a.insert(a.end(), {"--set", s});
  a.insert(a.end(), more.begin(), more.end());
  return a;
}

fs::path shard(int i, int n, const std::string& tag = "") {
  return scratch("impact" + tag + "_" + std::to_string(i) + "of" + std::to_string(n) + ".h5");
}

void run_ok(const std::vector<std::string>& args) {
  const auto r = admix(args);
  ASSERT_EQ(r.code, 0) << r.err;
}

TEST(MergeCommand, ImpactShardsMergeToTheSingleRun) {
  const fs::path single = scratch("single.h5");
  run_ok(impact(single));
  for (int i = 0; i < 3; ++i) run_ok(impact(shard(i, 3), {"--shard", std::to_string(i) + "/3"}));
  // A shard holds its own impacts (k mod 3 = i) and their rows of the table.
  {
    const io::H5Reader r(shard(1, 3));
    EXPECT_EQ(r.read_ints("/shard/task"), (std::vector<std::int64_t>{1, 4, 7}));
    EXPECT_EQ(io::read_impact_table(r).size(), 3u);
    EXPECT_FALSE(fs::exists(shard(1, 3).string() + ".ckpt"));
  }
  const fs::path merged = scratch("merged.h5");
  fs::remove(merged);
  run_ok({"merge", merged.string(), shard(2, 3).string(), shard(0, 3).string(), shard(1, 3).string(), "--quiet"});
  const test_support::H5Diff d = test_support::diff_h5(single, merged);
  EXPECT_TRUE(d.same()) << d.report();
  EXPECT_GT(d.compared, 60u) << d.report();
  // The merged file is an ordinary result: the shard header is not in it.
  EXPECT_FALSE(io::H5Reader(merged).exists("/shard"));

  // Bad sets of shards: exit 2, the problem named, nothing written.
  const fs::path out = scratch("refused.h5");
  fs::remove(out);
  auto refused = [&](std::vector<std::string> args, const std::string& says) {
    args.insert(args.begin(), {"merge", out.string()});
    const auto r = admix(args);
    EXPECT_EQ(r.code, 2) << says;
    EXPECT_NE(r.err.find(says), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out)) << says;
  };
  refused({shard(0, 3).string(), shard(1, 3).string()}, "missing shard 2/3");
  refused({shard(0, 3).string(), shard(1, 3).string(), shard(1, 3).string(), shard(2, 3).string()},
          "shard 1/3 given twice");
  refused({shard(0, 3).string(), shard(1, 3).string(), single.string()}, "not a shard file");
  run_ok(impact(shard(2, 3, "_seed9"), {"--shard", "2/3", "--set", "impact.seed=9"}));
  refused({shard(0, 3).string(), shard(1, 3).string(), shard(2, 3, "_seed9").string()}, "not shards of one sweep");
  EXPECT_FALSE(test_support::diff_h5(shard(2, 3), shard(2, 3, "_seed9")).same());  // the comparison sees a change
  run_ok(impact(shard(1, 2), {"--shard", "1/2"}));
  refused({shard(0, 3).string(), shard(1, 2).string(), shard(2, 3).string()}, "not shards of one sweep");
  EXPECT_EQ(admix(impact(scratch("bad_shard.h5"), {"--shard", "3/3"})).code, 2);
  EXPECT_EQ(admix(impact(scratch("bad_shard.h5"), {"--shard", "1-3"})).code, 2);
  EXPECT_FALSE(fs::exists(scratch("bad_shard.h5")));
}

TEST(MergeCommand, DispersionShardsOfACarrierSetMergeToTheSingleRun) {
  const fs::path set_config = test_support::two_carriers_config(scratch("set.toml"), false);
  const fs::path set = scratch("set.h5");
  run_ok({"carriers", set_config.string(), "-o", set.string(), "--quiet"});
  const fs::path config = fs::path(ADMIX_SOURCE_DIR) / "configs" / "dispersion" / "sphere.toml";
  auto dispersion = [&](const fs::path& out, std::vector<std::string> more) {
    std::vector<std::string> a{"dispersion", config.string(), "-o", out.string(), "--quiet", "--threads", "1"};
    for (const std::string& s : std::vector<std::string>{"carrier.radius=\"20 um\"", "dispersion.n_drug=20",
                                                         "dispersion.shell_thickness=\"2 um\"", "dispersion.speeds=[2.0, 4.0]",
                                                         "carrier.set=\"" + set.string() + "\""})
      a.insert(a.end(), {"--set", s});
    a.insert(a.end(), more.begin(), more.end());
    return a;
  };
  const fs::path single = scratch("dispersion_single.h5");
  run_ok(dispersion(single, {}));
  const fs::path s0 = scratch("dispersion_0of2.h5"), s1 = scratch("dispersion_1of2.h5");
  run_ok(dispersion(s0, {"--shard", "0/2"}));
  run_ok(dispersion(s1, {"--shard", "1/2"}));
  const fs::path merged = scratch("dispersion_merged.h5");
  run_ok({"merge", merged.string(), s1.string(), s0.string(), "--quiet"});
  const test_support::H5Diff d = test_support::diff_h5(single, merged);
  EXPECT_TRUE(d.same()) << d.report();
  EXPECT_GT(d.compared, 100u) << d.report();
}

}  // namespace
}  // namespace admix::pipeline

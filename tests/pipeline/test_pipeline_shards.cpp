// SPDX-License-Identifier: MIT
// `admix run PIPELINE --shard i/N` (pipeline/commands/pipeline_command.cpp): each share runs its
// mixer replicates (r mod N = i) and nothing else; together the shares leave the same replicate
// files, dataset by dataset (wall-clock datasets aside), as one run, and a run without --shard
// then finds every replicate cached. --shard with another --only, or on a pipeline without a
// mix stage, is a located error.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>

#include "command_support.hpp"
#include "h5_diff_support.hpp"

namespace admix::pipeline {
namespace {

namespace fs = std::filesystem;
using test_support::admix;

fs::path scratch(const std::string& name) { return test_support::scratch_file("pipeline_shards", name); }

fs::path write_pipeline() {
  const fs::path p = scratch("replicates.toml");
  std::ofstream(p) << "job = \"pipeline\"\n[pipeline]\nreplicates = 3\n[mix]\nconfig = \""
                   << (fs::path(ADMIX_SOURCE_DIR) / "configs/mix/couette_small.toml").string() << "\"\n"
                   << R"(set = ["couette.inner_radius=\"0.3 mm\"", "couette.outer_radius=\"0.42 mm\"", )"
                   << R"("couette.height=\"0.2 mm\"", "carrier.count=6", "load.agglomerates=3", )"
                   << R"("agglomerate.n_primaries=8", "agglomerate.dt_fraction=0.05", "mixer.settle_time=\"0.3 ms\"", )"
                   << R"("mixer.mix_time=\"0.6 ms\"", "mixer.sample_interval=\"0.2 ms\""])"
                   << "\n";
  return p;
}

std::vector<fs::path> replicates(const fs::path& dir) {
  std::vector<fs::path> out;
  if (fs::exists(dir))
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".h5") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

TEST(PipelineShards, SharesOfTheReplicatesMakeOneRun) {
  const fs::path config = write_pipeline();
  const fs::path shared = scratch("shared"), single = scratch("single");
  fs::remove_all(shared);
  fs::remove_all(single);
  auto run = [&](const fs::path& dir, std::vector<std::string> more) {
    std::vector<std::string> a{"run", config.string(), "-o", dir.string(), "--quiet", "--threads", "1", "--json"};
    a.insert(a.end(), more.begin(), more.end());
    return admix(a);
  };
  ASSERT_EQ(run(shared, {"--shard", "0/2"}).code, 0);
  EXPECT_EQ(replicates(shared).size(), 2u);  // replicates 0 and 2 (mixer.seed 1 and 3)
  ASSERT_EQ(run(shared, {"--shard", "1/2"}).code, 0);
  ASSERT_EQ(replicates(shared).size(), 3u);
  const auto again = run(shared, {});
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_NE(again.out.find("\"stages\": \"mix:cached\""), std::string::npos) << again.out;

  ASSERT_EQ(run(single, {}).code, 0);
  const auto a = replicates(shared), b = replicates(single);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].filename(), b[k].filename());  // the same configs, so the same hashes
    const test_support::H5Diff d = test_support::diff_h5(a[k], b[k]);
    EXPECT_TRUE(d.same()) << a[k] << ": " << d.report();
    EXPECT_GT(d.compared, 40u) << d.report();
  }

  const auto bad = run(scratch("bad"), {"--shard", "0/2", "--only", "pbm"});
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--shard"), std::string::npos) << bad.err;
  EXPECT_EQ(run(scratch("bad"), {"--shard", "2/2"}).code, 2);
}

}  // namespace
}  // namespace admix::pipeline

// SPDX-License-Identifier: MIT
// A sweep killed with SIGKILL in the middle and resumed from its journal (<result>.ckpt) ends in
// the same result file, dataset by dataset, as a sweep that was never interrupted (wall-clock
// datasets aside); the killed run leaves no result and no temporary file under the result's
// name, and its journal keeps the impacts it finished. A journal of another sweep is refused.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>

#include "command_support.hpp"
#include "h5_diff_support.hpp"
#include "pipeline/commands/registry.hpp"
#include "pipeline/io/h5.hpp"
#include "pipeline/io/impact_table.hpp"

namespace admix::pipeline {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) { return test_support::scratch_file("sweep_resume", name); }

const fs::path kQuickstart = fs::path(ADMIX_SOURCE_DIR) / "configs" / "quickstart.toml";

// 30 primaries, 2 speeds x 8 directions, snapshots of the first impact.
std::vector<std::string> sweep_sets() {
  return {"agglomerate.n_primaries=30", "agglomerate.max_steps=30000", "impact.speeds=[0.5, 4.0]", "impact.n_directions=8",
          "impact.max_steps=8000",      "impact.check_interval=1000",  "impact.stable_checks=2",  "snapshots.interval=1000"};
}

std::vector<std::string> cli(const fs::path& out) {
  std::vector<std::string> a{"impact", kQuickstart.string(), "-o", out.string(), "--quiet", "--threads", "1"};
  for (const auto& s : sweep_sets()) a.insert(a.end(), {"--set", s});
  return a;
}

int run_cli_args(std::vector<std::string> args) {
  args.insert(args.begin(), "admix");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  return run_cli(static_cast<int>(argv.size()), argv.data());
}

// Whole entries in a journal: each starts with the 8 magic bytes "AMXENTRY".
int journal_entries(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  const std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  int n = 0;
  for (auto p = s.find("AMXENTRY"); p != std::string::npos; p = s.find("AMXENTRY", p + 1)) ++n;
  return n;
}

TEST(SweepResume, KilledImpactSweepResumesToTheSameFile) {
  const fs::path straight = scratch("straight.h5");
  ASSERT_EQ(run_cli_args(cli(straight)), 0);
  EXPECT_FALSE(fs::exists(straight.string() + ".ckpt"));  // the journal goes once the result is committed

  const fs::path killed = scratch("killed.h5");
  const fs::path journal = killed.string() + ".ckpt";
  fs::remove(killed);
  fs::remove(journal);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) _exit(run_cli_args(cli(killed)));
  // Kill it once three impacts are journalled (of 16).
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - t0 < std::chrono::seconds(120) && journal_entries(journal) < 3)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the sweep ended before it was killed; make it longer";
  const int finished = journal_entries(journal);
  ASSERT_GE(finished, 3);
  ASSERT_LT(finished, 16);
  EXPECT_FALSE(fs::exists(killed));  // nothing under the result's name
  for (const auto& e : fs::directory_iterator(killed.parent_path()))
    EXPECT_EQ(e.path().filename().string().find("killed.h5.tmp"), std::string::npos) << e.path();

  std::vector<std::string> resume = cli(killed);
  resume.insert(resume.end(), {"--resume", journal.string()});
  ASSERT_EQ(run_cli_args(resume), 0);
  EXPECT_FALSE(fs::exists(journal));
  const test_support::H5Diff d = test_support::diff_h5(straight, killed);
  EXPECT_TRUE(d.same()) << d.report();
  EXPECT_GT(d.compared, 60u) << d.report();  // the table, the agglomerate, the snapshots, the summaries
  const auto table = io::read_impact_table(io::H5Reader(killed));
  ASSERT_EQ(table.size(), 16u);

  // A journal of another sweep (another seed) is refused: exit 2, nothing written.
  const pid_t again = fork();
  ASSERT_GE(again, 0);
  if (again == 0) _exit(run_cli_args(cli(killed)));
  while (std::chrono::steady_clock::now() - t0 < std::chrono::seconds(240) && journal_entries(journal) < 1)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  kill(again, SIGKILL);
  waitpid(again, &status, 0);
  const fs::path wrong = scratch("wrong.h5");
  fs::remove(wrong);
  std::vector<std::string> bad = cli(wrong);
  bad.insert(bad.end(), {"--set", "impact.seed=9", "--resume", journal.string()});
  EXPECT_EQ(run_cli_args(bad), 2);
  EXPECT_FALSE(fs::exists(wrong));
}

}  // namespace
}  // namespace admix::pipeline

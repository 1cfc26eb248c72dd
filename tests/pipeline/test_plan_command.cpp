// SPDX-License-Identifier: MIT
// `admix plan slurm CONFIG --shards N` (pipeline/commands/plan_command.cpp): the script submits
// a job array of N shards and the merge job held on it (afterok). Run here with a stand-in
// `sbatch` that records each job's options and text and prints a job id, the recorded jobs are
// then run as Slurm would (each array task with its SLURM_ARRAY_TASK_ID, then the merge), and
// their result equals one run of the sweep, dataset by dataset (wall-clock datasets aside). A
// config that is no sweep, or has an error, is refused (exit 2) and no script is written.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "command_support.hpp"
#include "h5_diff_support.hpp"

namespace admix::pipeline {
namespace {

namespace fs = std::filesystem;

const fs::path kAdmix = fs::path(ADMIX_BINARY_DIR) / "admix";

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

int shell(const std::string& command) {
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(PlanCommand, SlurmScriptRunsTheShardsThenTheMerge) {
  const fs::path dir = test_support::scratch_file("plan_command", "");
  fs::remove_all(dir);
  fs::create_directories(dir / "bin");
  // A small sweep config of its own (4 impacts), its result in this folder.
  const fs::path config = dir / "sweep.toml";
  std::string text = slurp(fs::path(ADMIX_SOURCE_DIR) / "configs" / "quickstart.toml");
  const auto at = text.find("\"quickstart.h5\"");
  ASSERT_NE(at, std::string::npos);
  std::ofstream(config) << text.replace(at, 15, "\"sweep.h5\"");
  const std::string sets =
      " --set agglomerate.n_primaries=30 --set agglomerate.max_steps=30000 --set 'impact.speeds=[0.5, 4.0]'"
      " --set impact.n_directions=2 --set impact.max_steps=8000 --set impact.check_interval=1000"
      " --set impact.stable_checks=2";
  const std::string in_dir = "cd '" + dir.string() + "' && ";
  // Stand-in sbatch: job n's options in job_n.args, its text in job_n.sh; prints n.
  std::ofstream(dir / "bin" / "sbatch") << "#!/usr/bin/env bash\nn=$(( $(ls \"$(dirname \"$0\")\"/../job_*.sh 2>/dev/null | wc -l) + 1 ))\n"
                                           "echo \"$@\" > \"$(dirname \"$0\")/../job_${n}.args\"\n"
                                           "cat > \"$(dirname \"$0\")/../job_${n}.sh\"\necho \"${n}\"\n";
  fs::permissions(dir / "bin" / "sbatch", fs::perms::owner_all);

  ASSERT_EQ(shell(in_dir + "'" + kAdmix.string() + "' plan slurm sweep.toml --shards 2" + sets + " > /dev/null"), 0);
  const fs::path script = dir / "sweep_slurm.sh";
  ASSERT_TRUE(fs::exists(script));
  ASSERT_EQ(shell("bash -n '" + script.string() + "'"), 0);
  ASSERT_EQ(shell(in_dir + "PATH='" + (dir / "bin").string() + "':$PATH bash sweep_slurm.sh > submit.out"), 0);
  const std::string array = slurp(dir / "job_1.args"), merge = slurp(dir / "job_2.args");
  EXPECT_NE(array.find("--array=0-1"), std::string::npos) << array;
  EXPECT_NE(merge.find("--dependency=afterok:1"), std::string::npos) << merge;
  EXPECT_NE(slurp(dir / "submit.out").find("merge 2"), std::string::npos);
  // Slurm's part: the array tasks (from the folder the script submitted them in), then the merge.
  for (int i = 0; i < 2; ++i)
    ASSERT_EQ(shell(in_dir + "SLURM_ARRAY_TASK_ID=" + std::to_string(i) + " bash job_1.sh"), 0) << i;
  EXPECT_TRUE(fs::exists(dir / "shards" / "sweep_shard_1_of_2.h5"));
  ASSERT_EQ(shell(in_dir + "bash job_2.sh > /dev/null"), 0);
  ASSERT_EQ(shell(in_dir + "'" + kAdmix.string() + "' impact sweep.toml -o single.h5 --quiet" + sets), 0);
  const test_support::H5Diff d = test_support::diff_h5(dir / "single.h5", dir / "sweep.h5");
  EXPECT_TRUE(d.same()) << d.report();
  EXPECT_GT(d.compared, 40u) << d.report();

  // No sweep, or a bad key: exit 2 and no script.
  fs::remove(script);
  std::ofstream(dir / "mix.toml") << "job = \"mix\"\n";
  EXPECT_EQ(shell(in_dir + "'" + kAdmix.string() + "' plan slurm mix.toml --shards 2 -o mix_slurm.sh 2> /dev/null"), 2);
  EXPECT_FALSE(fs::exists(dir / "mix_slurm.sh"));
  EXPECT_EQ(shell(in_dir + "'" + kAdmix.string() + "' plan slurm sweep.toml --shards 2 --set impact.seed=-1 2> /dev/null"), 2);
  EXPECT_FALSE(fs::exists(script));
}

}  // namespace
}  // namespace admix::pipeline

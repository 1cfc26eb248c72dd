// SPDX-License-Identifier: MIT
// `mpirun -n 2 admix impact CONFIG` (pipeline/commands/mpi_ranks.hpp): the ranks share the
// impacts and rank 0 writes one result equal to a single process's, dataset by dataset
// (wall-clock datasets aside); no rank leaves a journal or a temporary file. A command that is no
// sweep is refused under mpirun (exit 2). Runs the admix binary under Debian's OpenMPI mpirun
// (allowed as root, oversubscribed: two ranks on any core count).
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "command_support.hpp"
#include "h5_diff_support.hpp"

namespace admix::pipeline {
namespace {

namespace fs = std::filesystem;

int shell(const std::string& command) {
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

const std::string kMpirun =
    "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1 "
    "OMPI_MCA_btl_vader_single_copy_mechanism=none mpirun -n 2 ";

TEST(ImpactMpi, TwoRanksWriteTheSingleProcessResult) {
  ASSERT_EQ(shell("command -v mpirun > /dev/null"), 0) << "mpirun (openmpi-bin) is needed: scripts/setup.sh installs it";
  const fs::path dir = test_support::scratch_file("impact_mpi", "");
  const std::string admix = (fs::path(ADMIX_BINARY_DIR) / "admix").string();
  const std::string config = (fs::path(ADMIX_SOURCE_DIR) / "configs" / "quickstart.toml").string();
  const std::string sets =
      " --set agglomerate.n_primaries=30 --set agglomerate.max_steps=30000 --set 'impact.speeds=[0.5, 4.0]'"
      " --set impact.n_directions=3 --set impact.max_steps=8000 --set impact.check_interval=1000"
      " --set impact.stable_checks=2 --set snapshots.interval=1000 --set snapshots.impacts=2 --quiet --threads 1";
  const fs::path single = dir / "single.h5", ranks = dir / "ranks.h5";
  fs::remove(ranks);
  ASSERT_EQ(shell("'" + admix + "' impact '" + config + "' -o '" + single.string() + "'" + sets), 0);
  ASSERT_EQ(shell(kMpirun + "'" + admix + "' impact '" + config + "' -o '" + ranks.string() + "'" + sets), 0);
  const test_support::H5Diff d = test_support::diff_h5(single, ranks);
  EXPECT_TRUE(d.same()) << d.report();
  EXPECT_GT(d.compared, 60u) << d.report();
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    EXPECT_EQ(name.find(".ckpt"), std::string::npos) << name;
    EXPECT_EQ(name.find(".tmp-"), std::string::npos) << name;
  }
  // Not a sweep: every rank refuses, exit 2.
  EXPECT_EQ(shell(kMpirun + "'" + admix + "' agglomerate '" + config + "' -o '" + (dir / "agg.h5").string() +
                  "' --quiet 2> /dev/null"),
            2);
  EXPECT_FALSE(fs::exists(dir / "agg.h5"));
}

}  // namespace
}  // namespace admix::pipeline

// SPDX-License-Identifier: MIT
// `admix agglomerate` and `admix impact` end to end: the quickstart config (shrunk by --set
// overrides) writes the impact table, the agglomerate and particle snapshots; the table is the
// same for 1 and 2 threads; a stored agglomerate is reused; bad input (no directions, an
// unreadable agglomerate file, overlapping primaries) is refused and overwrites nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "command_support.hpp"
#include "pipeline/commands/registry.hpp"
#include "pipeline/config/config.hpp"
#include "pipeline/io/agglomerate_io.hpp"
#include "pipeline/io/h5.hpp"
#include "pipeline/io/impact_table.hpp"

namespace admix::pipeline {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) { return test_support::scratch_file("impact", name); }

const fs::path kQuickstart = fs::path(ADMIX_SOURCE_DIR) / "configs" / "quickstart.toml";
const fs::path kAgglomerate = fs::path(ADMIX_SOURCE_DIR) / "configs" / "impact" / "agglomerate.toml";

// A smaller quickstart: 30 primaries, 2 speeds x 2 directions.
std::vector<std::string> small(std::vector<std::string> more = {}) {
  std::vector<std::string> o{"agglomerate.n_primaries=30", "agglomerate.max_steps=30000", "impact.speeds=[0.5, 4.0]",
                             "impact.n_directions=2",       "impact.max_steps=8000",        "impact.check_interval=1000",
                             "impact.stable_checks=2",      "snapshots.interval=1000"};
  o.insert(o.end(), more.begin(), more.end());
  return o;
}

std::string run(const Command& cmd, const fs::path& config_file, const fs::path& out, const std::vector<std::string>& overrides,
                int threads = 1) {
  return test_support::run_json(cmd, config_file, out, overrides, threads);
}

using test_support::json_number;

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(ImpactCommand, QuickstartWritesTableAgglomerateAndSnapshots) {
  const fs::path out = scratch("quick.h5");
  const std::string json = run(make_impact_command(), kQuickstart, out, small());
  EXPECT_EQ(json_number(json, "n_impacts"), 4.0);
  for (const char* k : {"capture_ratio_mean", "largest_fragment_mean"}) {
    EXPECT_GE(json_number(json, k), 0.0);
    EXPECT_LE(json_number(json, k), 1.0);
  }
  EXPECT_GT(json_number(json, "particle_steps_per_s"), 0.0);
  EXPECT_GT(json_number(json, "max_overlap_m"), 0.0);

  io::H5Reader r(out);
  const auto table = io::read_impact_table(r);
  ASSERT_EQ(table.size(), 4u);
  double capture = 0.0;
  for (const auto& rec : table) {
    capture += rec.capture_ratio / 4.0;
    EXPECT_EQ(rec.n_primaries, 30);
    EXPECT_NEAR(std::hypot(rec.direction[0], rec.direction[1], rec.direction[2]), 1.0, 1e-12);
  }
  EXPECT_NEAR(capture, json_number(json, "capture_ratio_mean"), 1e-12);
  EXPECT_TRUE(r.exists("/agglomerate/position"));
  EXPECT_TRUE(r.exists("/particles/impact_0000/position/value"));
  EXPECT_FALSE(r.exists("/particles/impact_0001"));
  const auto dims = r.dims("/particles/impact_0000/position/value");
  ASSERT_EQ(dims.size(), 3u);
  EXPECT_GE(dims[0], 2u);   // at least the start and the end
  EXPECT_EQ(dims[1], 31u);  // primaries and the carrier
}

TEST(ImpactCommand, TableIdenticalForOneAndTwoThreads) {
  run(make_impact_command(), kQuickstart, scratch("t1.h5"), small(), 1);
  run(make_impact_command(), kQuickstart, scratch("t2.h5"), small(), 2);
  io::H5Reader a(scratch("t1.h5"));
  io::H5Reader b(scratch("t2.h5"));
  for (const char* col : {"damage_ratio", "capture_ratio", "largest_fragment_fraction", "max_overlap_m", "direction"})
    EXPECT_EQ(a.read_doubles(std::string("/impacts/") + col), b.read_doubles(std::string("/impacts/") + col)) << col;
  EXPECT_EQ(a.read_ints("/impacts/fragment_sizes"), b.read_ints("/impacts/fragment_sizes"));
  EXPECT_EQ(a.read_ints("/impacts/steps"), b.read_ints("/impacts/steps"));
}

TEST(ImpactCommand, StoredAgglomerateIsReused) {
  const fs::path agg = scratch("agg.h5");
  const std::string aj = run(make_agglomerate_command(), kAgglomerate, agg,
                              {"agglomerate.n_primaries=25", "agglomerate.max_steps=30000"});
  EXPECT_EQ(json_number(aj, "n_particles"), 25.0);
  EXPECT_GT(json_number(aj, "coordination_number"), 1.9);  // connected: at least a tree
  EXPECT_GT(json_number(aj, "packing_fraction"), 0.1);
  EXPECT_GT(json_number(aj, "radius_of_gyration_m"), 2.5e-6);
  const dem::Agglomerate stored = io::read_agglomerate(agg);
  EXPECT_EQ(stored.n_particles, 25);
  EXPECT_NEAR(stored.radius_of_gyration_m, json_number(aj, "radius_of_gyration_m"), 1e-12);
  const std::string ij = run(make_impact_command(), kQuickstart, scratch("reuse.h5"),
                             small({"agglomerate.file=\"" + agg.string() + "\""}));
  EXPECT_EQ(json_number(ij, "n_primaries"), 25.0);
}

TEST(ImpactCommand, BadInputIsRefusedAndOverwritesNothing) {
  const Command cmd = make_impact_command();
  // Zero directions: a located config error.
  EXPECT_THROW(config::load_config(cmd.schema(), kQuickstart, {"impact.n_directions=0"}), config::InputError);

  const fs::path out = scratch("keep.h5");
  { std::ofstream(out) << "an earlier result"; }
  // An unreadable agglomerate file.
  const fs::path junk = scratch("junk.h5");
  { std::ofstream(junk) << "not hdf5"; }
  try {
    run(cmd, kQuickstart, out, small({"agglomerate.file=\"" + junk.string() + "\""}));
    FAIL() << "an unreadable agglomerate file must be refused";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(junk.string()), std::string::npos) << e.what();
  }
  // A stored agglomerate whose primaries overlap by 1 um.
  dem::Agglomerate bad;
  bad.primary.radius = 2.5e-6;
  bad.positions = {Eigen::Vector3d::Zero(), Eigen::Vector3d(4e-6, 0, 0)};
  bad.radii = {2.5e-6, 2.5e-6};
  dem::measure_structure(bad, 1);
  const fs::path bad_file = scratch("overlap.h5");
  {
    io::H5Writer w(bad_file);
    io::write_agglomerate(w, bad);
    w.commit();
  }
  try {
    run(cmd, kQuickstart, out, small({"agglomerate.file=\"" + bad_file.string() + "\""}));
    FAIL() << "overlapping primaries must be refused";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("overlap"), std::string::npos) << e.what();
  }
  EXPECT_EQ(slurp(out), "an earlier result");
}

}  // namespace
}  // namespace admix::pipeline

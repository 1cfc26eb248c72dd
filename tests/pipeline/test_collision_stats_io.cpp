// SPDX-License-Identifier: MIT
// A mixer's collision statistics in HDF5 (/observables/mix/collision_stats): exact round trip,
// a unit on every dataset, errors that name the file and list every problem, and an `admix pbm`
// run that takes its rates and f(V) from a stats file ([collision_stats] file) giving the same
// numbers as the same rates typed by hand.
#include "command_support.hpp"

#include "pipeline/commands/registry.hpp"
#include "pipeline/io/collision_stats_io.hpp"
#include "pipeline/io/h5.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

namespace admix::pipeline {
namespace {

namespace fs = std::filesystem;
using test_support::json_number;
using test_support::scratch_file;

records::CollisionStats sample_stats() {
  records::CollisionStats s;
  s.n_carriers = 40;
  s.duration_s = 0.25;
  s.carrier_carrier_rate_per_s = 120.0;
  s.carrier_wall_rate_per_s = 35.5;
  s.agglomerate_carrier_rate_per_s = 8.0;
  s.speed_bin_edges_m_s = {0.5, 1.5, 3.0};
  s.speed_probability = {0.75, 0.25};
  s.cluster_size_edges = {2, 10, 81};
  s.cluster_carrier_rate_per_s = {1.5, 6.5};
  s.free_clusters_per_carrier = {0.25, 0.75};
  s.speed_by_class = {{"carrier-carrier", {0.0, 0.1, 0.2, 0.4}, {0.5, 0.3, 0.2}, 3000, 0.12},
                      {"carrier-wall", {0.0, 0.5}, {1.0}, 880, 0.2},
                      {"cluster-carrier", {0.5, 1.5, 3.0}, {0.75, 0.25}, 200, 1.3}};
  s.mode = "full";
  return s;
}

void write_stats(const fs::path& path, const records::CollisionStats& s) {
  io::H5Writer w(path);
  io::write_collision_stats(w, s);
  w.commit();
}

// A statistics group written by hand with the fields of the first layout only (rates, f(V),
// cluster-size rates), as an older or a faulty writer would leave it.
void write_rates_only(const fs::path& path, double carrier_wall_rate, const std::vector<double>& probability,
                      const std::vector<std::int64_t>& cluster_edges, const std::vector<double>& cluster_rates) {
  io::H5Writer w(path);
  const std::string g = io::kCollisionStatsGroup;
  w.group(g);
  w.attribute(g, "layout_version", std::int64_t{1});
  w.attribute(g, "mode", std::string("full"));
  w.attribute(g, "n_carriers", std::int64_t{40});
  w.attribute(g, "duration_s", 0.25);
  w.attribute(g, "carrier_carrier_rate_per_s", 120.0);
  w.attribute(g, "carrier_wall_rate_per_s", carrier_wall_rate);
  w.attribute(g, "agglomerate_carrier_rate_per_s", 8.0);
  w.write(g + "/speed_bin_edges_m_s", std::vector<double>{0.5, 1.5, 3.0});
  w.write(g + "/speed_probability", probability);
  w.write(g + "/cluster_size_edges", cluster_edges);
  w.write(g + "/cluster_carrier_rate_per_s", cluster_rates);
  w.commit();
}

TEST(CollisionStatsIo, RoundTripIsExactAndEveryDatasetHasAUnit) {
  const fs::path path = scratch_file("collision_stats", "mix.h5");
  records::CollisionStats in = sample_stats();
  // Every contact begin beside the collisions.
  in.carrier_carrier_contact_rate_per_s = 150.0;
  in.carrier_wall_contact_rate_per_s = 400.25;
  in.agglomerate_carrier_contact_rate_per_s = 9.5;
  in.collision_gap_fraction = 0.01;
  in.cluster_carrier_contact_rate_per_s = {2.0, 7.5};
  in.speed_by_class[1].n_contact_begins = 9000;
  in.speed_by_class[1].contact_probability = {1.0};
  write_stats(path, in);
  const records::CollisionStats out = io::read_collision_stats(path);
  EXPECT_EQ(out.carrier_carrier_contact_rate_per_s, in.carrier_carrier_contact_rate_per_s);
  EXPECT_EQ(out.carrier_wall_contact_rate_per_s, in.carrier_wall_contact_rate_per_s);
  EXPECT_EQ(out.agglomerate_carrier_contact_rate_per_s, in.agglomerate_carrier_contact_rate_per_s);
  EXPECT_EQ(out.collision_gap_fraction, in.collision_gap_fraction);
  EXPECT_EQ(out.cluster_carrier_contact_rate_per_s, in.cluster_carrier_contact_rate_per_s);
  EXPECT_EQ(out.speed_by_class[1].n_contact_begins, 9000);
  EXPECT_EQ(out.speed_by_class[1].contact_probability, in.speed_by_class[1].contact_probability);
  // A class written without its contact begins reads them as its collisions (older results).
  EXPECT_EQ(out.speed_by_class[0].n_contact_begins, in.speed_by_class[0].n_events);
  EXPECT_EQ(out.speed_by_class[0].contact_probability, in.speed_by_class[0].probability);
  EXPECT_EQ(out.n_carriers, in.n_carriers);
  EXPECT_EQ(out.duration_s, in.duration_s);
  EXPECT_EQ(out.carrier_carrier_rate_per_s, in.carrier_carrier_rate_per_s);
  EXPECT_EQ(out.carrier_wall_rate_per_s, in.carrier_wall_rate_per_s);
  EXPECT_EQ(out.agglomerate_carrier_rate_per_s, in.agglomerate_carrier_rate_per_s);
  EXPECT_EQ(out.speed_bin_edges_m_s, in.speed_bin_edges_m_s);
  EXPECT_EQ(out.speed_probability, in.speed_probability);
  EXPECT_EQ(out.cluster_size_edges, in.cluster_size_edges);
  EXPECT_EQ(out.cluster_carrier_rate_per_s, in.cluster_carrier_rate_per_s);
  EXPECT_EQ(out.free_clusters_per_carrier, in.free_clusters_per_carrier);
  EXPECT_EQ(out.mode, in.mode);
  ASSERT_EQ(out.speed_by_class.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(out.speed_by_class[i].pair_class, in.speed_by_class[i].pair_class);
    EXPECT_EQ(out.speed_by_class[i].bin_edges_m_s, in.speed_by_class[i].bin_edges_m_s);
    EXPECT_EQ(out.speed_by_class[i].probability, in.speed_by_class[i].probability);
    EXPECT_EQ(out.speed_by_class[i].n_events, in.speed_by_class[i].n_events);
    EXPECT_EQ(out.speed_by_class[i].mean_m_s, in.speed_by_class[i].mean_m_s);
  }
  const io::H5Reader r(path);
  const std::string g = io::kCollisionStatsGroup;
  EXPECT_EQ(r.attribute_string(g + "/speed_bin_edges_m_s", "unit"), "m s-1");
  EXPECT_EQ(r.attribute_string(g + "/cluster_carrier_rate_per_s", "unit"), "s-1");
  EXPECT_EQ(r.attribute_string(g + "/speed_probability", "unit"), "1");
  EXPECT_EQ(r.attribute_string(g + "/cluster_size_edges", "unit"), "1");
  EXPECT_EQ(r.attribute_string(g + "/by_class/carrier-wall/bin_edges_m_s", "unit"), "m s-1");
  EXPECT_EQ(r.attribute_string(g + "/by_class/carrier-wall/probability", "unit"), "1");
  EXPECT_EQ(r.attribute_string(g + "/cluster_carrier_contact_rate_per_s", "unit"), "s-1");
  EXPECT_EQ(r.attribute_string(g + "/by_class/carrier-wall/contact_probability", "unit"), "1");
}

TEST(CollisionStatsIo, BadFilesAreRefusedNamingTheFileWithEveryProblem) {
  const fs::path missing = scratch_file("collision_stats", "nothing_here.h5");
  fs::remove(missing);
  try {
    io::read_collision_stats(missing);
    FAIL() << "a missing file must be refused";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(missing.string()), std::string::npos) << e.what();
  }
  const fs::path empty = scratch_file("collision_stats", "no_stats.h5");
  {
    io::H5Writer w(empty);
    w.write("/observables/other", std::vector<double>{1.0});
    w.commit();
  }
  try {
    io::read_collision_stats(empty);
    FAIL() << "a file without statistics must be refused";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(empty.string()), std::string::npos) << m;
    EXPECT_NE(m.find("/observables/mix/collision_stats is missing"), std::string::npos) << m;
  }
  // Two defects at once, both reported.
  const fs::path bad = scratch_file("collision_stats", "bad.h5");
  {
    // Written by hand, as a faulty writer would: probabilities that sum to 0.9, a negative rate.
    write_rates_only(bad, -1.0, {0.7, 0.2}, {}, {});
  }
  try {
    io::read_collision_stats(bad);
    FAIL() << "bad statistics must be refused";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(bad.string()), std::string::npos) << m;
    EXPECT_NE(m.find("probabilities sum to 0.9, not 1"), std::string::npos) << m;
    EXPECT_NE(m.find("carrier_wall_rate_per_s = -1 is not a finite non-negative number"), std::string::npos) << m;
  }
  // The writer refuses a histogram whose sizes disagree.
  records::CollisionStats s = sample_stats();
  s.speed_probability = {1.0};
  io::H5Writer w(scratch_file("collision_stats", "never.h5"));
  EXPECT_THROW(io::write_collision_stats(w, s), std::invalid_argument);
}

// A result written before collisions were told from contact begins has rates only: its contact
// rates read as those rates (every begin was counted), its gap fraction as 0, and its cluster
// contact rates as its cluster rates.
TEST(CollisionStatsIo, OlderResultsReadTheirRatesAsContactBegins) {
  const fs::path old = scratch_file("collision_stats", "before_collisions.h5");
  write_rates_only(old, 35.5, {0.75, 0.25}, {2, 10, 81}, {1.5, 6.5});
  const records::CollisionStats s = io::read_collision_stats(old);
  EXPECT_EQ(s.carrier_carrier_contact_rate_per_s, 120.0);
  EXPECT_EQ(s.carrier_wall_contact_rate_per_s, 35.5);
  EXPECT_EQ(s.agglomerate_carrier_contact_rate_per_s, 8.0);
  EXPECT_EQ(s.collision_gap_fraction, 0.0);
  EXPECT_EQ(s.cluster_carrier_contact_rate_per_s, (std::vector<double>{1.5, 6.5}));
  EXPECT_TRUE(s.free_clusters_per_carrier.empty());
}

struct CliRun {
  int rc = -1;
  std::string out, err;
};

CliRun admix(std::vector<std::string> args) {
  args.insert(args.begin(), "admix");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  CliRun r;
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  r.rc = run_cli(static_cast<int>(argv.size()), argv.data());
  r.out = ::testing::internal::GetCapturedStdout();
  r.err = ::testing::internal::GetCapturedStderr();
  return r;
}

// A PBM with parametric kernels at 1 and 2 m/s; rates and f(V) either typed or from the file.
std::string pbm_config(const std::string& rates) {
  return "job = \"pbm\"\nreference_frequency = \"8 Hz\"\n"
         "[output]\nfile = \"pbm.h5\"\ntimes = [\"0.5 s\", \"2 s\"]\n"
         "[population]\nn_carriers = 40\n[population.carriers.c]\nid = 0\nradius = \"50 um\"\n"
         "[population.clusters]\nsizes = [20]\nper_carrier = [1.0]\n" + rates +
         "[kernels]\nfragment_law = \"binary_uniform\"\n"
         "[[kernels.groups]]\ncarrier_id = 0\nspeed = \"1 m/s\"\nn_primaries = 20\ncapture_alpha = 6.0\ncapture_beta = 2.0\n"
         "[[kernels.groups]]\ncarrier_id = 0\nspeed = \"2 m/s\"\nn_primaries = 20\ncapture_alpha = 2.0\ncapture_beta = 4.0\n"
         "[solver]\nrtol = 1e-10\natol = 1e-14\n";
}

TEST(CollisionStatsIo, PbmTakesItsRatesAndSpeedsFromAStatsFile) {
  const fs::path stats = scratch_file("collision_stats", "mix_for_pbm.h5");
  write_stats(stats, sample_stats());
  const fs::path from_file = scratch_file("collision_stats", "from_file.toml");
  std::ofstream(from_file) << pbm_config("[rates]\nexchange_transfer = 0.1\n[collision_stats]\nfile = \"" + stats.string() + "\"\n");
  // The same rates by hand: impacts 8 Hz, exchange 120 Hz, f(V) 0.75 / 0.25 on 0.5-1.5-3 m/s.
  const fs::path typed = scratch_file("collision_stats", "typed.toml");
  std::ofstream(typed) << pbm_config("[rates]\nimpact = \"8 Hz\"\nexchange = \"120 Hz\"\nexchange_transfer = 0.1\n"
                                     "[speeds]\nbin_edges = [\"0.5 m/s\", \"1.5 m/s\", \"3 m/s\"]\nprobability = [0.75, 0.25]\n");
  const CliRun a = admix({"pbm", from_file.string(), "-o", scratch_file("collision_stats", "a.h5").string(), "--json"});
  const CliRun b = admix({"pbm", typed.string(), "-o", scratch_file("collision_stats", "b.h5").string(), "--json"});
  ASSERT_EQ(a.rc, 0) << a.err;
  ASSERT_EQ(b.rc, 0) << b.err;
  const std::string ja = a.out.substr(a.out.rfind('{')), jb = b.out.substr(b.out.rfind('{'));
  const double ma = json_number(ja, "final_mixing_index"), mb = json_number(jb, "final_mixing_index");
  EXPECT_GT(ma, 0.05);  // the run did mix: impacts and exchange both acted
  EXPECT_NEAR(ma, mb, 1e-12 * std::abs(mb));
  EXPECT_NEAR(json_number(ja, "final_free_fraction"), json_number(jb, "final_free_fraction"), 1e-12);
  EXPECT_LE(json_number(ja, "mass_drift"), 1e-12);
  // A rate typed as well as taken from the file is refused at its key, nothing written.
  std::ofstream(from_file) << pbm_config("[rates]\nimpact = \"3 Hz\"\n[collision_stats]\nfile = \"" + stats.string() + "\"\n");
  const fs::path never = scratch_file("collision_stats", "never_pbm.h5");
  fs::remove(never);
  const CliRun c = admix({"pbm", from_file.string(), "-o", never.string()});
  EXPECT_EQ(c.rc, 2);
  EXPECT_NE(c.err.find(from_file.string() + ":15:"), std::string::npos) << c.err;  // the rates.impact line
  EXPECT_NE(c.err.find("key 'rates.impact': is taken from collision_stats.file"), std::string::npos) << c.err;
  EXPECT_FALSE(fs::exists(never));
}

}  // namespace
}  // namespace admix::pipeline

// SPDX-License-Identifier: MIT
// `admix dispersion` end to end: configs/dispersion/sphere.toml shrunk by --set overrides writes
// the unit, the runs and the carrier x speed summary; a small carrier set with log-normal site
// energies, built on the fly from a carriers .toml, gives per-carrier groups whose contact-point
// histogram, layers and F_C distributions agree with each other and whose site-energy check is
// stored; the shipped multisphere configs load against the schema; an unknown carrier is a
// located config error naming the names the set has.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <string>

#include "command_support.hpp"
#include "pipeline/commands/registry.hpp"
#include "pipeline/config/config.hpp"
#include "pipeline/io/h5.hpp"

namespace admix::pipeline {
namespace {

namespace fs = std::filesystem;
using test_support::json_number;

fs::path scratch(const std::string& name) { return test_support::scratch_file("dispersion_command", name); }

// The first number of a list "key": [x, ...] in a flat JSON line.
double first_of_list(const std::string& json, const std::string& key) {
  const std::string tag = "\"" + key + "\": [";
  const auto p = json.find(tag);
  if (p == std::string::npos) {
    ADD_FAILURE() << "no list " << key << " in " << json;
    return std::nan("");
  }
  return std::stod(json.substr(p + tag.size()));
}

const fs::path kConfigs = fs::path(ADMIX_SOURCE_DIR) / "configs" / "dispersion";

// A 20 um carrier with 20 drug: a few seconds per run.
std::vector<std::string> small(std::vector<std::string> more = {}) {
  std::vector<std::string> o{"carrier.radius=\"20 um\"", "dispersion.n_drug=20", "dispersion.shell_thickness=\"2 um\"",
                             "dispersion.speeds=[3.0]"};
  o.insert(o.end(), more.begin(), more.end());
  return o;
}

// Two coarse 40 um carriers: a sphere (one sub-sphere) and a D2 = 0.1 body, every sub-sphere
// with a log-normal site Gamma (median 0.01 J/m^2, gsd 1.5).
fs::path carriers_config() { return test_support::two_carriers_config(scratch("set.toml"), true); }

TEST(DispersionCommand, SphereConfigWritesUnitRunsAndSummary) {
  const fs::path out = scratch("sphere.h5");
  const std::string json =
      test_support::run_json(make_dispersion_command(), kConfigs / "sphere.toml", out, small(), 1);
  EXPECT_EQ(json_number(json, "n_carriers"), 1.0);
  EXPECT_EQ(json_number(json, "n_runs"), 1.0);
  EXPECT_NE(json.find("\"carrier_names\": \"sphere\""), std::string::npos) << json;
  io::H5Reader r(out);
  EXPECT_EQ(r.read_ints("/dispersion/unit/before/n_attached"), std::vector<std::int64_t>{20});
  const auto cp = r.read_ints("/dispersion/3/after/contact_points");
  ASSERT_EQ(cp.size(), 4u);
  EXPECT_EQ(cp[2] + cp[3], 0);  // a sphere gives one point per drug
  const auto attached = r.read_ints("/dispersion/3/after/n_attached");
  EXPECT_EQ(std::accumulate(cp.begin(), cp.end(), std::int64_t{0}), attached[0]);
  const auto ratio = r.read_doubles("/dispersion/summary/dispersion_ratio");
  ASSERT_EQ(ratio.size(), 1u);
  EXPECT_DOUBLE_EQ(ratio[0], r.read_doubles("/dispersion/3/dispersion_ratio")[0]);
  EXPECT_DOUBLE_EQ(ratio[0], first_of_list(json, "dispersion_ratio"));
  // Momentum before the wall: (m_c + m_d) V along -z.
  const double m = r.read_doubles("/dispersion/unit/carrier_mass_kg")[0] + r.read_doubles("/dispersion/unit/drug_mass_kg")[0];
  const auto p = r.read_doubles("/dispersion/3/momentum_before_kg_m_s");
  ASSERT_EQ(p.size(), 3u);
  EXPECT_NEAR(p[2], -3.0 * m, 1e-12 * 3.0 * m);
  // A sphere's F_C has no spread.
  EXPECT_NEAR(r.read_doubles("/dispersion/unit/before/contact_force/geometric_sd")[0], 1.0, 1e-12);
}

TEST(DispersionCommand, CarrierSetWithSiteEnergiesBuiltOnTheFly) {
  const fs::path out = scratch("set_run.h5");
  const std::string json = test_support::run_json(
      make_dispersion_command(), kConfigs / "sphere.toml", out,
      small({"carrier.set=\"" + carriers_config().string() + "\"", "dispersion.speeds=[2.0, 5.0]"}), 2);
  EXPECT_EQ(json_number(json, "n_carriers"), 2.0);
  EXPECT_EQ(json_number(json, "n_runs"), 4.0);
  EXPECT_NE(json.find("\"carrier_names\": \"round,long\""), std::string::npos) << json;
  EXPECT_TRUE(fs::exists(scratch("set_run_carriers.h5")));
  io::H5Reader r(out);
  EXPECT_EQ(r.read_doubles("/dispersion/summary/dispersion_ratio").size(), 4u);
  for (const std::string name : {"round", "long"}) {
    const std::string g = "/dispersion/carriers/" + name;
    const std::string b = g + "/unit/before";
    EXPECT_EQ(r.read_ints(b + "/n_attached"), std::vector<std::int64_t>{20}) << name;
    const auto cp = r.read_ints(b + "/contact_points");
    const auto layers = r.read_ints(b + "/layers");
    EXPECT_EQ(std::accumulate(cp.begin(), cp.end(), std::int64_t{0}), 20) << name;
    EXPECT_EQ(std::accumulate(layers.begin(), layers.end(), std::int64_t{0}), 20) << name;
    const auto fc = r.read_doubles(b + "/contact_force/values_N");
    const auto sites = r.read_ints(b + "/contact_force/site");
    EXPECT_EQ(static_cast<std::int64_t>(fc.size()), r.read_ints(b + "/carrier_drug_contacts")[0]) << name;
    EXPECT_EQ(fc.size(), sites.size());
    const auto counts = r.read_doubles(b + "/contact_force/counts");
    EXPECT_DOUBLE_EQ(std::accumulate(counts.begin(), counts.end(), 0.0), static_cast<double>(fc.size()));
    // Site energies were stored and checked against the distribution they came from.
    EXPECT_DOUBLE_EQ(r.read_doubles(g + "/unit/site_energy/input_geometric_sd")[0], 1.5) << name;
    EXPECT_GT(r.read_doubles(g + "/unit/site_energy/predicted_force_geometric_sd")[0], 1.0) << name;
    for (const std::string speed : {"2", "5"}) {
      const auto after = r.read_ints(g + "/" + speed + "/after/contact_points");
      EXPECT_EQ(std::accumulate(after.begin(), after.end(), std::int64_t{0}),
                r.read_ints(g + "/" + speed + "/after/n_attached")[0])
          << name << " " << speed;
    }
  }
  // The round carrier is one sub-sphere with one site: every contact has the same F_C.
  EXPECT_NEAR(r.read_doubles("/dispersion/carriers/round/unit/before/contact_force/geometric_sd")[0], 1.0, 1e-12);
}

TEST(DispersionCommand, ShippedMultisphereConfigsLoad) {
  const Command cmd = make_dispersion_command();
  for (const char* f : {"sphere.toml", "roughness.toml", "site_energy.toml"}) {
    const config::Config c = config::load_config(cmd.schema(), kConfigs / f);
    EXPECT_GE(c.integer("dispersion.n_drug"), 500) << f;
  }
  const config::Config c = config::load_config(cmd.schema(), kConfigs / "site_energy.toml");
  EXPECT_EQ(c.integer("dispersion.n_drug"), 2000);
  const Command carriers = make_carriers_command();
  EXPECT_NO_THROW(config::load_config(carriers.schema(), kConfigs / "site_energy_carriers.toml"));
}

TEST(DispersionCommand, UnknownCarrierIsALocatedError) {
  const fs::path cfg_file = scratch("unknown.toml");
  const fs::path set = scratch("known_set.h5");
  test_support::run_json(make_carriers_command(), carriers_config(), set, {}, 1);
  std::ofstream(cfg_file) << "job = \"dispersion\"\n[carrier]\nset = \"" << set.string()
                          << "\"\nnames = [\"long\", \"cube\"]\n[dispersion]\nn_drug = 5\n";
  try {
    test_support::run_json(make_dispersion_command(), cfg_file, scratch("unknown.h5"), {}, 1);
    FAIL() << "an unknown carrier must be refused";
  } catch (const config::InputError& e) {
    const std::string what = e.what();
    for (const std::string& part :
         {cfg_file.filename().string(), std::string("carrier.names"), std::string("'cube'"), std::string("round, long")})
      EXPECT_NE(what.find(part), std::string::npos) << part << " not in: " << what;
  }
  EXPECT_FALSE(fs::exists(scratch("unknown.h5")));
}

}  // namespace
}  // namespace admix::pipeline

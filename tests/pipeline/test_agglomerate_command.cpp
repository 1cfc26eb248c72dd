// SPDX-License-Identifier: MIT
// `admix agglomerate` end to end: a loose agglomerate asked for by its packing fraction is built
// to within the stated 10 %, stored with its attached contacts (version 2 of the layout) and read
// back with the same contact list, which the engine re-attaches in full (stretched necks
// included), with the primaries' contact law; a target below the starting packing is refused as
// located bad input.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "command_support.hpp"
#include "dem_micro/scenes/agglomerate.hpp"
#include "pipeline/commands/registry.hpp"
#include "pipeline/config/config.hpp"
#include "pipeline/io/agglomerate_io.hpp"

namespace admix::pipeline {
namespace {

namespace fs = std::filesystem;
using test_support::json_number;
using test_support::run_json;

const fs::path kAgglomerate = fs::path(ADMIX_SOURCE_DIR) / "configs" / "impact" / "agglomerate.toml";

TEST(AgglomerateCommand, LooseTargetIsStoredWithItsContacts) {
  const fs::path out = test_support::scratch_file("agglomerate", "loose.h5");
  const std::string json =
      run_json(make_agglomerate_command(), kAgglomerate, out,
               {"agglomerate.n_primaries=80", "agglomerate.placement=\"ballistic\"",
                "agglomerate.target_packing_fraction=0.32"});
  EXPECT_NEAR(json_number(json, "packing_fraction"), 0.32, 0.1 * 0.32);
  EXPECT_GT(json_number(json, "radius_of_gyration_m"), 2.5e-6);
  const dem::Agglomerate a = io::read_agglomerate(out);
  ASSERT_EQ(a.n_particles, 80);
  EXPECT_EQ(static_cast<double>(a.contacts.size()), json_number(json, "n_contacts"));
  EXPECT_EQ(a.n_contacts, static_cast<std::int64_t>(a.contacts.size()));
  EXPECT_NEAR(a.packing_fraction, json_number(json, "packing_fraction"), 1e-12);
  EXPECT_GT(a.initial_radius_of_gyration_m, a.radius_of_gyration_m);  // it was compacted
  EXPECT_NO_THROW(dem::validate_agglomerate(a, 0.02));
  // Reloaded into a world, every stored contact is attached again.
  dem::WorldDef wd;
  wd.species = {a.primary};
  dem::World w(wd);
  for (const auto& x : a.positions) w.add_sphere(dem::SphereDef{.position = x});
  dem::attach_contacts(w, a);
  EXPECT_EQ(w.n_touching(), a.contacts.size());
}

// The primaries' contact law goes into the file and comes back (a run reading the file uses it);
// a file without it (written before the law was stored) reads as JKR, the only law then.
TEST(AgglomerateCommand, ContactLawOfThePrimariesIsStored) {
  const fs::path out = test_support::scratch_file("agglomerate", "dmt.h5");
  run_json(make_agglomerate_command(), kAgglomerate, out, {"agglomerate.n_primaries=12", "primary.contact_law=\"dmt\""});
  EXPECT_EQ(io::read_agglomerate(out).primary.contact_law, dem::ContactLawKind::Dmt);
  const fs::path jkr = test_support::scratch_file("agglomerate", "jkr.h5");
  run_json(make_agglomerate_command(), kAgglomerate, jkr, {"agglomerate.n_primaries=12"});
  EXPECT_EQ(io::read_agglomerate(jkr).primary.contact_law, dem::ContactLawKind::Jkr);
}

TEST(AgglomerateCommand, TargetBelowTheStartIsLocatedBadInput) {
  const Command cmd = make_agglomerate_command();
  const config::Config cfg = config::load_config(
      cmd.schema(), kAgglomerate, {"agglomerate.target_packing_fraction=0.25", "agglomerate.initial_packing_fraction=0.3"});
  CommonOptions opts;
  opts.quiet = true;
  opts.output = test_support::scratch_file("agglomerate", "never.h5");
  fs::remove(opts.output);
  try {
    cmd.run(cfg, opts);
    FAIL() << "a target below the starting packing must be refused";
  } catch (const config::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("agglomerate.initial_packing_fraction"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(opts.output));
}

}  // namespace
}  // namespace admix::pipeline

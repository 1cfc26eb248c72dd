// SPDX-License-Identifier: MIT
// Tests of the dispersion test on the units of a blend (dispersion_units.hpp) on a hand-built
// blend of two sphere carriers: the contact graph by the JKR pull-off stretch (a pair at half of
// delta_C is attached, at twice it is not), the units with their drug, fines, bridges and free
// particles, relative positions kept exactly; a unit fired at 1 cm/s keeps every drug and fines
// particle (FPF 0) and starts from the blend's positions; the same seed gives the same bits;
// a multisphere carrier keeps its sub-sphere contacts; bad input is refused with named errors.
#include "dem_micro/scenes/dispersion_units.hpp"

#include "scenes_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

namespace admix::dem {
namespace {

using V3 = Eigen::Vector3d;

constexpr double um = 1e-6;

BlendMaterials materials() {
  const DispersionDef d = test::small_dispersion_def(1);
  BlendMaterials m;
  m.carrier = d.carrier;  // 20 um, E 1 GPa, Gamma 0.004
  m.drug = d.drug;        // 1.5 um, E 100 MPa, Gamma 0.004
  m.fines = d.drug;
  m.fines.name = "fines";
  m.fines.radius = 2.5 * um;
  m.gamma_drug_carrier = 0.006;
  return m;
}

double delta_c(const Species& a, const Species& b, double gamma) {
  const double r_star = a.radius * b.radius / (a.radius + b.radius);
  return make_jkr_scale(make_pair_material(a.material, b.material, gamma), r_star).delta_C;
}

// Carriers 0 (origin) and 1 (43 um along x), 20 um; drug 2 .. 10; fines 11, 12.
//   d0 on carrier 0 (+z), d1 on d0, d2 on carrier 0 (-z), d3 on the fines f0 (+y) that sits on
//   carrier 0, d4 stretched by delta_C / 2 off carrier 0 (-y): attached; d5 2 delta_C off
//   carrier 0 (-x): free; d6 in the 3 um gap between the carriers touching both, d7 on d6 and
//   carrier 0 (a bridge: two contacts with carrier 0, one with carrier 1, so it goes to 0); d8 on
//   carrier 1 (+z); f1 free.
BlendSnapshot two_carrier_blend() {
  BlendSnapshot b;
  b.materials = materials();
  const BlendMaterials& m = b.materials;
  const double rc = 20 * um, rd = 1.5 * um, rf = 2.5 * um;
  const double dc_cd = delta_c(m.carrier, m.drug, *m.gamma_drug_carrier);
  auto add = [&](const V3& x, double r, int role, int carrier) {
    b.position.push_back(x);
    b.radius.push_back(r);
    b.role.push_back(role);
    b.carrier_of.push_back(carrier);
  };
  add(V3::Zero(), rc, 0, 0);
  add(V3(43 * um, 0, 0), rc, 0, 1);
  add(V3(0, 0, rc + rd), rd, 1, -1);                       // d0
  add(V3(0, 0, rc + 3 * rd), rd, 1, -1);                   // d1
  add(V3(0, 0, -(rc + rd)), rd, 1, -1);                    // d2
  add(V3(0, rc + 2 * rf + rd, 0), rd, 1, -1);              // d3 (on f0)
  add(V3(0, -(rc + rd + 0.5 * dc_cd), 0), rd, 1, -1);      // d4
  add(V3(-(rc + rd + 2.0 * dc_cd), 0, 0), rd, 1, -1);      // d5
  add(V3(rc + rd, 0, 0), rd, 1, -1);                       // d6
  const double th = 2.0 * std::asin(rd / (rc + rd));
  add((rc + rd) * V3(std::cos(th), std::sin(th), 0), rd, 1, -1);  // d7
  add(V3(43 * um, 0, rc + rd), rd, 1, -1);                 // d8
  add(V3(0, rc + rf, 0), rf, 2, -1);                       // f0
  add(V3(0, -80 * um, 0), rf, 2, -1);                      // f1
  b.n_carriers = 2;
  return b;
}

UnitDispersionDef slow_def() {
  UnitDispersionDef d;
  d.impact = test::small_dispersion_def(1);
  d.impact.speeds = {0.01};
  d.impact.seed = 3;
  d.bootstrap_samples = 200;
  return d;
}

TEST(DispersionUnits, ContactsByPullOffStretchAndUnitsWithBridgesAndFreeParticles) {
  const BlendSnapshot b = two_carrier_blend();
  const UnitExtraction ex = extract_units(b);
  ASSERT_EQ(ex.units.size(), 2u);
  EXPECT_EQ(ex.n_drug, 9);
  EXPECT_EQ(ex.n_fines, 2);
  EXPECT_EQ(ex.free_drug, 1);   // d5
  EXPECT_EQ(ex.free_fines, 1);  // f1
  EXPECT_EQ(ex.bridges, 1);     // d6 + d7
  const MixUnit& u0 = ex.units[0];
  EXPECT_EQ(u0.drug.size(), 7u);  // d0 d1 d2 d3 d4 d6 d7
  EXPECT_EQ(u0.fines.size(), 1u);
  EXPECT_EQ(u0.source, (std::vector<int>{2, 3, 4, 5, 6, 8, 9, 11}));
  EXPECT_EQ(u0.cut_contacts, 1);  // d6 with carrier 1
  EXPECT_EQ(u0.direct_drug, 5);   // d0 d2 d4 d6 d7
  // Contacts in unit ids (drug 0-6, fines 7, carrier 8): d0-C, d0-d1, d2-C, d3-f0, d4-C,
  // d6-d7, d6-C, d7-C, f0-C.
  const std::vector<std::pair<int, int>> want{{0, 1}, {0, 8}, {2, 8}, {3, 7}, {4, 8}, {5, 6}, {5, 8}, {6, 8}, {7, 8}};
  ASSERT_EQ(u0.contacts.size(), want.size());
  for (std::size_t k = 0; k < want.size(); ++k) {
    EXPECT_EQ(u0.contacts[k].i, want[k].first) << k;
    EXPECT_EQ(u0.contacts[k].j, want[k].second) << k;
  }
  // Relative positions are the blend's, to the bit.
  for (std::size_t k = 0; k < u0.drug.size(); ++k) EXPECT_EQ(u0.drug[k], b.position[u0.source[k]] - b.position[0]);
  EXPECT_EQ(u0.fines[0], b.position[11] - b.position[0]);
  const MixUnit& u1 = ex.units[1];
  ASSERT_EQ(u1.drug.size(), 1u);
  EXPECT_EQ(u1.drug[0], b.position[10] - b.position[1]);
  EXPECT_EQ(u1.carrier_radius, 20 * um);
  EXPECT_EQ(ex.contacts, 11);  // the nine above, the cut bridge contact, d8-carrier 1
}

TEST(DispersionUnits, SlowImpactKeepsEveryParticleAndStartsFromTheBlend) {
  const BlendSnapshot b = two_carrier_blend();
  const UnitExtraction ex = extract_units(b);
  UnitDispersionDef d = slow_def();
  d.random_orientation = false;
  const UnitDispersionResult r = run_unit_dispersion(d, b, ex);
  ASSERT_EQ(r.units.size(), 2u);
  EXPECT_EQ(r.eligible_units, 2);
  for (const UnitOutcome& u : r.units) {
    ASSERT_EQ(u.runs.size(), 1u);
    const UnitRun& run = u.runs[0];
    EXPECT_TRUE(run.rebounded) << u.carrier;
    EXPECT_TRUE(run.settled) << u.carrier;
    EXPECT_EQ(run.drug_detached, 0) << u.carrier;
    EXPECT_EQ(run.fines_detached, 0) << u.carrier;
    EXPECT_EQ(run.fpf, 0.0);
    EXPECT_GT(u.adhesion_energy_J, 0.0);
    EXPECT_GT(run.energy_ratio, 0.0);
  }
  EXPECT_EQ(r.units[0].n_contacts, 9);
  EXPECT_EQ(r.summary.fpf, (std::vector<double>{0.0}));
  EXPECT_EQ(r.summary.fpf_low, (std::vector<double>{0.0}));
  EXPECT_EQ(r.summary.fpf_high, (std::vector<double>{0.0}));
  // Unrotated, the unit is fired from the blend's relative positions (carrier at the origin).
  const UnitRun& run = r.units[0].runs[0];
  const MixUnit& u0 = ex.units[0];
  for (std::size_t k = 0; k < u0.drug.size(); ++k) EXPECT_EQ(run.state_before.position[k], u0.drug[k]) << k;
  EXPECT_EQ(run.state_before.position[u0.drug.size()], u0.fines[0]);
  EXPECT_EQ(run.state_before.carrier_position, V3::Zero());
}

TEST(DispersionUnits, SameSeedSameBitsAndTheSeedTurnsTheUnits) {
  const BlendSnapshot b = two_carrier_blend();
  const UnitExtraction ex = extract_units(b);
  UnitDispersionDef d = slow_def();
  d.impact.speeds = {0.01, 2.0};
  d.impact.threads = 2;
  const UnitDispersionResult a = run_unit_dispersion(d, b, ex);
  d.impact.threads = 1;
  const UnitDispersionResult c = run_unit_dispersion(d, b, ex);
  ASSERT_EQ(a.units.size(), c.units.size());
  for (std::size_t k = 0; k < a.units.size(); ++k)
    for (std::size_t s = 0; s < 2; ++s) {
      const UnitRun &x = a.units[k].runs[s], &y = c.units[k].runs[s];
      EXPECT_EQ(x.steps, y.steps);
      EXPECT_EQ(x.drug_detached, y.drug_detached);
      ASSERT_EQ(x.state_after.position.size(), y.state_after.position.size());
      for (std::size_t p = 0; p < x.state_after.position.size(); ++p)
        EXPECT_EQ(x.state_after.position[p], y.state_after.position[p]) << k << " " << s << " " << p;
    }
  EXPECT_EQ(a.summary.fpf_low, c.summary.fpf_low);
  d.impact.seed = 4;
  d.impact.speeds = {0.01};
  const UnitDispersionResult e = run_unit_dispersion(d, b, ex);
  EXPECT_FALSE(e.units[0].rotation.isApprox(a.units[0].rotation));
}

TEST(DispersionUnits, MultisphereCarrierKeepsItsSubSphereContacts) {
  BlendSnapshot b;
  b.materials = materials();
  CarrierBody body;
  body.name = "pair";
  body.offsets = {V3(-6 * um, 0, 0), V3(6 * um, 0, 0)};
  body.radii = {10 * um, 10 * um};
  body.mass = 1500.0 * 2.0 * 4.0 / 3.0 * std::numbers::pi * std::pow(10 * um, 3);
  body.principal_inertia = V3(0.4, 1.0, 1.0) * body.mass * 1e-10;
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.3, V3(1, 2, 3).normalized()));
  for (int c = 0; c < 2; ++c) {
    const V3 centre(60 * um * c, 0, 0);
    b.body_position.push_back(centre);
    b.body_orientation.push_back(q);
    b.body_shape.push_back(0);
    for (const V3& o : body.offsets) {
      b.position.push_back(centre + q * o);
      b.radius.push_back(10 * um);
      b.role.push_back(0);
      b.carrier_of.push_back(c);
    }
  }
  b.bodies = {body};
  b.n_carriers = 2;
  // A drug on sub-sphere 1 of carrier 0, along the world's +z from its centre.
  const V3 site = b.position[1] + V3(0, 0, 11.5 * um);
  b.position.push_back(site);
  b.radius.push_back(1.5 * um);
  b.role.push_back(1);
  b.carrier_of.push_back(-1);
  const UnitExtraction ex = extract_units(b);
  ASSERT_EQ(ex.units[0].drug.size(), 1u);
  EXPECT_EQ(ex.units[0].drug[0], site - b.body_position[0]);
  ASSERT_EQ(ex.units[0].contacts.size(), 1u);
  EXPECT_EQ(ex.units[0].contacts[0].j, 1 + 1);  // one drug, then sub-sphere 1
  EXPECT_TRUE(ex.units[1].drug.empty());
  const UnitDispersionResult r = run_unit_dispersion(slow_def(), b, ex);
  ASSERT_EQ(r.units.size(), 1u);  // carrier 1 carries no drug
  EXPECT_EQ(r.units[0].n_contacts, 1);
  EXPECT_EQ(r.units[0].runs[0].drug_detached, 0);
  EXPECT_DOUBLE_EQ(r.units[0].carrier_mass_kg, body.mass);
}

TEST(DispersionUnits, BadInputIsRefusedWithNamedErrors) {
  const BlendSnapshot b = two_carrier_blend();
  const UnitExtraction ex = extract_units(b);
  auto error = [&](const UnitDispersionDef& d) {
    try {
      validate_unit_dispersion(d, b.materials);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  UnitDispersionDef d = slow_def();
  d.impact.speeds = {};
  EXPECT_NE(error(d).find("at least one impact speed"), std::string::npos) << error(d);
  d.impact.speeds = {2.0, -1.0};
  EXPECT_NE(error(d).find("positive"), std::string::npos) << error(d);
  d = slow_def();
  d.confidence = 1.0;
  EXPECT_NE(error(d).find("confidence"), std::string::npos) << error(d);
  d = slow_def();
  d.n_units = -1;
  EXPECT_NE(error(d).find("n_units"), std::string::npos) << error(d);
  try {
    (void)draw_units(ex.units, 3, 1);
    ADD_FAILURE() << "three units drawn from two";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("only 2 of the 2 carriers carry drug"), std::string::npos) << e.what();
  }
  EXPECT_EQ(draw_units(ex.units, 1, 5).size(), 1u);
  EXPECT_EQ(draw_units(ex.units, 1, 5), draw_units(ex.units, 1, 5));
  BlendSnapshot s = b;
  s.role[5] = 3;
  try {
    (void)extract_units(s);
    ADD_FAILURE() << "a stand-in accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("carrier-only"), std::string::npos) << e.what();
  }
  s = b;
  s.radius.pop_back();
  EXPECT_THROW((void)extract_units(s), std::invalid_argument);
  s = b;
  s.radius[3] = 2.0 * um;  // a drug that is not of the drug species
  EXPECT_THROW((void)extract_units(s), std::invalid_argument);
}

}  // namespace
}  // namespace admix::dem

// SPDX-License-Identifier: MIT
// Tests of the agglomerate builder (agglomerate.hpp): the simple-cubic anchor lattice keeps its
// bonds and its packing fraction (pi/6)(d/s)^3 through the relaxation; a random agglomerate
// pulled together is one connected, steady cluster of plausible packing and coordination; the
// compaction stopped at a target packing fraction (0.30) or coordination number (3.0) meets it
// within the stated 10 %; a build that is not steady, or not one body, fails with a message;
// stored contacts (a stretched neck included) are re-attached; builds are reproducible per seed;
// bad definitions and overlapping input are refused by name; impacts refuse unsteady or exploded
// agglomerates, and Gamma = 1 J/m^2 builds and impacts with the damage ratio in its range.
#include "dem_micro/scenes/agglomerate.hpp"
#include "dem_micro/scenes/impact.hpp"
#include "dem_micro/scenes/metrics.hpp"

#include "scenes_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace admix::dem {
namespace {

Species primary() { return test::impact_drug(); }

TEST(Agglomerate, AnchorLatticeKeepsBondsAndPacking) {
  AgglomerateDef d;
  d.primary = primary();
  d.placement = AgglomeratePlacement::LatticeSphere;
  d.lattice_radius = 12.5e-6;
  d.pull_fraction = 0.0;
  d.dt = 5e-9;
  d.relax_steps = 2000;
  d.settle = false;
  const Agglomerate a = build_agglomerate(d);
  const double s = 5e-6 - 10e-9;
  // Every primary is a lattice point (i + 1/2) s inside the sphere; nearest neighbours at s.
  ASSERT_GT(a.n_particles, 20);
  const auto bonds = contacts_from_positions(a.positions, a.radii, 1e-9);
  // The lattice is built 0.3 nm from the JKR equilibrium overlap: nothing breaks or forms.
  EXPECT_EQ(a.n_contacts, static_cast<std::int64_t>(bonds.size()));
  int lattice_bonds = 0;
  for (std::size_t i = 0; i < a.positions.size(); ++i)
    for (std::size_t j = i + 1; j < a.positions.size(); ++j)
      lattice_bonds += std::abs((a.positions[i] - a.positions[j]).norm() - s) < 2e-9 ? 1 : 0;
  EXPECT_EQ(a.n_contacts, lattice_bonds);
  // Packing of a simple-cubic lattice: (pi/6)(d/s)^3 = 0.5268; the R_g-based measure of a small
  // lattice ball differs from it by its surface shells: within 10 %.
  EXPECT_NEAR(a.packing_fraction, std::numbers::pi / 6.0 * std::pow(5e-6 / s, 3), 0.1 * 0.5268);
  EXPECT_NEAR(a.coordination_number, 2.0 * lattice_bonds / a.n_particles, 1e-12);
  EXPECT_LT(a.kinetic_energy_J, 1e-15);
}

TEST(Agglomerate, RandomPullGivesOneSteadyCluster) {
  AgglomerateDef d;
  d.primary = primary();
  d.n_primaries = 60;
  d.seed = 11;
  const Agglomerate a = build_agglomerate(d);
  EXPECT_TRUE(a.converged);
  EXPECT_EQ(a.n_particles, 60);
  // Touching contacts (engine) and contacts recovered from positions within delta_C agree, and
  // they join every primary into one cluster.
  const auto c = contacts_from_positions(a.positions, a.radii, 9e-9);
  EXPECT_EQ(fragment_statistics(60, c).n_fragments, 1);
  EXPECT_GE(a.coordination_number, 2.0 * 59.0 / 60.0);  // a tree at least
  EXPECT_LE(a.coordination_number, 6.0);
  EXPECT_GT(a.packing_fraction, 0.2);
  EXPECT_LT(a.packing_fraction, 0.65);
  // Centroid at the origin.
  Eigen::Vector3d c0 = Eigen::Vector3d::Zero();
  for (const auto& x : a.positions) c0 += x;
  EXPECT_LT(c0.norm() / 60.0, 1e-12);
  // No primary pair overlaps by more than the JKR scale (a few tens of nm).
  EXPECT_NO_THROW(validate_agglomerate(a, 0.02));
}

TEST(Agglomerate, ReproduciblePerSeed) {
  AgglomerateDef d;
  d.primary = primary();
  d.n_primaries = 30;
  d.placement = AgglomeratePlacement::RandomCube;
  d.max_steps = 20000;
  d.relax_steps = 1000;
  d.seed = 5;
  const Agglomerate a = build_agglomerate(d);
  const Agglomerate b = build_agglomerate(d);
  ASSERT_EQ(a.positions.size(), b.positions.size());
  for (std::size_t k = 0; k < a.positions.size(); ++k) EXPECT_EQ(a.positions[k], b.positions[k]);
  d.seed = 6;
  const Agglomerate c = build_agglomerate(d);
  EXPECT_NE(a.positions[0], c.positions[0]);
}

TEST(Agglomerate, RefusesBadDefinitionsAndOverlaps) {
  AgglomerateDef d;
  d.primary = primary();
  d.n_primaries = 0;
  EXPECT_THROW(build_agglomerate(d), std::invalid_argument);
  d.n_primaries = 10;
  d.primary.radius = -1.0;
  EXPECT_THROW(build_agglomerate(d), std::invalid_argument);
  d.primary = primary();
  d.initial_packing_fraction = 0.9;
  EXPECT_THROW(build_agglomerate(d), std::invalid_argument);

  Agglomerate a;
  a.primary = primary();
  a.positions = {Eigen::Vector3d::Zero(), Eigen::Vector3d(4.0e-6, 0, 0), Eigen::Vector3d(20e-6, 0, 0)};
  a.radii = {2.5e-6, 2.5e-6, 2.5e-6};
  try {
    validate_agglomerate(a, 0.02);
    FAIL() << "a 1 um overlap must be refused";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("primaries 0 and 1"), std::string::npos) << e.what();
  }
  a.positions[1] = Eigen::Vector3d(4.99e-6, 0, 0);  // 10 nm overlap: within 2 % of r
  a.positions[2] = Eigen::Vector3d(9.98e-6, 0, 0);  // a chain of three, one body
  EXPECT_NO_THROW(validate_agglomerate(a, 0.02));
  a.radii[2] = 0.0;
  EXPECT_THROW(validate_agglomerate(a, 0.02), std::invalid_argument);
}

// Stretched (attached, negative overlap) contacts of an agglomerate.
int stretched(const Agglomerate& a) {
  int k = 0;
  for (const IndexPair& c : a.contacts)
    k += (a.positions[static_cast<std::size_t>(c.i)] - a.positions[static_cast<std::size_t>(c.j)]).norm() >
                 a.radii[static_cast<std::size_t>(c.i)] + a.radii[static_cast<std::size_t>(c.j)]
             ? 1
             : 0;
  return k;
}

// A ballistic aggregate (a tree, packing about 0.15) to be compacted to a target; rolling
// friction 0.05 as in the shipped configs (without it loose chains fold on the way).
AgglomerateDef loose_def(int n, std::uint64_t seed) {
  AgglomerateDef d;
  d.primary = primary();
  d.primary.material.rolling_friction = 0.05;
  d.n_primaries = n;
  d.seed = seed;
  d.placement = AgglomeratePlacement::Ballistic;
  return d;
}

TEST(Agglomerate, TargetPackingFractionIsMet) {
  AgglomerateDef d = loose_def(120, 3);
  d.target_packing_fraction = 0.30;
  const Agglomerate a = build_agglomerate(d);
  ASSERT_TRUE(a.converged);
  EXPECT_NEAR(a.packing_fraction, 0.30, 0.1 * 0.30);  // the stated tolerance, target_tolerance
  EXPECT_EQ(fragment_statistics(a.n_particles, a.contacts).n_fragments, 1);
  EXPECT_EQ(a.n_contacts, static_cast<std::int64_t>(a.contacts.size()));
  // Loose is loosely connected: well below the Z ~ 6 of the steady pull, above a tree's 2(N-1)/N.
  EXPECT_GE(a.coordination_number, 2.0 * 119.0 / 120.0);
  EXPECT_LT(a.coordination_number, 5.0);
  // R_g of 120 primaries of 2.5 um at phi = 0.3: R_e = r (N / phi)^(1/3), R_g = sqrt(3/5) R_e.
  EXPECT_NEAR(a.radius_of_gyration_m, std::sqrt(0.6) * 2.5e-6 * std::cbrt(120.0 / a.packing_fraction), 1e-12);
}

TEST(Agglomerate, TargetCoordinationIsMet) {
  AgglomerateDef d = loose_def(120, 4);
  d.target_coordination = 3.0;
  const Agglomerate a = build_agglomerate(d);
  EXPECT_NEAR(a.coordination_number, 3.0, 0.1 * 3.0);
  EXPECT_EQ(fragment_statistics(a.n_particles, a.contacts).n_fragments, 1);
  EXPECT_LT(a.packing_fraction, 0.45);
}

TEST(Agglomerate, BallisticAggregateIsAConnectedTree) {
  AgglomerateDef d = loose_def(100, 6);
  d.pull_fraction = 0.0;  // the placement alone, relaxed
  d.relax_steps = 500;
  d.settle = false;
  const Agglomerate a = build_agglomerate(d);
  // N - 1 bonds at the JKR zero-load overlap: coordination 2 (N - 1) / N, one body.
  EXPECT_EQ(a.n_contacts, 99);
  EXPECT_NEAR(a.coordination_number, 2.0 * 99.0 / 100.0, 1e-12);
  EXPECT_EQ(fragment_statistics(100, a.contacts).n_fragments, 1);
  EXPECT_GT(a.packing_fraction, 0.10);
  EXPECT_LT(a.packing_fraction, 0.25);
}

TEST(Agglomerate, MissedTargetAndUnsteadyBuildFailWithTheValuesReached) {
  AgglomerateDef d = loose_def(60, 5);
  d.placement = AgglomeratePlacement::RandomSphere;
  d.max_steps = 300;  // far too short: the gas is still falling in when the relaxation is capped
  d.relax_steps = 100;
  try {
    build_agglomerate(d);
    FAIL() << "a build capped before it is at rest must fail";
  } catch (const AgglomerateError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("the relaxation not steady within 400 steps"), std::string::npos) << m;
    EXPECT_NE(m.find("kinetic energy"), std::string::npos) << m;
  }
  // A pull cut at 30000 steps while still compacting (R_g -0.3 % per check): reported, and the
  // agglomerate is then brought to rest all the same.
  {
    AgglomerateDef c = loose_def(30, 7);
    c.placement = AgglomeratePlacement::RandomSphere;
    c.max_steps = 30000;
    const Agglomerate capped = build_agglomerate(c);
    EXPECT_TRUE(capped.compaction_capped);
    EXPECT_TRUE(capped.converged);
    EXPECT_NO_THROW(validate_agglomerate(capped, 0.02));
  }
  d.require_steady = false;  // the same build stored as unsteady, which the impact refuses
  const Agglomerate a = build_agglomerate(d);
  EXPECT_FALSE(a.converged);
  EXPECT_THROW(validate_agglomerate(a, 0.02), std::invalid_argument);
  // A target the compaction overshoots: from a dilute random gas the primaries first join up as
  // one body near 0.4, so 0.25 within 1 % cannot be met.
  AgglomerateDef t = loose_def(60, 5);
  t.placement = AgglomeratePlacement::RandomSphere;
  t.initial_packing_fraction = 0.05;
  t.target_packing_fraction = 0.25;
  t.target_tolerance = 0.01;
  try {
    build_agglomerate(t);
    FAIL() << "a missed target must fail";
  } catch (const AgglomerateError& e) {
    EXPECT_NE(std::string(e.what()).find("target 0.25"), std::string::npos) << e.what();
  }
  t.initial_packing_fraction = 0.3;  // not below the target: the pull only compacts
  EXPECT_THROW(build_agglomerate(t), std::invalid_argument);
}

TEST(Agglomerate, ExplodedAgglomerateNeverFeedsAnImpact) {
  AgglomerateDef d;
  d.primary = primary();
  d.n_primaries = 40;
  d.seed = 2;
  Agglomerate a = build_agglomerate(d);
  ASSERT_NO_THROW(validate_agglomerate(a, 0.02));
  for (auto& x : a.positions) x *= 20.0;  // what a blown-up build looks like: R_g far beyond the build
  a.contacts.clear();                     // as read from a file without a contact list
  try {
    validate_agglomerate(a, 0.02);
    FAIL() << "an agglomerate in pieces must be refused";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("not one body"), std::string::npos) << e.what();
  }
  ImpactDef def;
  def.target = primary();
  def.target.radius = 20e-6;
  EXPECT_THROW(validate_impact(a, def), std::invalid_argument);
  // A build that really explodes (Gamma = 1 J/m^2 at 0.2 of the Rayleigh time: the adhesive
  // stroke is crossed in about three steps and the contacts gain energy) fails and says so.
  d.primary.work_of_adhesion = 1.0;
  d.seed = 9;
  d.max_steps = 30000;
  try {
    build_agglomerate(d);
    FAIL() << "an exploded build must fail";
  } catch (const AgglomerateError& e) {
    EXPECT_NE(std::string(e.what()).find("exploded"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("dt_fraction"), std::string::npos) << e.what();
  }
}

TEST(Agglomerate, StretchedNeckIsReattached) {
  // Two primaries 0.5 delta_C apart, attached when stored: positions alone would lose the neck.
  Agglomerate a;
  a.primary = primary();
  a.radii = {2.5e-6, 2.5e-6};
  WorldDef wd;
  wd.species = {a.primary};
  World probe(wd);
  probe.add_sphere(SphereDef{.position = Eigen::Vector3d::Zero()});
  probe.add_sphere(SphereDef{.position = Eigen::Vector3d(5e-6, 0, 0)});
  const double delta_c = probe.jkr_scale(0, 1).delta_C;
  ASSERT_GT(delta_c, 1e-9);
  a.positions = {Eigen::Vector3d::Zero(), Eigen::Vector3d(5e-6 + 0.5 * delta_c, 0, 0)};
  a.contacts = {{0, 1}};
  for (bool attach : {false, true}) {
    World w(wd);
    for (const auto& x : a.positions) w.add_sphere(SphereDef{.position = x});
    if (attach) attach_contacts(w, a);
    w.run(2000);
    // The attached neck pulls the pair together (JKR tension below zero overlap); unattached,
    // nothing acts and the gap stays.
    EXPECT_EQ(w.n_touching(), attach ? 1u : 0u) << "attach " << attach;
    const double gap = (w.position(1) - w.position(0)).norm() - 5e-6;
    if (attach) EXPECT_LT(gap, 0.5 * delta_c);
    else EXPECT_NEAR(gap, 0.5 * delta_c, 1e-15);
  }
  // A built agglomerate: every stored contact, stretched ones included, is attached again.
  AgglomerateDef d = loose_def(80, 8);
  d.target_packing_fraction = 0.32;
  const Agglomerate b = build_agglomerate(d);
  World w(wd);
  for (const auto& x : b.positions) w.add_sphere(SphereDef{.position = x});
  ASSERT_NO_THROW(attach_contacts(w, b));
  EXPECT_EQ(w.n_touching(), b.contacts.size());
  RecordProperty("stretched_contacts", stretched(b));
}

TEST(Agglomerate, GammaOneBuildsAndImpactsWithTheDamageRatioInRange) {
  AgglomerateDef d;
  d.primary = primary();
  d.primary.work_of_adhesion = 1.0;  // J/m^2: JKR zero-load overlap 0.058 r
  d.n_primaries = 40;
  d.seed = 9;
  // At 0.2 of the Rayleigh time this build gains energy and explodes (the adhesive stroke is
  // crossed in about three steps); 0.05 resolves it.
  d.dt_fraction = 0.05;
  const Agglomerate a = build_agglomerate(d);
  ASSERT_NO_THROW(validate_agglomerate(a, 0.02));
  ImpactDef def;
  def.target = primary();
  def.target.work_of_adhesion = 1.0;
  def.target.radius = 15e-6;
  def.speeds = {1.0};
  def.n_directions = 1;
  def.dt_fraction = 0.05;
  // Before any contact with the carrier: the stored contacts are all there, D_r = 0 exactly.
  def.fixed_steps = 10;
  const ImpactSweep before = run_impact_sweep(a, def);
  EXPECT_EQ(before.impacts.at(0).initial_contacts, static_cast<std::int64_t>(a.contacts.size()));
  EXPECT_EQ(before.impacts.at(0).record.damage_ratio, 0.0);
  def.fixed_steps = 0;
  const ImpactSweep s = run_impact_sweep(a, def);
  const auto& r = s.impacts.at(0).record;
  // D_r = (C_0 - C) / C_0 <= 1; below 0 only by contacts the impact adds (compression), never
  // more than the pairs within reach: the coordination of a dense packing, about 6, against
  // the agglomerate's own.
  EXPECT_LE(r.damage_ratio, 1.0);
  EXPECT_GE(r.damage_ratio, 1.0 - 6.0 / a.coordination_number - 1e-12);
  EXPECT_GT(r.capture_ratio, 0.9);  // Gamma = 1 J/m^2 at 1 m/s: it sticks whole
}

}  // namespace
}  // namespace admix::dem

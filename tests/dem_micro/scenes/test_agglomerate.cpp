// SPDX-License-Identifier: MIT
// Tests of the agglomerate builder (DESIGN.md §5): the simple-cubic anchor lattice keeps its
// bonds and its packing fraction (pi/6)(d/s)^3 through the relaxation; a random agglomerate
// pulled together is one connected, steady cluster of plausible packing and coordination;
// builds are reproducible per seed; bad definitions and overlapping input are refused by name.
#include "dem_micro/scenes/agglomerate.hpp"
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
  EXPECT_NO_THROW(validate_agglomerate(a, 0.02));
  a.radii[2] = 0.0;
  EXPECT_THROW(validate_agglomerate(a, 0.02), std::invalid_argument);
}

}  // namespace
}  // namespace admix::dem

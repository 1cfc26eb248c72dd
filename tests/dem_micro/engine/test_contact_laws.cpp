// SPDX-License-Identifier: MIT
// The contact law per species pair in the World (species.hpp, world_pair_loop.cpp):
//   * each pair takes the law of higher precedence of its two species, a pair override wins, and
//     a wall contact takes the particle's law;
//   * the pair loop compiled for mixed laws (AnyLaw) gives the same bits as the loops compiled
//     for one law: two clusters far apart, one JKR and one linear spring-dashpot, in one world
//     against each alone;
//   * a world restored from a checkpoint runs its pairs with their own laws: mixed laws, and one
//     law other than JKR, continue with the bits of the uninterrupted run;
//   * a head-on impact of linear spring-dashpot spheres in the engine rebounds with the
//     requested restitution (within 1 %), a sphere on a wall as well, and its skin does not
//     follow a break range it does not have.
#include "engine_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace admix::dem {
namespace {

using test::primary;

Species with_law(Species s, ContactLawKind k) {
  s.contact_law = k;
  return s;
}

TEST(ContactLaws, PairTakesTheLawOfHigherPrecedenceAndOverridesWin) {
  const Species carrier = with_law(primary(0.02, 0.5, 0.5, 0.0, 20e-6), ContactLawKind::LinearSpringDashpot);
  const Species fine = primary(0.02, 0.5, 0.5);  // JKR
  const Species hard = with_law(primary(0.0, 0.5, 0.5), ContactLawKind::HertzMindlin);
  World w(WorldDef{.species = {carrier, fine, hard},
                   .pairs = {PairOverride{.species_a = 2, .species_b = 0, .contact_law = ContactLawKind::Dmt}}});
  w.add_sphere({.species = 0, .position = Vec3(0, 0, 0)});
  w.add_sphere({.species = 0, .position = Vec3(1e-3, 0, 0)});
  w.add_sphere({.species = 1, .position = Vec3(2e-3, 0, 0)});
  w.add_sphere({.species = 2, .position = Vec3(3e-3, 0, 0)});
  EXPECT_EQ(w.pair_material(0, 1).law, ContactLawKind::LinearSpringDashpot);
  EXPECT_EQ(w.contact_scale(0, 1).law.kind, ContactLawKind::LinearSpringDashpot);
  EXPECT_EQ(w.pair_material(0, 2).law, ContactLawKind::Jkr);
  EXPECT_EQ(w.pair_material(2, 0).law, ContactLawKind::Jkr);
  EXPECT_EQ(w.pair_material(2, 3).law, ContactLawKind::Jkr);
  EXPECT_EQ(w.pair_material(3, 0).law, ContactLawKind::Dmt);
  EXPECT_EQ(w.pair_material(3, 3).law, ContactLawKind::HertzMindlin);
  EXPECT_GT(w.contact_scale(0, 2).break_gap, 0.0);
  EXPECT_EQ(w.contact_scale(0, 1).break_gap, 0.0);
  EXPECT_EQ(w.contact_scale(0, 1).pull_off, 0.0);
}

// A jittered block of touching spheres with random velocities, offset along x.
void add_cluster(World& w, int species, double x0, unsigned seed) {
  const std::size_t first = w.n_particles();
  test::add_block(w, species, 4, 5e-6 - 5e-9, 0.002, 0.05, seed);
  for (std::size_t p = first; p < w.n_particles(); ++p) {
    const int id = static_cast<int>(p);
    w.set_position(id, w.position(id) + Vec3(x0, 0, 0));
  }
}

TEST(ContactLaws, MixedLawLoopGivesTheBitsOfTheSingleLawLoops) {
  const Species jkr = primary(0.02, 0.5, 0.5, 0.05);
  const Species lin = with_law(primary(0.0, 0.5, 0.5, 0.05), ContactLawKind::LinearSpringDashpot);
  const WorldOptions opt{.dt = 5e-9, .skin = 2.5e-7};
  World both(WorldDef{.species = {jkr, lin}, .options = opt});
  add_cluster(both, 0, 0.0, 7);
  add_cluster(both, 1, 1e-4, 8);
  World only_jkr(WorldDef{.species = {jkr, lin}, .options = opt});
  add_cluster(only_jkr, 0, 0.0, 7);
  World only_lin(WorldDef{.species = {jkr, lin}, .options = opt});
  add_cluster(only_lin, 1, 1e-4, 8);
  for (World* w : {&both, &only_jkr, &only_lin}) w->run(1);
  ASSERT_GT(only_jkr.n_touching(), 50u);
  ASSERT_GT(only_lin.n_touching(), 50u);  // the linear block pushes itself apart from here
  for (World* w : {&both, &only_jkr, &only_lin}) w->run(2999);
  ASSERT_GT(only_jkr.n_touching(), 50u);
  const int n = 64;
  for (int p = 0; p < n; ++p) {
    EXPECT_EQ(both.position(p), only_jkr.position(p)) << p;
    EXPECT_EQ(both.omega(p), only_jkr.omega(p)) << p;
    EXPECT_EQ(both.position(n + p), only_lin.position(p)) << p;
    EXPECT_EQ(both.omega(n + p), only_lin.omega(p)) << p;
  }
}

// A restored world has not been rebuilt: the law its pair loop runs must come from the restored
// list (a linear-only world run with the JKR kernel would take zero JKR parameters).
TEST(ContactLaws, RestoredWorldRunsItsPairsWithTheirOwnLaws) {
  const Species jkr = primary(0.02, 0.5, 0.5, 0.05);
  const Species lin = with_law(primary(0.0, 0.5, 0.5, 0.05), ContactLawKind::LinearSpringDashpot);
  const WorldOptions opt{.dt = 5e-9, .skin = 2.5e-7};
  for (const bool mixed : {true, false}) {
    auto make = [&] {
      World w(WorldDef{.species = {jkr, lin}, .options = opt});
      if (mixed) add_cluster(w, 0, 0.0, 7);
      add_cluster(w, 1, 1e-4, 8);
      return w;
    };
    World straight = make();
    straight.run(20);
    ASSERT_GT(straight.n_touching(), 20u) << mixed;  // saved with the blocks in contact
    const std::vector<std::uint8_t> state = straight.save_state();
    straight.run(1500);
    World resumed = make();
    resumed.load_state(state);
    resumed.run(1500);
    ASSERT_EQ(resumed.n_particles(), straight.n_particles());
    for (std::size_t p = 0; p < straight.n_particles(); ++p) {
      const int id = static_cast<int>(p);
      ASSERT_EQ(resumed.position(id), straight.position(id)) << "mixed " << mixed << ", particle " << p;
      ASSERT_EQ(resumed.omega(id), straight.omega(id)) << "mixed " << mixed << ", particle " << p;
    }
  }
}

TEST(ContactLaws, LinearSpringDashpotRestitutionInTheEngine) {
  const Species s = with_law(primary(0.0, 0.5), ContactLawKind::LinearSpringDashpot);
  World w(WorldDef{.species = {s}, .options = {.dt_fraction = 0.02}});
  EXPECT_NEAR(w.skin(), 0.4 * s.radius, 1e-15);  // no break range: the skin is the radius rule
  const double v = 0.1;
  w.add_sphere({.species = 0, .position = Vec3(0, 0, 0), .velocity = Vec3(v / 2, 0, 0)});
  w.add_sphere({.species = 0, .position = Vec3(5.1e-6, 0, 0), .velocity = Vec3(-v / 2, 0, 0)});
  bool touched = false;
  long steps = 0;
  for (; steps < 400000; ++steps) {
    w.step();
    if (w.n_touching() > 0) touched = true;
    if (touched && w.n_touching() == 0) break;
  }
  ASSERT_TRUE(touched);
  // The contact, pi sqrt(m*/k_n) = 0.23 us long, took about 200 steps of 0.02 dt_R.
  EXPECT_GT(steps, 100);
  EXPECT_LE(w.dt(), 0.05 * std::numbers::pi * std::sqrt(0.5 * w.mass(0) / w.contact_scale(0, 1).law.linear.k_n));
  EXPECT_NEAR((w.velocity(1).x() - w.velocity(0).x()) / v, 0.5, 0.01 * 0.5);

  WallDef floor{.name = "floor", .kind = WallKind::Plane, .point = Vec3::Zero(), .direction = Vec3::UnitZ(),
                .material = s.material};
  World ww(WorldDef{.species = {s}, .walls = {floor}, .options = {.dt_fraction = 0.02}});
  ww.add_sphere({.species = 0, .position = Vec3(0, 0, 2.6e-6), .velocity = Vec3(0, 0, -0.2)});
  for (int i = 0; i < 400000 && !(ww.velocity(0).z() > 0 && ww.wall_contacts().empty()); ++i) ww.step();
  EXPECT_NEAR(ww.velocity(0).z() / 0.2, 0.5, 0.01 * 0.5);
}

}  // namespace
}  // namespace admix::dem

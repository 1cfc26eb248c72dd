// SPDX-License-Identifier: MIT
// Conservation laws of the integrator and the pair loop:
//   * energy without damping and friction: kinetic energy plus every contact's jkr_energy stays
//     within 1e-4 of its start over 1e5 steps, and the error falls as dt^2 (velocity Verlet is
//     second order) when dt is halved: in a dense Hertz packing (Gamma = 0) held by six walls, in
//     which contacts form and break all the time, and in a JKR cluster in which none does;
//   * jkr_energy is the potential of the force the world applies (dU/d delta = F_ne);
//   * linear and angular momentum of a free, damped, frictional, adhesive cluster with rolling
//     resistance are conserved to round-off (every pair wrench is applied at one contact point).
#include "engine_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace admix::dem {
namespace {

using test::primary;

struct EnergyRun {
  double drift = 0.0;          // |mean E over the last tenth - mean E over the first tenth| / scale
  double max_rel_error = 0.0;  // max |E(t) - E(0)| / scale
  double end_rel_error = 0.0;  // |E(T) - E(0)| / scale
  std::size_t touching_min = 0;
  std::size_t touching_max = 0;
  std::int64_t rebuilds = 0;
};

// Runs `steps` steps and samples E = KE_t + KE_r + sum of contact energies every `every` steps.
template <class Build>
EnergyRun run_energy(Build&& build, double dt_fraction, std::int64_t steps, int every, bool scale_by_kinetic) {
  World w = build(dt_fraction);
  auto energy = [&] { return w.kinetic_energy_translational() + w.kinetic_energy_rotational() + w.contact_potential_energy(); };
  w.evaluate_forces();
  const double e0 = energy();
  const double scale = scale_by_kinetic ? w.kinetic_energy_translational() : std::abs(e0);
  EnergyRun r;
  r.touching_min = r.touching_max = w.n_touching();
  std::vector<double> samples;
  for (std::int64_t s = 0; s < steps; s += every) {
    w.run(every);
    samples.push_back(energy());
    const double err = std::abs(samples.back() - e0) / scale;
    r.max_rel_error = std::max(r.max_rel_error, err);
    r.end_rel_error = err;
    r.touching_min = std::min(r.touching_min, w.n_touching());
    r.touching_max = std::max(r.touching_max, w.n_touching());
  }
  r.rebuilds = w.stats().rebuilds;
  const std::size_t tenth = samples.size() / 10;
  double first = 0.0;
  double last = 0.0;
  for (std::size_t k = 0; k < tenth; ++k) {
    first += samples[k];
    last += samples[samples.size() - 1 - k];
  }
  r.drift = std::abs(last - first) / static_cast<double>(tenth) / scale;
  return r;
}

World hertz_box(double dt_fraction) {
  // 4^3 spheres on a jittered simple-cubic lattice of spacing d, pressed by six walls (1 % of R
  // overlap) and agitated at 0.1 m/s: a dense, jammed, elastic packing; the 1% jitter lets
  // some contacts open and close.
  const Species s = primary(0.0);
  const double a = 2.0 * s.radius;
  const int n = 4;
  std::vector<WallDef> walls;
  const double lo = -0.99 * s.radius;
  const double hi = (n - 1) * a + 0.99 * s.radius;
  for (int ax = 0; ax < 3; ++ax) {
    Vec3 nrm = Vec3::Zero();
    nrm[ax] = 1.0;
    walls.push_back(WallDef{.name = "lo", .point = Vec3::Constant(lo), .direction = nrm, .material = s.material});
    walls.push_back(WallDef{.name = "hi", .point = Vec3::Constant(hi), .direction = -nrm, .material = s.material});
  }
  World w(WorldDef{.species = {s}, .walls = walls, .options = {.dt_fraction = dt_fraction}});
  test::add_block(w, 0, n, a, 0.01, 0.1, 7);
  return w;
}

World jkr_cluster(double dt_fraction) {
  // A trigonal bipyramid (two tetrahedra sharing a face) of JKR spheres at the equilibrium
  // spacing d - 10.7 nm: rigid under central forces, and its two apexes are 1.63 d apart, so with
  // small random velocities its 9 bonds neither break nor does any new contact form.
  const Species s = primary(0.02);
  World w(WorldDef{.species = {s}, .options = {.dt_fraction = dt_fraction}});
  const double side = 2 * s.radius - 10.7e-9;
  const double rc = side / std::sqrt(3.0);
  const double h = side * std::sqrt(2.0 / 3.0);
  std::vector<Vec3> x = {Vec3(rc, 0, 0), Vec3(-0.5 * rc, 0.5 * side, 0), Vec3(-0.5 * rc, -0.5 * side, 0),
                         Vec3(0, 0, h), Vec3(0, 0, -h)};
  for (std::size_t p = 0; p < x.size(); ++p) {
    Vec3 v;
    for (int c = 0; c < 3; ++c) v[c] = (test::unit_random(11, static_cast<unsigned>(3 * p + c)) - 0.5) * 0.01;
    w.add_sphere({.species = 0, .position = x[p], .velocity = v});
  }
  return w;
}

TEST(Energy, HertzPackingConservesEnergyAndErrorFallsAsDtSquared) {
  const std::int64_t steps = 100000;
  const EnergyRun coarse = run_energy(hertz_box, 0.05, steps, 100, false);
  const EnergyRun fine = run_energy(hertz_box, 0.025, 2 * steps, 200, false);
  EXPECT_LT(coarse.drift, 1e-4);
  EXPECT_LT(coarse.max_rel_error, 1e-3);
  EXPECT_GT(coarse.touching_min, 72u);  // dense: most of the 144 lattice bonds are closed
  std::printf("drift %.3e / %.3e, max error %.3e / %.3e (dt, dt/2), touching %zu..%zu, rebuilds %lld\n", coarse.drift,
              fine.drift, coarse.max_rel_error, fine.max_rel_error, coarse.touching_min, coarse.touching_max,
              static_cast<long long>(coarse.rebuilds));
  const double order = std::log2(coarse.max_rel_error / fine.max_rel_error);
  EXPECT_GT(order, 1.6) << "coarse " << coarse.max_rel_error << " fine " << fine.max_rel_error;
  EXPECT_LT(order, 2.5) << "coarse " << coarse.max_rel_error << " fine " << fine.max_rel_error;
}

TEST(Energy, JkrClusterConservesEnergyAndErrorFallsAsDtSquared) {
  const std::int64_t steps = 100000;
  // Scaled by the kinetic energy: the bonds' well depth is far larger, so this is the strict measure.
  const EnergyRun coarse = run_energy(jkr_cluster, 0.1, steps, 100, true);
  const EnergyRun fine = run_energy(jkr_cluster, 0.05, 2 * steps, 200, true);
  EXPECT_EQ(coarse.touching_min, 9u);  // the 9 bonds of the bipyramid, throughout
  EXPECT_EQ(coarse.touching_max, 9u);
  EXPECT_LT(coarse.drift, 1e-4);
  EXPECT_LT(coarse.max_rel_error, 5e-3);
  std::printf("drift %.3e / %.3e, max error %.3e / %.3e (dt, dt/2), touching %zu..%zu, rebuilds %lld\n", coarse.drift,
              fine.drift, coarse.max_rel_error, fine.max_rel_error, coarse.touching_min, coarse.touching_max,
              static_cast<long long>(coarse.rebuilds));
  const double order = std::log2(coarse.max_rel_error / fine.max_rel_error);
  EXPECT_GT(order, 1.6) << "coarse " << coarse.max_rel_error << " fine " << fine.max_rel_error;
  EXPECT_LT(order, 2.5) << "coarse " << coarse.max_rel_error << " fine " << fine.max_rel_error;
}

TEST(Energy, ContactEnergyIsThePotentialOfTheAppliedForce) {
  // Two attached spheres at overlaps on both branches: the normal force the world applies equals
  // dU/d delta of jkr_energy (central difference).
  const Species s = primary(0.02, 1.0);
  for (double delta : {-8e-9, -3e-9, 0.0, 5e-9, 10.7e-9, 40e-9}) {
    World w(WorldDef{.species = {s}});
    w.add_sphere({.species = 0, .position = Vec3::Zero()});
    w.add_sphere({.species = 0, .position = Vec3(2 * s.radius - 1e-9, 0, 0)});
    w.evaluate_forces();  // attach (delta > 0)
    w.set_position(1, Vec3(2 * s.radius - delta, 0, 0));
    w.evaluate_forces();
    ASSERT_EQ(w.n_touching(), 1u);
    const PairMaterial& pm = w.pair_material(0, 1);
    const ContactScale cs = w.contact_scale(0, 1);
    const double h = 1e-12;
    const double dUdd = (jkr_energy(pm, cs.law.jkr, delta + h) - jkr_energy(pm, cs.law.jkr, delta - h)) / (2 * h);
    const double a = jkr_contact_radius(pm, cs.law.jkr, delta, 0.0);
    EXPECT_NEAR(dUdd, jkr_force(pm, cs.law.jkr, a), 1e-5 * cs.law.jkr.F_C) << "delta " << delta;
    // The force on j (along +x, n from 0 to 1) is F_ne: repulsive pushes it away.
    EXPECT_NEAR(w.force(1).x(), jkr_force(pm, cs.law.jkr, a), 1e-9 * cs.law.jkr.F_C) << "delta " << delta;
    EXPECT_NEAR(w.contact_potential_energy(), jkr_energy(pm, cs.law.jkr, delta), 1e-12 * cs.law.jkr.F_C * cs.law.jkr.delta_C);
  }
}

TEST(Momentum, FreeDampedFrictionalClusterConservesMomentumToRoundOff) {
  const Species s = primary(0.02, 0.5, 0.5, 0.1);
  World w(WorldDef{.species = {s}});
  test::add_block(w, 0, 4, 2 * s.radius - 12e-9, 0.01, 0.05, 3);
  for (std::size_t p = 0; p < w.n_particles(); ++p) {
    const int id = static_cast<int>(p);
    w.set_omega(id, Vec3(test::unit_random(5, 3 * id) - 0.5, test::unit_random(5, 3 * id + 1) - 0.5,
                         test::unit_random(5, 3 * id + 2) - 0.5) * 2e4);
  }
  const Vec3 p0 = w.linear_momentum();
  const Vec3 l0 = w.angular_momentum(Vec3(1e-6, 2e-6, -3e-6));
  double p_scale = 0.0;
  double l_scale = 0.0;
  for (std::size_t p = 0; p < w.n_particles(); ++p) {
    p_scale += w.mass(static_cast<int>(p)) * w.velocity(static_cast<int>(p)).norm();
    l_scale += w.mass(static_cast<int>(p)) * (w.position(static_cast<int>(p)).norm() + 1e-5) *
                   w.velocity(static_cast<int>(p)).norm() +
               0.4 * w.mass(static_cast<int>(p)) * s.radius * s.radius * w.omega(static_cast<int>(p)).norm();
  }
  w.run(20000);
  EXPECT_GT(w.n_touching(), 0u);
  EXPECT_LT((w.linear_momentum() - p0).norm(), 1e-12 * p_scale);
  EXPECT_LT((w.angular_momentum(Vec3(1e-6, 2e-6, -3e-6)) - l0).norm(), 1e-11 * l_scale);
}

}  // namespace
}  // namespace admix::dem

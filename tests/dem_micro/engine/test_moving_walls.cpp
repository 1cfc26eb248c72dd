// SPDX-License-Identifier: MIT
// Prescribed moving walls and contact events, the engine parts of the mixers:
//   * a sphere held by adhesion on the outside of a rotating cylinder reaches no slip: its
//     contact point moves at the wall's surface speed (within 1 %);
//   * vibrating walls sit exactly where x(t) = A sin(2 pi f (t - t_0)) puts them;
//   * finite walls: no contact beyond a cylinder's axial extent or outside a plate's annulus;
//   * a dilute elastic gas (Hertz, e = 1, no friction) in a closed box keeps its energy to 1e-6
//     over 1e5 steps at dt = 0.01 dt_R (velocity Verlet's error goes as dt^2: 2.7e-4 at the
//     default 0.2 dt_R, 2.6e-6 at 0.02 dt_R);
//   * its collision rate (contact begin events) matches kinetic theory (Chapman-Enskog with the
//     Carnahan-Starling contact value of the pair distribution) within 5 %;
//   * the work of a moving wall equals the kinetic energy it gives a free sphere;
//   * a wall that moves onto a sphere at rest from many skins away (translating, orbiting about
//     an axis off its own, tilting) touches it at the first step its overlap is >= 0: the
//     sphere never moves, so the list is never rebuilt, and the walls' reach (the particles a
//     wall is tested on between rebuilds) must follow the wall.
#include "dem_micro/dem.hpp"
#include "engine_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace admix::dem {
namespace {

Species soft_sphere(double radius, double gamma, double restitution, double mu_s) {
  Species s = test::primary(gamma, restitution, mu_s, 0.0, radius);
  s.material.youngs_modulus = 1e7;
  return s;
}

TEST(MovingWalls, SphereOnRotatingCylinderReachesSurfaceSpeed) {
  const double R = 100e-6, r = 10e-6, omega = 41.8879;  // 400 rpm
  WorldDef wd;
  wd.species = {soft_sphere(r, 0.05, 0.3, 0.5)};
  WallDef cyl{.name = "inner", .kind = WallKind::CylinderOutside, .point = Vec3::Zero(), .direction = Vec3::UnitZ(),
              .radius = R, .material = wd.species[0].material, .work_of_adhesion = 0.05};
  cyl.motion.angular_velocity = omega;
  cyl.motion.spin_up_time = 1e-3;
  wd.walls = {cyl};
  World w(wd);
  // Resting on the wall (zero overlap): adhesion pulls it into contact.
  w.add_sphere(SphereDef{.species = 0, .position = Vec3(R + r, 0.0, 0.0)});
  w.run(static_cast<std::int64_t>(6e-3 / w.dt()));
  const Vec3 x = w.position(0);
  const Vec3 n = -Vec3(x.x(), x.y(), 0.0).normalized();  // from the sphere to the axis
  const Vec3 v_contact = w.velocity(0) + w.omega(0).cross(r * n);
  const WallState ws = w.wall_state_now(0);
  const Vec3 c = x + r * n;
  const Vec3 v_surface = ws.surface_velocity(c);
  ASSERT_NEAR(v_surface.norm(), omega * c.head<2>().norm(), 1e-9 * omega * R);  // spin-up finished
  EXPECT_NEAR(v_contact.norm(), v_surface.norm(), 0.01 * v_surface.norm());
  EXPECT_LT((v_contact - v_surface).norm(), 0.01 * v_surface.norm());
  // No slip at the contact, so with no rolling resistance the sphere rolls on the cylinder: it
  // moves (centre speed omega R r / (R + r) ... omega R, depending on its spin) and spins.
  EXPECT_GT(w.velocity(0).norm(), 0.05 * v_surface.norm());
  EXPECT_GT(w.omega(0).norm(), 0.0);
}

TEST(MovingWalls, VibratingBoxFollowsPrescribedMotion) {
  WorldDef wd;
  wd.species = {soft_sphere(10e-6, 0.0, 0.5, 0.3)};
  WallMotion m;
  m.amplitude = Vec3(20e-6, 0.0, 50e-6);
  m.frequency = Vec3(30.0, 0.0, 50.0);
  m.start_time = 1e-3;
  wd.walls = make_box_walls(Vec3::Zero(), Vec3::Constant(1e-3), wd.species[0].material, 0.0, m, "cell");
  World w(wd);
  w.add_sphere(SphereDef{.species = 0, .position = Vec3::Constant(0.5e-3)});
  for (int k = 0; k < 40; ++k) {
    w.run(97);
    const double t = w.time();
    const double tp = std::max(0.0, t - m.start_time);
    const double two_pi = 2.0 * std::numbers::pi;
    for (int wi = 0; wi < 6; ++wi) {
      const WallState s = w.wall_state_now(wi);
      const Vec3 p0 = wd.walls[static_cast<std::size_t>(wi)].point;
      const Vec3 shift(m.amplitude.x() * std::sin(two_pi * m.frequency.x() * tp), 0.0,
                       m.amplitude.z() * std::sin(two_pi * m.frequency.z() * tp));
      const Vec3 vel = t >= m.start_time ? Vec3(m.amplitude.x() * two_pi * m.frequency.x() * std::cos(two_pi * m.frequency.x() * tp),
                                               0.0, m.amplitude.z() * two_pi * m.frequency.z() * std::cos(two_pi * m.frequency.z() * tp))
                                         : Vec3::Zero();
      EXPECT_LT((s.point - (p0 + shift)).norm(), 1e-15) << "wall " << wi << " at t = " << t;
      EXPECT_LT((s.velocity - vel).norm(), 1e-12) << "wall " << wi << " at t = " << t;
    }
  }
}

TEST(MovingWalls, FiniteWallsTouchOnlyWithinTheirExtent) {
  const Material mat{};
  WallDef cyl{.name = "c", .kind = WallKind::CylinderInside, .point = Vec3::Zero(), .direction = Vec3::UnitZ(),
              .radius = 1e-3, .material = mat};
  cyl.axial_min = 0.0;
  cyl.axial_max = 1e-3;
  const WallState cs = wall_state(cyl, 0.0);
  EXPECT_NEAR(wall_gap(cyl, cs, Vec3(0.995e-3, 0, 0.5e-3), 10e-6).delta, 5e-6, 1e-15);
  EXPECT_EQ(wall_gap(cyl, cs, Vec3(0.995e-3, 0, 1.2e-3), 10e-6).delta, -std::numeric_limits<double>::infinity());
  WallDef plate{.name = "p", .kind = WallKind::Plane, .point = Vec3::Zero(), .direction = Vec3::UnitZ(), .material = mat};
  plate.inner_radius = 0.5e-3;
  plate.outer_radius = 1e-3;
  const WallState ps = wall_state(plate, 0.0);
  EXPECT_NEAR(wall_gap(plate, ps, Vec3(0.7e-3, 0, 5e-6), 10e-6).delta, 5e-6, 1e-15);
  EXPECT_EQ(wall_gap(plate, ps, Vec3(0.3e-3, 0, 5e-6), 10e-6).delta, -std::numeric_limits<double>::infinity());
  EXPECT_EQ(wall_gap(plate, ps, Vec3(1.3e-3, 0, 5e-6), 10e-6).delta, -std::numeric_limits<double>::infinity());
  WallDef bad = plate;
  bad.inner_radius = 2e-3;
  EXPECT_THROW(validate_wall(bad), std::invalid_argument);
}

// A dilute gas of n elastic, frictionless Hertz spheres in a closed box at solid fraction phi.
struct Gas {
  World world;
  double volume;
};
Gas make_gas(int n_side, double phi, double speed, double dt_fraction = 0.2) {
  const double r = 10e-6;
  WorldDef wd;
  Species s = soft_sphere(r, 0.0, 1.0, 0.0);
  wd.species = {s};
  const int n = n_side * n_side * n_side;
  const double V = n * 4.0 / 3.0 * std::numbers::pi * r * r * r / phi;
  const double L = std::cbrt(V);
  Material wall = s.material;
  wd.walls = make_box_walls(Vec3::Zero(), Vec3::Constant(L), wall, 0.0);
  wd.options.contact_events = true;
  wd.options.dt_fraction = dt_fraction;
  Gas g{World(wd), V};
  const double h = L / n_side;
  int k = 0;
  for (int a = 0; a < n_side; ++a)
    for (int b = 0; b < n_side; ++b)
      for (int c = 0; c < n_side; ++c, ++k) {
        Vec3 dir(test::unit_random(7, 3 * k) - 0.5, test::unit_random(7, 3 * k + 1) - 0.5,
                 test::unit_random(7, 3 * k + 2) - 0.5);
        g.world.add_sphere(SphereDef{.species = 0, .position = Vec3((a + 0.5) * h, (b + 0.5) * h, (c + 0.5) * h),
                                     .velocity = speed * dir.normalized()});
      }
  return g;
}

TEST(ElasticGas, ClosedBoxKeepsItsEnergy) {
  Gas g = make_gas(5, 0.05, 0.3, 0.01);
  World& w = g.world;
  auto energy = [&] { return w.kinetic_energy_translational() + w.kinetic_energy_rotational() + w.contact_potential_energy(); };
  w.evaluate_forces();
  const double e0 = energy();
  double worst = 0.0;
  for (int k = 0; k < 100; ++k) {
    w.run(1000);
    worst = std::max(worst, std::abs(energy() - e0) / e0);
  }
  EXPECT_EQ(w.step_count(), 100000);
  EXPECT_LT(worst, 1e-6);
  // Collisions did happen (the test is not of a gas at rest).
  int begins = 0;
  for (const ContactEvent& e : w.events()) begins += e.begin && e.j >= 0;
  EXPECT_GT(begins, 50);
}

TEST(ElasticGas, CollisionRateMatchesKineticTheory) {
  const double phi = 0.05;
  Gas g = make_gas(8, phi, 0.1);  // 512 spheres
  World& w = g.world;
  const int n = static_cast<int>(w.n_particles());
  w.run(static_cast<std::int64_t>(3e-3 / w.dt()));  // thermalise (Maxwellian speeds)
  w.clear_events();
  const double T = 1.5e-2;
  const auto steps = static_cast<std::int64_t>(T / w.dt());
  double ke = 0.0;
  for (int k = 0; k < 10; ++k) {
    w.run(steps / 10);
    ke += w.kinetic_energy_translational() / 10.0;
  }
  long long collisions = 0;
  for (const ContactEvent& e : w.events()) collisions += e.begin && e.j >= 0;
  const double duration = static_cast<double>(steps / 10 * 10) * w.dt();
  const double measured = 2.0 * static_cast<double>(collisions) / (n * duration);  // per particle
  // Chapman-Enskog: z = 4 n sigma^2 g(sigma) sqrt(pi k T / m), k T / m = 2 KE / (3 N m),
  // g(sigma) = (1 - phi / 2) / (1 - phi)^3 (Carnahan and Starling 1969). In a closed box the
  // centres fill only (L - sigma)^3, so n and phi are those of that volume, and a particle within
  // sigma of a face loses the part of its collision sphere beyond it: on average 1/4 of it over
  // that layer, which holds 6 sigma / L' of the volume: z = z_bulk (1 - 1.5 sigma / L').
  const double m = w.mass(0);
  const double sigma = 2.0 * w.radius(0);
  const double L_free = std::cbrt(g.volume) - sigma;
  const double n_eff = n / (L_free * L_free * L_free);
  const double phi_eff = phi * g.volume / (L_free * L_free * L_free);
  const double kT_m = 2.0 * ke / (3.0 * n * m);
  const double g0 = (1.0 - 0.5 * phi_eff) / std::pow(1.0 - phi_eff, 3);
  const double theory =
      4.0 * n_eff * sigma * sigma * g0 * std::sqrt(std::numbers::pi * kT_m) * (1.0 - 1.5 * sigma / L_free);
  EXPECT_GT(collisions, 2000);
  EXPECT_NEAR(measured / theory, 1.0, 0.05) << "measured " << measured << " /s, theory " << theory << " /s";
}

TEST(MovingWalls, WallWorkEqualsKineticEnergyGiven) {
  // A plate moving at constant speed pushes a free sphere (e = 1, no gravity): after the contact
  // the sphere has 2 v_wall and the wall did W = 0.5 m (2 v)^2.
  WorldDef wd;
  wd.species = {soft_sphere(10e-6, 0.0, 1.0, 0.0)};
  WallDef plate{.name = "piston", .kind = WallKind::Plane, .point = Vec3::Zero(), .direction = Vec3::UnitZ(),
                .material = wd.species[0].material};
  plate.motion.velocity = Vec3(0.0, 0.0, 0.05);
  wd.walls = {plate};
  World w(wd);
  w.add_sphere(SphereDef{.species = 0, .position = Vec3(0.0, 0.0, 11e-6)});
  w.run(static_cast<std::int64_t>(2e-4 / w.dt()));
  ASSERT_TRUE(w.wall_contacts().empty());
  const double ke = w.kinetic_energy_translational();
  EXPECT_NEAR(w.velocity(0).z(), 0.1, 1e-3 * 0.1);
  EXPECT_NEAR(w.wall_work()[0], ke, 1e-3 * ke);
}

// One sphere at rest, one wall moving onto it: no contact while the overlap is < 0, contact from
// the first step it is >= 0 (within max_steps).
void expect_touch_on_time(const WallDef& wall, const Vec3& x, const Species& sp, std::int64_t max_steps) {
  WorldDef wd;
  wd.species = {sp};
  wd.walls = {wall};
  World w(wd);
  w.add_sphere(SphereDef{.species = 0, .position = x});
  const double r = sp.radius;
  ASSERT_LT(wall_gap(wall, w.wall_state_now(0), x, r).delta, -5.0 * 0.4 * r) << wall.name << ": starts too close";
  for (std::int64_t k = 0; k < max_steps; ++k) {
    w.step();
    const double delta = wall_gap(wall, w.wall_state_now(0), w.position(0), r).delta;
    const bool touching = !w.wall_contacts().empty();
    if (delta < 0.0) {
      ASSERT_FALSE(touching) << wall.name << ": contact at step " << k << " with delta " << delta;
      continue;
    }
    EXPECT_TRUE(touching) << wall.name << ": no contact at step " << k << " with delta " << delta;
    EXPECT_EQ(w.stats().rebuilds, 1) << wall.name;
    return;
  }
  ADD_FAILURE() << wall.name << ": the wall never reached the sphere in " << max_steps << " steps";
}

TEST(MovingWalls, WallMovingOntoARestingSphereTouchesItOnTime) {
  const double r = 10e-6;
  const Species sp = soft_sphere(r, 0.0, 0.5, 0.3);
  const std::int64_t max_steps = 200000;
  // A plate approaching at 1 m/s from a 40 um gap (ten skins).
  WallDef plate{.name = "plate", .kind = WallKind::Plane, .point = Vec3::Zero(), .direction = Vec3::UnitZ(),
                .material = sp.material};
  plate.motion.velocity = Vec3(0.0, 0.0, 1.0);
  expect_touch_on_time(plate, Vec3(0.0, 0.0, r + 40e-6), sp, max_steps);
  // A cylinder of 100 um turning about a parallel axis 50 um off its own: its axis orbits, and
  // its surface closes a 40 um gap within a quarter turn.
  WallDef cyl{.name = "orbiting cylinder", .kind = WallKind::CylinderOutside, .point = Vec3::Zero(),
              .direction = Vec3::UnitZ(), .radius = 100e-6, .material = sp.material};
  cyl.motion.rotation_centre = Vec3(0.0, 50e-6, 0.0);
  cyl.motion.angular_velocity = 2e4;
  expect_touch_on_time(cyl, Vec3(100e-6 + r + 40e-6, 0.0, 0.0), sp, max_steps);
  // A plate tilting about the x axis through its point: the sphere sits 0.5 mm along y, where the
  // plate rises by 0.5 mm sin(angle) (its point does not move, only its normal).
  WallDef tilt = plate;
  tilt.name = "tilting plate";
  tilt.motion = WallMotion{};
  tilt.motion.rotation_axis = Vec3::UnitX();
  tilt.motion.angular_velocity = 2e3;
  expect_touch_on_time(tilt, Vec3(0.0, 0.5e-3, r + 40e-6), sp, max_steps);
}

}  // namespace
}  // namespace admix::dem

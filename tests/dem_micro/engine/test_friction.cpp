// SPDX-License-Identifier: MIT
// Friction through the whole engine (wall contact, torques, integration), against rigid-body
// mechanics of a sphere on a plane under gravity g (Gamma = 0, so |F_ne + 2 F_C| = m g):
//   * Coulomb sliding (no spin at start): dv/dt = -mu_s g while it slides; it ends at
//     v = 5/7 v0 (rolling without slip) after t = 2 v0 / (7 mu_s g).
//   * Rolling resistance (Zhou et al. 1999 constant torque M = mu_r R m g opposing the spin):
//     rolling without slip, m dv/dt = F, I dw/dt = -M - R F with I = 2/5 m R^2, gives
//     dv/dt = -(5/7) mu_r g, so a sphere rolling at v0 stops after t = 7 v0 / (5 mu_r g).
#include "engine_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace admix::dem {
namespace {

using test::primary;

// Sphere resting on the floor z = 0 at its static Hertz overlap under gravity g.
World sphere_on_floor(double g, double mu_s, double mu_r, double e, const Vec3& v0, const Vec3& w0) {
  const Species s = primary(0.0, e, mu_s, mu_r);
  WallDef floor{.name = "floor", .point = Vec3::Zero(), .direction = Vec3::UnitZ(), .material = s.material};
  World w(WorldDef{.species = {s}, .walls = {floor}, .options = {.dt_fraction = 0.1, .gravity = Vec3(0, 0, -g)}});
  const double m = s.density * 4.0 / 3.0 * std::numbers::pi * std::pow(s.radius, 3);
  const double E_star = 1.0 / ((1 - 0.09) / 1e8 * 2);
  const double delta_static = std::pow(3.0 * m * g / (4.0 * E_star * std::sqrt(s.radius)), 2.0 / 3.0);
  w.add_sphere({.species = 0, .position = Vec3(0, 0, s.radius - delta_static), .velocity = v0, .omega = w0});
  return w;
}

TEST(Friction, CoulombSlidingDeceleratesAtMuG) {
  const double g = 100.0;
  const double mu = 0.3;
  const double v0 = 0.01;
  World w = sphere_on_floor(g, mu, 0.0, 0.5, Vec3(v0, 0, 0), Vec3::Zero());
  const double t_slide = 2.0 * v0 / (7.0 * mu * g);
  // Deceleration from the velocity at 20 % and 80 % of the sliding time.
  const auto n1 = static_cast<std::int64_t>(0.2 * t_slide / w.dt());
  const auto n2 = static_cast<std::int64_t>(0.8 * t_slide / w.dt());
  w.run(n1);
  const double v1 = w.velocity(0).x();
  const double t1 = w.time();
  w.run(n2 - n1);
  const double a = (w.velocity(0).x() - v1) / (w.time() - t1);
  EXPECT_NEAR(a, -mu * g, 0.01 * mu * g);
  // After the slip ends it rolls at 5/7 v0, with v = w R.
  w.run(static_cast<std::int64_t>(0.5 * t_slide / w.dt()));
  EXPECT_NEAR(w.velocity(0).x(), 5.0 / 7.0 * v0, 0.01 * v0);
  EXPECT_NEAR(w.omega(0).y() * w.radius(0), w.velocity(0).x(), 0.01 * v0);
}

TEST(Friction, RollingResistanceStopsASphereAtTheTorqueLawRate) {
  const double g = 1000.0;
  const double mu_r = 0.1;
  const double v0 = 0.01;
  const double R = 2.5e-6;
  World w = sphere_on_floor(g, 0.5, mu_r, 0.5, Vec3(v0, 0, 0), Vec3(0, v0 / R, 0));
  const double decel = 5.0 / 7.0 * mu_r * g;
  const double t_stop = v0 / decel;
  const auto n1 = static_cast<std::int64_t>(0.2 * t_stop / w.dt());
  const auto n2 = static_cast<std::int64_t>(0.8 * t_stop / w.dt());
  w.run(n1);
  const double v1 = w.velocity(0).x();
  const double t1 = w.time();
  w.run(n2 - n1);
  const double a = (w.velocity(0).x() - v1) / (w.time() - t1);
  EXPECT_NEAR(a, -decel, 0.02 * decel);
  // It stops (within 3 % of the predicted time) and stays stopped.
  w.run(static_cast<std::int64_t>(0.23 * t_stop / w.dt()));
  EXPECT_LT(std::abs(w.velocity(0).x()), 0.01 * v0);
  w.run(static_cast<std::int64_t>(0.2 * t_stop / w.dt()));
  EXPECT_LT(std::abs(w.velocity(0).x()), 0.01 * v0);
  EXPECT_LT(std::abs(w.omega(0).y()) * R, 0.01 * v0);
}

}  // namespace
}  // namespace admix::dem

// SPDX-License-Identifier: MIT
// The engine's time step (WorldOptions, dem_micro/engine/world_def.hpp): the Rayleigh, adhesive-
// stroke and Hertz-contact bounds against their formulas, the expected relative speed from the
// initial state and the walls, the bound reported, the refusals, and the energy check that flags
// (or with Fail stops) an undriven run that gains energy.
#include "dem_micro/dem.hpp"
#include "engine_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace admix::dem {
namespace {

using test::primary;

double sphere_mass(const Species& s) { return s.density * 4.0 / 3.0 * std::numbers::pi * std::pow(s.radius, 3); }

// JKR break distance of two equal spheres (Johnson, Kendall & Roberts 1971):
// a0^3 = 9 pi Gamma R*^2 / (2 E*), delta_C = a0^2 / (2 6^(1/3) R*).
double delta_c_equal(const Species& s) {
  const double nu = s.material.poisson_ratio;
  const double e_star = s.material.youngs_modulus / (2.0 * (1.0 - nu * nu));
  const double r_star = 0.5 * s.radius;
  const double a0 = std::cbrt(9.0 * std::numbers::pi * s.work_of_adhesion * r_star * r_star / (2.0 * e_star));
  return a0 * a0 / (2.0 * std::cbrt(6.0) * r_star);
}

// Hertz contact time of two equal free spheres at v (Johnson 1985, §11.4).
double hertz_time_equal(const Species& s, double v) {
  const double nu = s.material.poisson_ratio;
  const double e_star = s.material.youngs_modulus / (2.0 * (1.0 - nu * nu));
  const double m_star = 0.5 * sphere_mass(s);
  return 2.87 * std::pow(m_star * m_star / (0.5 * s.radius * e_star * e_star * v), 0.2);
}

World one_species(const Species& s, WorldOptions o = {}) { return World(WorldDef{.species = {s}, .options = o}); }

TEST(TimeStep, RayleighBoundAtRest) {
  const Species s = primary(0.02);
  const World w = one_species(s);
  EXPECT_EQ(w.dt_bound(), DtBound::Rayleigh);
  EXPECT_DOUBLE_EQ(w.dt(), 0.2 * rayleigh_time(s));
  EXPECT_TRUE(std::isinf(w.dt_bounds().adhesive_stroke));
  EXPECT_TRUE(std::isinf(w.dt_bounds().hertz_contact));
  EXPECT_NEAR(w.dt_bounds().delta_C, delta_c_equal(s), 1e-12 * delta_c_equal(s));
}

TEST(TimeStep, AdhesiveStrokeAtTheGivenSpeed) {
  const Species s = primary(0.02);
  const World w = one_species(s, WorldOptions{.max_relative_speed = 3.0, .stroke_fraction = 0.5});
  EXPECT_EQ(w.dt_bound(), DtBound::AdhesiveStroke);
  EXPECT_NEAR(w.dt(), 0.5 * delta_c_equal(s) / 3.0, 1e-12 * w.dt());
  EXPECT_NEAR(w.dt_bounds().delta_C, 8.83e-9, 0.01e-9);  // 5 um, E 100 MPa, Gamma 0.02 J/m^2
}

TEST(TimeStep, HertzContactWithoutAdhesion) {
  const Species s = primary(0.0);
  const World w = one_species(s, WorldOptions{.max_relative_speed = 5.0, .contact_fraction = 0.02});
  EXPECT_EQ(w.dt_bound(), DtBound::HertzContact);
  EXPECT_TRUE(std::isinf(w.dt_bounds().adhesive_stroke));
  EXPECT_NEAR(w.dt(), 0.02 * hertz_time_equal(s, 5.0), 1e-9 * w.dt());
}

TEST(TimeStep, GivenStepIsKeptAndReported) {
  const Species s = primary(0.02);
  const World w = one_species(s, WorldOptions{.dt = 1e-9, .max_relative_speed = 3.0});
  EXPECT_EQ(w.dt_bound(), DtBound::Given);
  EXPECT_DOUBLE_EQ(w.dt(), 1e-9);
  EXPECT_STREQ(dt_bound_name(w.dt_bound()), "given");
  EXPECT_GT(w.dt_bounds().adhesive_stroke, 0.0);  // still reported, for comparison
}

TEST(TimeStep, SpeedFromTheInitialVelocities) {
  const Species s = primary(0.02);
  World w = one_species(s);
  // Two spheres approaching at +-1.5 m/s: relative speed 3 m/s (the box of velocities).
  w.add_sphere(SphereDef{.position = Vec3(0, 0, 10e-6), .velocity = Vec3(0, 0, -1.5)});
  w.add_sphere(SphereDef{.position = Vec3::Zero(), .velocity = Vec3(0, 0, 1.5)});
  EXPECT_DOUBLE_EQ(w.dt_bounds().speed, 3.0);
  EXPECT_EQ(w.dt_bound(), DtBound::AdhesiveStroke);
  EXPECT_NEAR(w.dt(), WorldOptions{}.stroke_fraction * delta_c_equal(s) / 3.0, 1e-12 * w.dt());
  // A frozen target at rest and one moving sphere: its speed.
  World t = one_species(s);
  t.add_sphere(SphereDef{.position = Vec3::Zero(), .frozen = true});
  t.add_sphere(SphereDef{.position = Vec3(0, 0, 10e-6), .velocity = Vec3(0, 2.0, 0)});
  EXPECT_DOUBLE_EQ(t.dt_bounds().speed, 2.0);
}

TEST(TimeStep, SpeedOfAVibratingWall) {
  const Species s = primary(0.02);
  WallDef wall;
  wall.motion.amplitude = Vec3(0, 0, 1e-4);
  wall.motion.frequency = Vec3(0, 0, 1000.0);
  World w(WorldDef{.species = {s}, .walls = {wall}});
  EXPECT_NEAR(w.dt_bounds().speed, 2.0 * std::numbers::pi * 0.1, 1e-12);
  // A particle at rest keeps it; one at 1 m/s adds its speed against the wall.
  w.add_sphere(SphereDef{.position = Vec3(0, 0, 1e-4)});
  EXPECT_NEAR(w.dt_bounds().speed, 2.0 * std::numbers::pi * 0.1, 1e-12);
  w.add_sphere(SphereDef{.position = Vec3(0, 0, 2e-4), .velocity = Vec3(1.0, 0, 0)});
  EXPECT_NEAR(w.dt_bounds().speed, 1.0 + 2.0 * std::numbers::pi * 0.1, 1e-12);
}

TEST(TimeStep, ReadThenChangedIsAnError) {
  World w = one_species(primary(0.02));
  const double dt = w.dt();
  w.add_sphere(SphereDef{.position = Vec3::Zero()});  // at rest: no change
  EXPECT_DOUBLE_EQ(w.dt(), dt);
  EXPECT_THROW(w.add_sphere(SphereDef{.position = Vec3(0, 0, 10e-6), .velocity = Vec3(0, 0, -3.0)}), std::logic_error);
}

TEST(TimeStep, FixedFromTheFirstStep) {
  World w = one_species(primary(0.02));
  w.add_sphere(SphereDef{.position = Vec3::Zero()});
  w.step();
  const double dt = w.dt();
  w.add_sphere(SphereDef{.position = Vec3(0, 0, 20e-6), .velocity = Vec3(0, 0, -3.0)});
  EXPECT_DOUBLE_EQ(w.dt(), dt);
}

TEST(TimeStep, RefusesStepsAtOrAboveTheRayleighTime) {
  const Species s = primary(0.02);
  EXPECT_THROW(one_species(s, WorldOptions{.dt = rayleigh_time(s)}), std::invalid_argument);
  EXPECT_THROW(one_species(s, WorldOptions{.dt_fraction = 1.0}), std::invalid_argument);
  EXPECT_THROW(one_species(s, WorldOptions{.stroke_fraction = 0.0}), std::invalid_argument);
  EXPECT_THROW(one_species(s, WorldOptions{.max_relative_speed = -1.0}), std::invalid_argument);
  EXPECT_NO_THROW(one_species(s, WorldOptions{.dt = 0.99 * rayleigh_time(s)}));
}

// An undamped adhesive pair head-on at 3 m/s; `stroke` = 1e9 leaves the Rayleigh bound.
World adhesive_pair(double dt_fraction, double stroke, EnergyCheck check) {
  const Species s = primary(0.02, 1.0);
  WorldOptions o{.dt_fraction = dt_fraction, .max_relative_speed = 3.0, .stroke_fraction = stroke,
                 .contact_fraction = 1e9, .energy_check = check, .energy_check_interval = 10};
  World w = one_species(s, o);
  // 1.9 steps of travel apart: the surfaces meet 0.1 step before the second step ends. At
  // 0.2 dt_R the unresolved rebound's e depends on where in a step they meet: 0.992-1.0065 over
  // the phases, above 1 for this one (1.0046).
  const double gap = 1.9 * 3.0 * w.dt();
  w.add_sphere(SphereDef{.position = Vec3(0, 0, 5e-6 + gap), .velocity = Vec3(0, 0, -1.5)});
  w.add_sphere(SphereDef{.position = Vec3::Zero(), .velocity = Vec3(0, 0, 1.5)});
  return w;
}

TEST(EnergyCheck, UnresolvedStrokeCreatesEnergyAndIsFlagged) {
  // 0.2 dt_R: v dt = 3.2e-8 m, several delta_C, so the attached branch is crossed in one step
  // and the pair leaves faster than it came.
  World w = adhesive_pair(0.2, 1e9, EnergyCheck::Warn);
  const double ke0 = w.kinetic_energy_translational();
  w.run(400);
  EXPECT_GT(w.kinetic_energy_translational(), ke0);
  EXPECT_GT(w.energy_creation().checks, 0);
  EXPECT_GT(w.energy_creation().step, 0);
  EXPECT_GT(w.energy_creation().relative_rise(), 1e-3);
}

TEST(EnergyCheck, FailStopsAtTheStep) {
  World w = adhesive_pair(0.2, 1e9, EnergyCheck::Fail);
  try {
    w.run(400);
    FAIL() << "no SimulationError";
  } catch (const SimulationError& e) {
    EXPECT_EQ(e.kind(), SimulationError::Kind::EnergyCreated);
    EXPECT_GT(e.step(), 0);
    EXPECT_NE(std::string(e.what()).find("step " + std::to_string(e.step())), std::string::npos) << e.what();
  }
}

TEST(EnergyCheck, ResolvedStrokeLosesEnergy) {
  World w = adhesive_pair(0.2, WorldOptions{}.stroke_fraction, EnergyCheck::Fail);
  EXPECT_EQ(w.dt_bound(), DtBound::AdhesiveStroke);
  const double ke0 = w.kinetic_energy_translational();
  EXPECT_NO_THROW(w.run(1000));
  EXPECT_LT(w.kinetic_energy_translational(), ke0);  // the adhesive hysteresis dissipates
  EXPECT_EQ(w.energy_creation().checks, 0);
}

TEST(EnergyCheck, DrivenRunsAreNotChecked) {
  const Species s = primary(0.02, 1.0);
  World w(WorldDef{.species = {s},
                   .options = WorldOptions{.max_relative_speed = 3.0, .stroke_fraction = 1e9, .contact_fraction = 1e9,
                                           .energy_check = EnergyCheck::Fail, .energy_check_interval = 10,
                                           .gravity = Vec3(0, 0, -9.81)}});
  w.add_sphere(SphereDef{.position = Vec3(0, 0, 6e-6), .velocity = Vec3(0, 0, -1.5)});
  w.add_sphere(SphereDef{.position = Vec3::Zero(), .velocity = Vec3(0, 0, 1.5)});
  EXPECT_NO_THROW(w.run(400));
  EXPECT_EQ(w.energy_creation().checks, 0);
}

}  // namespace
}  // namespace admix::dem

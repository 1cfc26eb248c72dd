// SPDX-License-Identifier: MIT
// Rigid multisphere bodies inside the World (dem_micro/engine/world_bodies.cpp):
//   * a one-sub-sphere body with the sphere's mass and inertia moves like that sphere through an
//     adhesive, frictional, oblique collision (1e-9 relative);
//   * a torque-free asymmetric body conserves energy and angular momentum (1e-6 over 2e4 steps);
//   * an off-centre adhesive, frictional hit of a free dumbbell by a sphere conserves linear
//     momentum and angular momentum about the origin to round-off, and sets the dumbbell spinning;
//   * a fine in the crease of two sub-spheres has two contacts, each with the R* of its sub-sphere;
//   * sub-spheres of one body are never listed against each other, however they overlap;
//   * a per-site work of adhesion enters F_C of that site's contacts (sqrt combining rule);
//   * a Hertz fine rebounds from a frozen body with the requested restitution (m* = m_fine);
//   * 1 and 2 threads give the same bits; bad bodies are refused naming the body and sub-sphere.
#include "dem_micro/dem.hpp"
#include "engine_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace admix::dem {
namespace {

using test::primary;

double sphere_mass(const Species& s) { return s.density * 4.0 / 3.0 * std::numbers::pi * std::pow(s.radius, 3); }

WorldDef two_species(double gamma, double e, double mu_s, double mu_r = 0.0) {
  WorldDef def;
  def.species = {primary(gamma, e, mu_s, mu_r), primary(gamma, e, mu_s, mu_r, 10e-6)};
  def.species[1].name = "carrier";
  def.options.dt_fraction = 0.1;
  return def;
}

BodyDef one_sphere_body(const Species& s, const Vec3& x, const Vec3& v, const Vec3& w) {
  BodyDef b;
  b.species = 1;
  b.offsets = {Vec3::Zero()};
  b.radii = {s.radius};
  b.mass = sphere_mass(s);
  b.principal_inertia = Vec3::Constant(0.4 * b.mass * s.radius * s.radius);
  b.position = x;
  b.velocity = v;
  b.omega = w;
  return b;
}

TEST(Bodies, OneSphereBodyMovesLikeTheSphere) {
  const WorldDef def = two_species(0.02, 0.5, 0.5, 0.05);
  const Species& big = def.species[1];
  const Vec3 xb(12.6e-6, 1.5e-6, -0.5e-6);
  const Vec3 vb(-0.2, 0.03, 0.01);
  const Vec3 wb(1e4, -2e4, 5e3);
  World a(def);
  a.add_sphere(SphereDef{.species = 0, .position = Vec3::Zero(), .velocity = Vec3(0.1, 0.0, 0.0)});
  a.add_sphere(SphereDef{.species = 1, .position = xb, .velocity = vb, .omega = wb});
  World b(def);
  b.add_sphere(SphereDef{.species = 0, .position = Vec3::Zero(), .velocity = Vec3(0.1, 0.0, 0.0)});
  b.add_body(one_sphere_body(big, xb, vb, wb));
  ASSERT_EQ(b.n_bodies(), 1u);
  bool touched = false;
  for (int s = 0; s < 4000; ++s) {
    a.step();
    b.step();
    touched = touched || a.n_touching() > 0;
  }
  ASSERT_TRUE(touched);
  const double L = 1e-5;
  for (int p = 0; p < 2; ++p) {
    EXPECT_LT((a.position(p) - b.position(p)).norm(), 1e-9 * L) << "particle " << p;
    EXPECT_LT((a.velocity(p) - b.velocity(p)).norm(), 1e-9 * a.velocity(p).norm() + 1e-15) << "particle " << p;
  }
  EXPECT_LT((a.omega(1) - b.body_omega(0)).norm(), 1e-9 * a.omega(1).norm());
  EXPECT_LT((a.velocity(1) - b.body_state(0).velocity).norm(), 1e-9 * a.velocity(1).norm());
}

TEST(Bodies, TorqueFreeAsymmetricBodyConservesEnergyAndAngularMomentum) {
  WorldDef def = two_species(0.0, 1.0, 0.0);
  World w(def);
  BodyDef b;
  b.species = 1;
  b.offsets = {Vec3(-8e-6, 0, 0), Vec3(6e-6, 1e-6, 0), Vec3(1e-6, -4e-6, 2e-6)};
  b.radii = {5e-6, 4e-6, 3e-6};
  b.mass = 1e-11;
  b.principal_inertia = Vec3(1e-22, 2e-22, 3e-22);
  b.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.6, Vec3(1, 2, 3).normalized()));
  b.omega = b.orientation * Vec3(0.02, 1.0, 0.02) * 1e5;  // near the unstable intermediate axis
  w.add_body(b);
  const double e0 = w.kinetic_energy_rotational();
  const Vec3 l0 = w.angular_momentum();
  double max_de = 0.0;
  double max_dl = 0.0;
  for (int s = 0; s < 20000; ++s) {
    w.step();
    max_de = std::max(max_de, std::abs(w.kinetic_energy_rotational() - e0) / e0);
    max_dl = std::max(max_dl, (w.angular_momentum() - l0).norm() / l0.norm());
  }
  EXPECT_LT(max_de, 1e-6);
  EXPECT_LT(max_dl, 1e-12);
  // The sub-spheres stay where the pose puts them.
  const Eigen::Matrix3d R = rotation_matrix(w.body_state(0));
  for (int k = 0; k < 3; ++k) {
    EXPECT_LT((w.position(w.body_first(0) + k) - (w.body_state(0).position + R * b.offsets[static_cast<std::size_t>(k)])).norm(),
              1e-18);
  }
}

TEST(Bodies, DumbbellHitOffCentreConservesMomentumAndSpinsIt) {
  WorldDef def = two_species(0.02, 0.5, 0.5);
  World w(def);
  BodyDef b;
  b.species = 1;
  b.offsets = {Vec3(-5e-6, 0, 0), Vec3(5e-6, 0, 0)};
  b.radii = {5e-6, 5e-6};
  const double m1 = 1500.0 * 4.0 / 3.0 * std::numbers::pi * std::pow(5e-6, 3);
  b.mass = 2 * m1;
  b.principal_inertia = Vec3(2 * 0.4 * m1 * 25e-12, 2 * m1 * (0.4 * 25e-12 + 25e-12), 2 * m1 * (0.4 * 25e-12 + 25e-12));
  b.position = Vec3(0.0, 0.0, 0.0);
  w.add_body(b);
  // A fine flying along -y hits the right-hand sub-sphere.
  w.add_sphere(SphereDef{.species = 0, .position = Vec3(5.5e-6, 7.6e-6, 0.3e-6), .velocity = Vec3(0.0, -0.5, 0.0)});
  const Vec3 p0 = w.linear_momentum();
  const Vec3 j0 = w.angular_momentum();
  bool touched = false;
  for (int s = 0; s < 6000; ++s) {
    w.step();
    touched = touched || w.n_touching() > 0;
  }
  ASSERT_TRUE(touched);
  const double pscale = p0.norm();
  EXPECT_LT((w.linear_momentum() - p0).norm(), 1e-12 * pscale);
  EXPECT_LT((w.angular_momentum() - j0).norm(), 1e-12 * (j0.norm() + pscale * 1e-5));
  EXPECT_GT(std::abs(w.body_omega(0).z()), 1.0);  // the off-centre hit turns the dumbbell about z
  EXPECT_LT(w.body_state(0).velocity.y(), 0.0);
}

TEST(Bodies, FineInACreaseHasTwoContactsWithTheirOwnRadii) {
  WorldDef def = two_species(0.02, 0.5, 0.5);
  World w(def);
  BodyDef b;
  b.species = 1;
  const double r1 = 10e-6;
  const double r2 = 6e-6;
  b.offsets = {Vec3(-6e-6, 0, 0), Vec3(6e-6, 0, 0)};
  b.radii = {r1, r2};
  b.mass = 1e-11;
  b.principal_inertia = Vec3(1e-22, 2e-22, 2e-22);
  b.frozen = true;
  w.add_body(b);
  // Place the fine so that it just touches both sub-sphere surfaces (overlap 5 nm each):
  // |x - c1| = r1 + rf - d, |x - c2| = r2 + rf - d, in the x-y plane.
  const double rf = def.species[0].radius;
  const double d = 5e-9;
  const double a1 = r1 + rf - d;
  const double a2 = r2 + rf - d;
  const double x = (a1 * a1 - a2 * a2) / (4 * 6e-6);
  const double y = std::sqrt(a1 * a1 - (x + 6e-6) * (x + 6e-6));
  const int fine = w.add_sphere(SphereDef{.species = 0, .position = Vec3(x, y, 0.0)});
  w.evaluate_forces();
  const auto cs = w.contacts(true);
  ASSERT_EQ(cs.size(), 2u);
  for (const auto& c : cs) {
    const int other = c.i == fine ? c.j : c.i;
    const double rs = other == w.body_first(0) ? r1 : r2;
    EXPECT_NEAR(c.overlap, d, 1e-12);
    EXPECT_DOUBLE_EQ(w.contact_scale(c.i, c.j).R_star, rs * rf / (rs + rf));
    // A frozen body: m* is the fine's mass.
    EXPECT_DOUBLE_EQ(w.contact_scale(c.i, c.j).m_star, w.mass(fine));
  }
  EXPECT_NEAR((w.force(fine) - (cs[0].i == fine ? cs[0].force_on_i : -cs[0].force_on_i) -
               (cs[1].i == fine ? cs[1].force_on_i : -cs[1].force_on_i))
                  .norm(),
              0.0, 1e-20);
}

TEST(Bodies, SubSpheresOfOneBodyAreNeverListedTogether) {
  WorldDef def = two_species(0.02, 0.5, 0.5);
  World w(def);
  BodyDef b;
  b.species = 1;
  for (int k = 0; k < 20; ++k) {
    b.offsets.emplace_back(1e-6 * k, 0.5e-6 * (k % 3), 0.0);
    b.radii.push_back(4e-6 + 0.1e-6 * k);
  }
  b.mass = 1e-11;
  b.principal_inertia = Vec3(1e-22, 2e-22, 2e-22);
  b.velocity = Vec3(0.1, 0, 0);
  b.omega = Vec3(0, 0, 1e4);
  w.add_body(b);
  w.add_body(b);  // a second, far away, must not see the first either
  w.set_body_pose(1, Vec3(1e-3, 0, 0), Eigen::Quaterniond::Identity());
  w.run(200);  // heavily overlapping sub-spheres would stop the run if they were contacts
  for (std::size_t k = 0; k < w.neighbor_list().size(); ++k) {
    const int i = w.neighbor_list().owner[k];
    const int j = w.neighbor_list().partner[k];
    EXPECT_NE(w.body_of(i), w.body_of(j)) << "pair " << i << "-" << j;
  }
  EXPECT_EQ(w.n_touching(), 0u);
}

TEST(Bodies, SiteWorkOfAdhesionSetsThePullOffForceOfThatSite) {
  WorldDef def = two_species(0.02, 0.5, 0.5);
  World w(def);
  BodyDef b;
  b.species = 1;
  b.offsets = {Vec3(-6e-6, 0, 0), Vec3(6e-6, 0, 0)};
  b.radii = {8e-6, 8e-6};
  b.site_work_of_adhesion = {0.005, 0.08};
  b.mass = 1e-11;
  b.principal_inertia = Vec3(1e-22, 2e-22, 2e-22);
  b.frozen = true;
  w.add_body(b);
  const int fine = w.add_sphere(SphereDef{.species = 0, .position = Vec3(0, 30e-6, 0)});
  const double rf = def.species[0].radius;
  const double R_star = 8e-6 * rf / (8e-6 + rf);
  for (int k = 0; k < 2; ++k) {
    const double gamma = std::sqrt(b.site_work_of_adhesion[static_cast<std::size_t>(k)] * 0.02);
    EXPECT_NEAR(w.pair_material(fine, k).gamma, gamma, 1e-15);
    EXPECT_NEAR(w.jkr_scale(fine, k).F_C, 1.5 * std::numbers::pi * gamma * R_star, 1e-12 * gamma * R_star);
  }
}

TEST(Bodies, HertzFineReboundsFromAFrozenBodyWithTheRequestedRestitution) {
  for (double e : {0.1, 0.5, 0.9}) {
    WorldDef def = two_species(0.0, e, 0.0);
    def.options.dt_fraction = 0.02;
    World w(def);
    BodyDef b;
    b.species = 1;
    b.offsets = {Vec3(0, 0, 0), Vec3(-20e-6, 0, 0)};
    b.radii = {20e-6, 20e-6};
    b.mass = 1e-9;
    b.principal_inertia = Vec3(1e-19, 2e-19, 2e-19);
    b.frozen = true;
    w.add_body(b);
    const double v0 = 0.1;
    const int fine = w.add_sphere(SphereDef{.species = 0, .position = Vec3(22.6e-6, 0, 0), .velocity = Vec3(-v0, 0, 0)});
    for (int s = 0; s < 200000 && !(w.position(fine).x() > 22.6e-6); ++s) w.step();
    EXPECT_NEAR(w.velocity(fine).x() / v0, e, 0.01 * e) << "e = " << e;
  }
}

TEST(Bodies, OneAndTwoThreadsGiveTheSameBits) {
  auto run = [](int threads) {
    WorldDef def = two_species(0.02, 0.5, 0.5, 0.05);
    def.options.threads = threads;
    def.options.parallel_min_particles = 1;
    World w(def);
    BodyDef b;
    b.species = 1;
    b.offsets = {Vec3(-6e-6, 0, 0), Vec3(6e-6, 0, 0), Vec3(0, 5e-6, 0)};
    b.radii = {10e-6, 8e-6, 7e-6};
    b.mass = 2e-11;
    b.principal_inertia = Vec3(1e-21, 2e-21, 2.5e-21);
    b.position = Vec3(7.65e-6, -16e-6, 7.65e-6);  // below the block of fines, which falls onto it
    w.add_body(b);
    test::add_block(w, 0, 4, 5.1e-6, 0.05, 0.2, 7);
    for (int p = w.body_size(0); p < static_cast<int>(w.n_particles()); ++p) {
      w.set_velocity(p, w.velocity(p) + Vec3(0, -1.0, 0));
    }
    w.run(3000);
    std::vector<double> out;
    for (std::size_t p = 0; p < w.n_particles(); ++p) {
      for (int a = 0; a < 3; ++a) out.push_back(w.position(static_cast<int>(p))[a]);
    }
    out.push_back(w.body_omega(0).x());
    out.push_back(static_cast<double>(w.n_touching()));
    return out;
  };
  const auto one = run(1);
  const auto two = run(2);
  ASSERT_EQ(one.size(), two.size());
  for (std::size_t i = 0; i < one.size(); ++i) ASSERT_EQ(one[i], two[i]) << "entry " << i;
}

TEST(Bodies, BadBodiesAreRefusedNamingBodyAndSubSphere) {
  World w(two_species(0.02, 0.5, 0.5));
  BodyDef b;
  b.species = 1;
  b.mass = 1e-11;
  b.principal_inertia = Vec3(1e-22, 2e-22, 2e-22);
  try {
    w.add_body(b);
    FAIL() << "an empty body was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("body 0: no sub-spheres"), std::string::npos) << e.what();
  }
  b.offsets = {Vec3::Zero(), Vec3(1e-6, 0, 0)};
  b.radii = {5e-6, -1e-6};
  try {
    w.add_body(b);
    FAIL() << "a negative radius was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("body 0 sub-sphere 1: radius must be > 0"), std::string::npos) << e.what();
  }
  b.radii = {5e-6, 1e-6};
  b.mass = 0.0;
  EXPECT_THROW(w.add_body(b), std::invalid_argument);
  b.mass = 1e-11;
  const int id = w.add_body(b);
  EXPECT_THROW(w.set_velocity(w.body_first(id), Vec3::Zero()), std::invalid_argument);
}

}  // namespace
}  // namespace admix::dem

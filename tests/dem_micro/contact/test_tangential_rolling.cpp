// SPDX-License-Identifier: MIT
// Tangential and rolling parts of the contact law (docs/methods/contact.md): the Mindlin spring
// F_t = -k_t xi, k_t = 8 G* a (Mindlin 1949) below the adhesive Coulomb limit
// |F_t| <= mu_s |F_ne + 2 F_C| (Thornton 1991), xi scaled back on sliding and rotated into the
// tangent plane; the constant rolling torque -(w_rel/|w_rel|) mu_r R* |F_ne + 2 F_C|
// (Zhou et al. 1999), off below the one-step chatter threshold, and no torque at mu_r = 0.
#include <gtest/gtest.h>

#include <cmath>

#include "dem_micro/contact/contact_law.hpp"

namespace admix::dem {
namespace {

struct PairSetup {
  PairMaterial pm;
  ContactScale cs;
};

PairSetup make_setup(double gamma, double mu_s, double mu_r, double e = 1.0) {
  Material m;
  m.restitution = e;
  m.sliding_friction = mu_s;
  m.rolling_friction = mu_r;
  PairSetup s;
  s.pm = make_pair_material(m, m, gamma);
  s.cs = make_contact_scale(s.pm, 1.25e-6, 4.9e-14);
  return s;
}

// An established contact at overlap delta (history says touching).
ContactHistory touching_history(const PairSetup& s, double delta) {
  ContactHistory h;
  ContactKinematics k;
  k.delta = std::max(delta, 0.0);
  evaluate_contact(s.pm, s.cs, k, 1e-9, h);
  k.delta = delta;
  evaluate_contact(s.pm, s.cs, k, 1e-9, h);
  return h;
}

TEST(Tangential, StickingSpringIsMindlin) {
  const PairSetup s = make_setup(0.02, 0.5, 0.0);
  const double delta = 2.0 * s.cs.law.jkr.delta_C;
  ContactHistory h = touching_history(s, delta);
  ContactKinematics k;
  k.delta = delta;
  k.n = Vec3::UnitZ();
  k.v_rel = Vec3(1e-4, -2e-4, 0.0);  // j slides along +x, -y over i
  const double dt = 1e-9;
  ContactResult r;
  for (int step = 0; step < 3; ++step) r = evaluate_contact(s.pm, s.cs, k, dt, h);
  ASSERT_FALSE(r.sliding);
  const Vec3 xi = 3.0 * dt * k.v_rel;
  EXPECT_NEAR((h.xi - xi).norm(), 0.0, 1e-12 * xi.norm());
  const double k_t = 8.0 * s.pm.G_star * r.a;
  // i is dragged along j's motion: F_t on i = +k_t xi.
  const Vec3 expected = k_t * xi - r.F_ne * k.n;
  EXPECT_NEAR((r.force_on_i - expected).norm(), 0.0, 1e-12 * expected.norm());
}

TEST(Tangential, CoulombLimitWithAdhesionAndScaledBackSpring) {
  for (double delta_over_dC : {-0.5, 0.5, 4.0}) {  // includes a tensile contact (F_ne < 0)
    const PairSetup s = make_setup(0.02, 0.3, 0.0);
    const double delta = delta_over_dC * s.cs.law.jkr.delta_C;
    ContactHistory h = touching_history(s, delta);
    ContactKinematics k;
    k.delta = delta;
    k.n = Vec3::UnitZ();
    k.v_rel = Vec3(0.05, 0.0, 0.0);
    ContactResult r;
    bool slid = false;
    for (int step = 0; step < 2000; ++step) {
      r = evaluate_contact(s.pm, s.cs, k, 1e-9, h);
      const Vec3 F_t = r.force_on_i - r.force_on_i.dot(k.n) * k.n;
      const double limit = 0.3 * std::abs(r.F_ne + 2.0 * s.cs.law.jkr.F_C);
      EXPECT_LE(F_t.norm(), limit * (1.0 + 1e-12));
      slid = slid || r.sliding;
    }
    ASSERT_TRUE(slid);
    const double limit = 0.3 * std::abs(r.F_ne + 2.0 * s.cs.law.jkr.F_C);
    EXPECT_GT(limit, 0.0);
    const Vec3 F_t = r.force_on_i - r.force_on_i.dot(k.n) * k.n;
    EXPECT_NEAR(F_t.norm(), limit, 1e-12 * limit);
    EXPECT_GT(F_t.x(), 0.0);  // on i, along j's sliding direction
    // No damping (e = 1): the spring was scaled back exactly to the limit.
    EXPECT_NEAR(8.0 * s.pm.G_star * r.a * h.xi.norm(), limit, 1e-12 * limit);
  }
}

TEST(Tangential, SpringIsRotatedIntoTheNewTangentPlane) {
  const PairSetup s = make_setup(0.02, 0.5, 0.0);
  const double delta = s.cs.law.jkr.delta_C;
  ContactHistory h = touching_history(s, delta);
  h.xi = Vec3(2e-10, 1e-10, 0.0);
  const double len = h.xi.norm();
  ContactKinematics k;
  k.delta = delta;
  const double theta = 0.3;
  k.n = Vec3(std::sin(theta), 0.0, std::cos(theta));  // the pair turned about y
  k.v_rel = Vec3::Zero();
  const ContactResult r = evaluate_contact(s.pm, s.cs, k, 1e-9, h);
  ASSERT_TRUE(r.active);
  EXPECT_NEAR(h.xi.dot(k.n), 0.0, 1e-12 * len);
  EXPECT_NEAR(h.xi.norm(), len, 1e-12 * len);
  EXPECT_NEAR(h.xi.y(), 1e-10 * len / std::hypot(2e-10 * std::cos(theta), 1e-10), 1e-12 * len);
  // Relative motion along n does not load the tangential spring.
  k.v_rel = 0.1 * k.n;
  evaluate_contact(s.pm, s.cs, k, 1e-9, h);
  EXPECT_NEAR(h.xi.norm(), len, 1e-12 * len);
}

TEST(Tangential, ZeroFrictionGivesNoTangentialForce) {
  const PairSetup s = make_setup(0.02, 0.0, 0.0, 0.5);
  ContactHistory h = touching_history(s, s.cs.law.jkr.delta_C);
  ContactKinematics k;
  k.delta = s.cs.law.jkr.delta_C;
  k.v_rel = Vec3(0.3, 0.1, -0.01);
  const ContactResult r = evaluate_contact(s.pm, s.cs, k, 1e-9, h);
  EXPECT_EQ(r.force_on_i.x(), 0.0);
  EXPECT_EQ(r.force_on_i.y(), 0.0);
  EXPECT_EQ(h.xi.norm(), 0.0);
}

TEST(Rolling, ConstantTorqueOpposesRelativeSpin) {
  const double mu_r = 0.05;
  const PairSetup s = make_setup(0.02, 0.5, mu_r);
  const double delta = 2.0 * s.cs.law.jkr.delta_C;
  ContactHistory h = touching_history(s, delta);
  ContactKinematics k;
  k.delta = delta;
  for (const Vec3& w : {Vec3(1e3, 0, 0), Vec3(0, -3e5, 2e4), Vec3(5e6, 5e6, 0)}) {
    k.omega_rel = w;
    const ContactResult r = evaluate_contact(s.pm, s.cs, k, 1e-9, h);
    const double M = mu_r * s.cs.R_star * std::abs(r.F_ne + 2.0 * s.cs.law.jkr.F_C);
    EXPECT_NEAR((r.rolling_torque_on_i + M * w.normalized()).norm(), 0.0, 1e-12 * M);
  }
}

TEST(Rolling, SwitchedOffBelowOneStepSpinChange) {
  const double mu_r = 0.05;
  const PairSetup s = make_setup(0.02, 0.5, mu_r);
  const double delta = s.cs.law.jkr.delta_C;
  ContactHistory h = touching_history(s, delta);
  ContactKinematics k;
  k.delta = delta;
  const double dt = 1e-9;
  const ContactResult probe = evaluate_contact(s.pm, s.cs, k, dt, h);
  const double M = mu_r * s.cs.R_star * std::abs(probe.F_ne + 2.0 * s.cs.law.jkr.F_C);
  const double w_min = M * dt / (0.4 * s.cs.m_star * s.cs.R_star * s.cs.R_star);
  k.omega_rel = Vec3(0.5 * w_min, 0, 0);
  EXPECT_EQ(evaluate_contact(s.pm, s.cs, k, dt, h).rolling_torque_on_i.norm(), 0.0);
  k.omega_rel = Vec3(2.0 * w_min, 0, 0);
  EXPECT_NEAR(evaluate_contact(s.pm, s.cs, k, dt, h).rolling_torque_on_i.norm(), M, 1e-12 * M);
}

TEST(Rolling, ZeroRollingFrictionDoesNoRollingWork) {
  const PairSetup s = make_setup(0.02, 0.5, 0.0);
  ContactHistory h = touching_history(s, s.cs.law.jkr.delta_C);
  ContactKinematics k;
  k.delta = s.cs.law.jkr.delta_C;
  for (const Vec3& w : {Vec3(1e6, 0, 0), Vec3(0, 1, 0), Vec3(3e7, -1e7, 2e5)}) {
    k.omega_rel = w;
    EXPECT_EQ(evaluate_contact(s.pm, s.cs, k, 1e-9, h).rolling_torque_on_i, Vec3::Zero());
  }
}

}  // namespace
}  // namespace admix::dem

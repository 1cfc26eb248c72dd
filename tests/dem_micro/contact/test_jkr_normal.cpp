// SPDX-License-Identifier: MIT
// The JKR normal law against its analytic parametric curves (Johnson, Kendall & Roberts 1971;
// docs/methods/contact.md), with x = a / a0:
//   delta / delta_C = 6^(1/3) [2 x^2 - (4/3) x^(1/2)],   F_ne / F_C = 4 x^3 - 4 x^(3/2).
// Checked: a(delta) and F_ne on the attached branch (compressive delta > 0 and tensile
// -delta_C < delta < 0) to 1e-10 relative, from the closed form and from warm starts; the
// approach branch (not yet touching, delta < 0) carries no force; a0, F_C, delta_C and a_min
// through their defining properties; Gamma = 0 is Hertz exactly; dU/d delta = F; the most
// tensile force of a slow displacement-controlled pull-off is F_C = 1.5 pi Gamma R* and the
// contact breaks at -delta_C.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "dem_micro/contact/contact_law.hpp"

namespace admix::dem {
namespace {

const double kPi = std::numbers::pi;

struct Jkr {
  PairMaterial pm;
  ContactScale cs;
};

Jkr make_jkr(double gamma, double R_star = 1.25e-6) {
  Material m;  // E = 1e8 Pa, nu = 0.3
  Material other;
  other.youngs_modulus = 3e9;
  other.poisson_ratio = 0.25;
  Jkr j;
  j.pm = make_pair_material(m, other, gamma);
  j.cs = make_contact_scale(j.pm, R_star, 1e-13);
  return j;
}

// Points along the attached branch, x = a / a0, from just above the fold (x_min = 6^(-2/3)) to
// deep compression; none exactly at x = 1 where F_ne = 0.
std::vector<double> branch_points() {
  std::vector<double> xs;
  const double x_min = 1.0 / std::cbrt(36.0);
  for (double f : {1.01, 1.05, 1.2, 1.5, 2.0, 2.5, 3.0}) xs.push_back(f * x_min);  // tensile, delta < 0
  for (double x : {0.95, 1.003, 1.1, 1.5, 2.0, 4.0, 10.0, 30.0}) xs.push_back(x);
  return xs;
}

TEST(JkrNormal, ContactRadiusAndForceOnBothSidesOfZeroOverlap) {
  for (double gamma : {0.02, 0.2}) {
    const Jkr j = make_jkr(gamma);
    const double sixth = std::cbrt(6.0);
    int negative_overlap = 0;
    int positive_overlap = 0;
    for (double x : branch_points()) {
      const double delta = j.cs.law.jkr.delta_C * sixth * (2.0 * x * x - (4.0 / 3.0) * std::sqrt(x));
      const double force = j.cs.law.jkr.F_C * (4.0 * x * x * x - 4.0 * x * std::sqrt(x));
      const double a_exact = x * j.cs.law.jkr.a0;
      (delta < 0.0 ? negative_overlap : positive_overlap) += 1;
      for (double guess : {0.0, 0.9 * a_exact, 1.1 * a_exact, 3.0 * a_exact, j.cs.law.jkr.a_min, 1e-30, 1e3}) {
        const double a = jkr_contact_radius(j.pm, j.cs.law.jkr, delta, guess);
        EXPECT_NEAR(a, a_exact, 1e-10 * a_exact) << "x = " << x << ", guess " << guess;
        EXPECT_NEAR(jkr_force(j.pm, j.cs.law.jkr, a), force, 1e-10 * std::abs(force)) << "x = " << x;
      }
      // The dimensional curves of the header agree with the normalised ones.
      EXPECT_NEAR(jkr_overlap(j.pm, j.cs.law.jkr, a_exact), delta, 1e-12 * std::abs(delta) + 1e-12 * j.cs.law.jkr.delta_C);
    }
    EXPECT_EQ(negative_overlap, 6);
    EXPECT_EQ(positive_overlap, 9);
  }
}

TEST(JkrNormal, ScalesHaveTheirDefiningProperties) {
  const Jkr j = make_jkr(0.02);
  const double R = j.cs.R_star;
  // Values from the formulas of docs/methods/contact.md, written out independently here.
  const double E_star = 1.0 / ((1 - 0.09) / 1e8 + (1 - 0.0625) / 3e9);
  EXPECT_NEAR(j.pm.E_star, E_star, 1e-12 * E_star);
  EXPECT_NEAR(j.cs.law.jkr.a0, std::pow(9.0 * kPi * 0.02 * R * R / (2.0 * E_star), 1.0 / 3.0), 1e-12 * j.cs.law.jkr.a0);
  EXPECT_NEAR(j.cs.law.jkr.F_C, 1.5 * kPi * 0.02 * R, 1e-15);
  EXPECT_NEAR(j.cs.law.jkr.delta_C, j.cs.law.jkr.a0 * j.cs.law.jkr.a0 / (2.0 * std::pow(6.0, 1.0 / 3.0) * R), 1e-12 * j.cs.law.jkr.delta_C);
  // a0 is the radius at zero load; the most tensile force on the branch is -F_C, at
  // a = a0 / 2^(2/3); the fold (d delta / d a = 0) is at a_min, delta = -delta_C.
  EXPECT_NEAR(jkr_force(j.pm, j.cs.law.jkr, j.cs.law.jkr.a0), 0.0, 1e-12 * j.cs.law.jkr.F_C);
  EXPECT_NEAR(jkr_force(j.pm, j.cs.law.jkr, j.cs.law.jkr.a0 / std::cbrt(4.0)), -j.cs.law.jkr.F_C, 1e-12 * j.cs.law.jkr.F_C);
  EXPECT_NEAR(jkr_overlap(j.pm, j.cs.law.jkr, j.cs.law.jkr.a_min), -j.cs.law.jkr.delta_C, 1e-12 * j.cs.law.jkr.delta_C);
  const double h = 1e-6 * j.cs.law.jkr.a_min;
  const double slope = (jkr_overlap(j.pm, j.cs.law.jkr, j.cs.law.jkr.a_min + h) - jkr_overlap(j.pm, j.cs.law.jkr, j.cs.law.jkr.a_min - h)) / (2 * h);
  EXPECT_NEAR(slope * j.cs.law.jkr.a_min / j.cs.law.jkr.delta_C, 0.0, 1e-6);
  // Below the fold no attached state exists: the radius stays a_min.
  EXPECT_EQ(jkr_contact_radius(j.pm, j.cs.law.jkr, -1.5 * j.cs.law.jkr.delta_C, 0.0), j.cs.law.jkr.a_min);
}

TEST(JkrNormal, ZeroWorkOfAdhesionIsHertzExactly) {
  const Jkr j = make_jkr(0.0);
  EXPECT_EQ(j.cs.law.jkr.a0, 0.0);
  EXPECT_EQ(j.cs.law.jkr.F_C, 0.0);
  EXPECT_EQ(j.cs.law.jkr.delta_C, 0.0);
  const double R = j.cs.R_star;
  for (double delta : {1e-12, 3e-10, 1e-8, 2e-7}) {
    const double hertz = (4.0 / 3.0) * j.pm.E_star * std::sqrt(R) * std::pow(delta, 1.5);
    ContactHistory h;
    ContactKinematics k;
    k.delta = delta;
    const ContactResult r = evaluate_contact(j.pm, j.cs, k, 1e-9, h);
    ASSERT_TRUE(r.active);
    EXPECT_NEAR(r.F_ne, hertz, 2e-16 * hertz);
    EXPECT_EQ(r.a, std::sqrt(R * delta));
    EXPECT_EQ(jkr_contact_radius(j.pm, j.cs.law.jkr, delta, 0.0), std::sqrt(R * delta));
    EXPECT_NEAR(jkr_force(j.pm, j.cs.law.jkr, r.a), hertz, 1e-14 * hertz);
    EXPECT_NEAR(jkr_energy(j.pm, j.cs.law.jkr, delta), 0.4 * hertz * delta, 1e-14 * hertz * delta);
  }
  // Hertz contacts end as soon as the surfaces part, and carry no force before touching.
  ContactHistory h;
  ContactKinematics k;
  k.delta = 1e-9;
  ASSERT_TRUE(evaluate_contact(j.pm, j.cs, k, 1e-9, h).active);
  k.delta = -1e-15;
  EXPECT_FALSE(evaluate_contact(j.pm, j.cs, k, 1e-9, h).active);
  EXPECT_FALSE(h.touching);
}

TEST(JkrNormal, EnergyDerivativeIsTheForce) {
  for (double gamma : {0.0, 0.02, 0.2}) {
    const Jkr j = make_jkr(gamma);
    const double scale = gamma > 0.0 ? j.cs.law.jkr.delta_C : 1e-9;
    EXPECT_EQ(jkr_energy(j.pm, j.cs.law.jkr, -j.cs.law.jkr.delta_C), 0.0);
    for (double d : {-0.9, -0.5, -0.1, 0.0, 0.3, 1.0, 5.0, 40.0}) {
      if (gamma == 0.0 && d <= 0.0) continue;
      const double delta = d * scale;
      const double h = 1e-5 * scale;
      const double dU = (jkr_energy(j.pm, j.cs.law.jkr, delta + h) - jkr_energy(j.pm, j.cs.law.jkr, delta - h)) / (2.0 * h);
      const double F = jkr_force(j.pm, j.cs.law.jkr, jkr_contact_radius(j.pm, j.cs.law.jkr, delta, 0.0));
      const double F_scale = gamma > 0.0 ? j.cs.law.jkr.F_C : std::abs(F);
      EXPECT_NEAR(dU, F, 1e-6 * std::max(std::abs(F), F_scale)) << "gamma " << gamma << " delta/scale " << d;
    }
  }
}

// Drives an attached contact from compression to break in small displacement steps, as a slow
// testing machine would, with the full law (no damping needed: v_rel = 0).
TEST(JkrNormal, DisplacementControlledPullOff) {
  const Jkr j = make_jkr(0.02);
  const double dC = j.cs.law.jkr.delta_C;
  ContactHistory h;
  ContactKinematics k;
  // Approach: no force until the surfaces touch.
  for (double d = -2.0 * dC; d < 0.0; d += 0.01 * dC) {
    k.delta = d;
    EXPECT_FALSE(evaluate_contact(j.pm, j.cs, k, 1e-9, h).active) << d / dC;
  }
  // Touch at delta = 0: the contact jumps onto the branch at a = (4/9)^(1/3) a0, F = -8/9 F_C.
  k.delta = 0.0;
  ContactResult r = evaluate_contact(j.pm, j.cs, k, 1e-9, h);
  ASSERT_TRUE(r.active);
  EXPECT_NEAR(r.a, std::cbrt(4.0 / 9.0) * j.cs.law.jkr.a0, 1e-12 * j.cs.law.jkr.a0);
  EXPECT_NEAR(r.F_ne, -8.0 / 9.0 * j.cs.law.jkr.F_C, 1e-12 * j.cs.law.jkr.F_C);
  // Load to 3 delta_C, then unload until it breaks.
  const int n = 20000;
  for (int s = 0; s <= n; ++s) {
    k.delta = 3.0 * dC * s / n;
    ASSERT_TRUE(evaluate_contact(j.pm, j.cs, k, 1e-9, h).active);
  }
  double min_force = 0.0;
  double last_active = 0.0;
  double last_force = 0.0;
  double broke_at = 0.0;
  for (int s = 0; s <= 4 * n; ++s) {
    k.delta = 3.0 * dC - 4.5 * dC * s / (4 * n);
    r = evaluate_contact(j.pm, j.cs, k, 1e-9, h);
    if (!r.active) {
      broke_at = k.delta;
      break;
    }
    last_active = k.delta;
    last_force = r.F_ne;
    min_force = std::min(min_force, r.F_ne);
  }
  EXPECT_NEAR(-min_force, 1.5 * kPi * 0.02 * j.cs.R_star, 0.01 * j.cs.law.jkr.F_C);
  EXPECT_GT(last_active, -dC);
  EXPECT_LE(broke_at, -dC);
  EXPECT_NEAR(last_active, -dC, 1e-4 * dC);
  // F at the fold is (4/36 - 4/6) F_C; a step of 5.6e-5 delta_C short of it, a differs by
  // ~sqrt(5.6e-5) relative (a ~ sqrt(delta + delta_C) there), hence the 1 % tolerance.
  EXPECT_NEAR(last_force, -5.0 / 9.0 * j.cs.law.jkr.F_C, 1e-2 * j.cs.law.jkr.F_C);
  EXPECT_FALSE(h.touching);
  // Once broken, the approach branch applies again: nothing until the next touch.
  k.delta = -0.5 * dC;
  EXPECT_FALSE(evaluate_contact(j.pm, j.cs, k, 1e-9, h).active);
}

}  // namespace
}  // namespace admix::dem

// SPDX-License-Identifier: MIT
// Dynamic checks of the contact law on a head-on pair integrated in the test itself
// (head_on_support.hpp), independent of the engine:
//   * restitution within 1 % of the request for e = 0.1, 0.5, 0.9 at 0.1 and 1 m/s (Hertz,
//     EDEM/LIGGGHTS damping, docs/methods/contact.md), for two equal spheres and for a sphere on a wall;
//   * Hertz contact time 2.87 (m*^2/(R* E*^2 v))^(1/5) within 1 % (Johnson 1985 §11.4);
//   * JKR sticking velocity without damping: bisection of the integrated collision against the
//     energy balance of the analytic loading/unloading curves, by quadrature here, within 2 %.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "head_on_support.hpp"

namespace admix::dem {
namespace {

constexpr double kRadius = 2.5e-6;  // 5 um diameter primaries



struct Pair {
  PairMaterial pm;
  ContactScale cs;
  double radius_sum;
};

// wall = true: sphere on a plane (R* = R, m* = m, radius_sum = R: r is the centre-wall distance).
Pair make_pair(double e, double gamma, bool wall) {
  Pair p;
  p.pm = make_pair_material(test::primary_material(e), test::primary_material(e), gamma);
  const double m = test::primary_mass(kRadius);
  p.cs = wall ? make_contact_scale(p.pm, kRadius, m) : make_contact_scale(p.pm, 0.5 * kRadius, 0.5 * m);
  p.radius_sum = wall ? kRadius : 2.0 * kRadius;
  return p;
}

test::HeadOnRun collide(const Pair& p, double speed, double steps_per_contact = 4000.0) {
  test::HeadOnSetup s;
  s.pm = p.pm;
  s.cs = p.cs;
  s.radius_sum = p.radius_sum;
  s.speed = speed;
  const double tc = test::hertz_contact_time(p.pm, p.cs, speed);
  s.dt = tc / steps_per_contact;
  s.max_time = 20.0 * tc;
  return test::integrate_head_on(s);
}

struct RestitutionCase {
  double e;
  double speed;
  bool wall;
};

class Restitution : public ::testing::TestWithParam<RestitutionCase> {};

TEST_P(Restitution, MatchesRequestWithinOnePercent) {
  const RestitutionCase c = GetParam();
  const test::HeadOnRun run = collide(make_pair(c.e, 0.0, c.wall), c.speed);
  ASSERT_FALSE(run.stuck);
  EXPECT_NEAR(run.restitution, c.e, 0.01 * c.e) << "e requested " << c.e << " at " << c.speed << " m/s";
}

INSTANTIATE_TEST_SUITE_P(
    SpheresAndWall, Restitution,
    ::testing::Values(RestitutionCase{0.1, 0.1, false}, RestitutionCase{0.1, 1.0, false},
                      RestitutionCase{0.5, 0.1, false}, RestitutionCase{0.5, 1.0, false},
                      RestitutionCase{0.9, 0.1, false}, RestitutionCase{0.9, 1.0, false},
                      RestitutionCase{0.1, 0.1, true}, RestitutionCase{0.1, 1.0, true},
                      RestitutionCase{0.5, 0.1, true}, RestitutionCase{0.5, 1.0, true},
                      RestitutionCase{0.9, 0.1, true}, RestitutionCase{0.9, 1.0, true}));

TEST(HertzContact, ContactTimeMatchesJohnson) {
  for (double speed : {0.1, 1.0}) {
    const Pair p = make_pair(1.0, 0.0, false);
    const test::HeadOnRun run = collide(p, speed);
    ASSERT_FALSE(run.stuck);
    const double expected = test::hertz_contact_time(p.pm, p.cs, speed);
    EXPECT_NEAR(run.contact_time, expected, 0.01 * expected) << speed << " m/s";
    EXPECT_NEAR(run.restitution, 1.0, 1e-6);  // no damping: elastic to integration error
  }
}

// Energy the attached branch absorbs between delta = 0 and pull-off at -delta_C:
// W = -int_{a_min}^{a(0)} F_ne(a) delta'(a) da, by composite Gauss-Legendre (5 points) on the
// parametric curves written out here (not the library's jkr_energy).
double adhesion_loss_by_quadrature(const PairMaterial& pm, const ContactScale& cs) {
  const double R = cs.R_star;
  const double c = std::sqrt(2.0 * std::numbers::pi * pm.gamma / pm.E_star);
  const double a_lo = cs.law.jkr.a0 / std::cbrt(36.0);  // d delta / d a = 0 there
  const double a_hi = std::cbrt(c * c * R * R);  // delta(a) = 0
  auto integrand = [&](double a) {
    const double force = 4.0 * pm.E_star * a * a * a / (3.0 * R) - std::sqrt(8.0 * std::numbers::pi * pm.gamma * pm.E_star * a * a * a);
    const double ddelta_da = 2.0 * a / R - 0.5 * c / std::sqrt(a);
    return force * ddelta_da;
  };
  const double x[5] = {0.0, -0.5384693101056831, 0.5384693101056831, -0.9061798459386640, 0.9061798459386640};
  const double w[5] = {0.5688888888888889, 0.4786286704993665, 0.4786286704993665, 0.2369268850561891, 0.2369268850561891};
  const int panels = 200;
  const double h = (a_hi - a_lo) / panels;
  double sum = 0.0;
  for (int p = 0; p < panels; ++p) {
    const double mid = a_lo + (p + 0.5) * h;
    for (int q = 0; q < 5; ++q) {
      sum += 0.5 * h * w[q] * integrand(mid + 0.5 * h * x[q]);
    }
  }
  return -sum;
}

TEST(JkrSticking, BisectionMatchesEnergyBalance) {
  for (bool wall : {false, true}) {
    const Pair p = make_pair(1.0, 0.02, wall);
    const double loss = adhesion_loss_by_quadrature(p.pm, p.cs);
    ASSERT_GT(loss, 0.0);
    const double v_expected = std::sqrt(2.0 * loss / p.cs.m_star);

    // Time step: resolve both the Hertz-like contact time and the pull-off stroke delta_C.
    auto run_at = [&](double v) {
      test::HeadOnSetup s;
      s.pm = p.pm;
      s.cs = p.cs;
      s.radius_sum = p.radius_sum;
      s.speed = v;
      s.dt = std::min(test::hertz_contact_time(p.pm, p.cs, v) / 2000.0, p.cs.law.jkr.delta_C / v / 200.0);
      s.max_time = 4000.0 * s.dt + 40.0 * test::hertz_contact_time(p.pm, p.cs, v);
      return test::integrate_head_on(s);
    };
    double lo = 0.2 * v_expected;  // sticks
    double hi = 5.0 * v_expected;  // rebounds
    ASSERT_TRUE(run_at(lo).stuck);
    ASSERT_FALSE(run_at(hi).stuck);
    for (int it = 0; it < 30 && hi - lo > 1e-4 * v_expected; ++it) {
      const double mid = 0.5 * (lo + hi);
      (run_at(mid).stuck ? lo : hi) = mid;
    }
    const double v_stick = 0.5 * (lo + hi);
    EXPECT_NEAR(v_stick, v_expected, 0.02 * v_expected) << (wall ? "wall" : "spheres");
    // Above it, the rebound speed obeys the same balance: e^2 = 1 - v_s^2 / v^2.
    const test::HeadOnRun fast = run_at(2.0 * v_expected);
    EXPECT_NEAR(fast.restitution, std::sqrt(1.0 - 0.25), 0.01);
  }
}

}  // namespace
}  // namespace admix::dem

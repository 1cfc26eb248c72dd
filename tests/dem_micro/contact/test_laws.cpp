// SPDX-License-Identifier: MIT
// Property tests over every registered contact law (law_registry.cpp, contact_laws.hpp), each run
// for all the laws the registry lists, so a new law is tested by adding its row:
//   * the registry: names round-trip, an unknown name is an error listing them, precedence;
//   * dU/d delta = F_ne (central differences, 1e-6 of the force scale) from the break to 5 % of R*,
//     and U = 0 at and beyond the break;
//   * the pull-off force (the least force of the attached branch) against its analytic value:
//     JKR 1.5 pi Gamma R* (Johnson, Kendall & Roberts 1971), DMT 2 pi Gamma R* (Derjaguin, Muller
//     & Toporov 1975), none for Hertz-Mindlin and the linear spring, within 1e-6;
//   * the restitution of a head-on impact without adhesion against the requested e: within 1 %
//     for the Hertz-type laws (the EDEM/LIGGGHTS dashpot, docs/methods/contact.md#damping) and
//     0.2 % for the linear spring-dashpot, where e = exp(-pi zeta / sqrt(1 - zeta^2)) is exact;
//   * the Hertz limit: JKR and DMT with Gamma = 0 give the Hertz-Mindlin force bit for bit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "head_on_support.hpp"

namespace admix::dem {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kRadius = 2.5e-6;
constexpr double kGamma = 0.02;



struct LawPair {
  PairMaterial pm;
  ContactScale cs;
};

// Two equal 5 um spheres (R* = R/2, m* = m/2) under `law`.
LawPair make(ContactLawKind law, double gamma, double e = 0.5) {
  LawPair p;
  p.pm = make_pair_material(test::primary_material(e), test::primary_material(e), gamma);
  p.pm.law = law;
  p.cs = make_contact_scale(p.pm, 0.5 * kRadius, 0.5 * test::primary_mass(kRadius));
  return p;
}

// Analytic pull-off force of each law for the pair above.
double analytic_pull_off(ContactLawKind law, double gamma) {
  const double R = 0.5 * kRadius;
  switch (law) {
    case ContactLawKind::Jkr: return 1.5 * kPi * gamma * R;
    case ContactLawKind::Dmt: return 2.0 * kPi * gamma * R;
    case ContactLawKind::HertzMindlin:
    case ContactLawKind::LinearSpringDashpot: return 0.0;
  }
  return -1.0;
}

class EveryLaw : public ::testing::TestWithParam<std::string> {
 protected:
  ContactLawKind law() const { return contact_law_from_name(GetParam()); }
};

TEST(LawRegistry, NamesRoundTripAndUnknownNamesAreListed) {
  const std::vector<std::string> names = contact_law_names();
  ASSERT_EQ(names.size(), static_cast<std::size_t>(kContactLawCount));
  for (const std::string& n : names) EXPECT_EQ(contact_law_name(contact_law_from_name(n)), n);
  try {
    contact_law_from_name("hooke");
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'hooke'"), std::string::npos) << what;
    for (const std::string& n : names) EXPECT_NE(what.find(n), std::string::npos) << what;
  }
  // Precedence: the adhesive law of one species wins over the cheap law of the other, both ways.
  EXPECT_EQ(pair_contact_law(ContactLawKind::LinearSpringDashpot, ContactLawKind::Jkr), ContactLawKind::Jkr);
  EXPECT_EQ(pair_contact_law(ContactLawKind::Jkr, ContactLawKind::LinearSpringDashpot), ContactLawKind::Jkr);
  EXPECT_EQ(pair_contact_law(ContactLawKind::HertzMindlin, ContactLawKind::Dmt), ContactLawKind::Dmt);
  EXPECT_EQ(pair_contact_law(ContactLawKind::HertzMindlin, ContactLawKind::LinearSpringDashpot),
            ContactLawKind::HertzMindlin);
}

TEST_P(EveryLaw, EnergyDerivativeIsTheForceAndTheEnergyVanishesAtTheBreak) {
  const LawPair p = make(law(), kGamma);
  const double R = p.cs.R_star;
  const double lo = -p.cs.break_gap;
  const double hi = 0.05 * R;
  const double scale = std::max(contact_normal_force(p.pm, p.cs, hi), p.cs.pull_off);
  ASSERT_GT(scale, 0.0);
  const double h = 1e-7 * (hi - lo);
  for (int k = 1; k < 200; ++k) {
    const double delta = lo + (hi - lo) * k / 200.0;
    if (std::abs(delta) < 2 * h) continue;  // DMT's force jumps at the touch point
    const double dU = (contact_energy(p.pm, p.cs, delta + h) - contact_energy(p.pm, p.cs, delta - h)) / (2 * h);
    EXPECT_NEAR(dU, contact_normal_force(p.pm, p.cs, delta), 1e-6 * scale) << GetParam() << " delta " << delta;
  }
  EXPECT_NEAR(contact_energy(p.pm, p.cs, lo + 1e-9 * (hi - lo)), 0.0, 1e-6 * scale * (hi - lo)) << GetParam();
  EXPECT_EQ(contact_energy(p.pm, p.cs, lo - 1e-3 * (hi - lo)), 0.0) << GetParam();
}

TEST_P(EveryLaw, PullOffForceIsTheAnalyticValue) {
  const LawPair p = make(law(), kGamma);
  const double expected = analytic_pull_off(law(), kGamma);
  EXPECT_NEAR(p.cs.pull_off, expected, 1e-12 * (expected + 1e-30)) << GetParam();
  // The least force over the attached branch, fine sampling from the break to touch plus a bit,
  // refined near its minimum.
  const double lo = -p.cs.break_gap;
  const double hi = p.cs.break_gap > 0.0 ? p.cs.break_gap : 1e-3 * p.cs.R_star;
  double best_d = lo;
  double f_min = contact_normal_force(p.pm, p.cs, lo);
  for (int k = 0; k <= 20000; ++k) {
    const double d = lo + (hi - lo) * k / 20000.0;
    const double f = contact_normal_force(p.pm, p.cs, d);
    if (f < f_min) {
      f_min = f;
      best_d = d;
    }
  }
  const double F_ref = analytic_pull_off(ContactLawKind::Jkr, kGamma);
  EXPECT_NEAR(-f_min, expected, 1e-6 * F_ref) << GetParam() << " at delta " << best_d;
}

TEST_P(EveryLaw, RestitutionWithoutAdhesionIsTheRequestedOne) {
  for (double e : {0.3, 0.5, 0.9}) {
    for (double v : {0.1, 1.0}) {
      const LawPair p = make(law(), 0.0, e);
      test::HeadOnSetup s;
      s.pm = p.pm;
      s.cs = p.cs;
      s.radius_sum = 2.0 * kRadius;
      s.speed = v;
      const bool linear = law() == ContactLawKind::LinearSpringDashpot;
      const double tc = linear ? kPi * std::sqrt(p.cs.m_star / p.cs.law.linear.k_n)
                               : test::hertz_contact_time(p.pm, p.cs, v);
      s.dt = tc / 4000.0;
      s.max_time = 20.0 * tc;
      const test::HeadOnRun r = test::integrate_head_on(s);
      ASSERT_FALSE(r.stuck) << GetParam() << " e " << e << " v " << v;
      EXPECT_NEAR(r.restitution, e, (linear ? 0.002 : 0.01) * e) << GetParam() << " e " << e << " v " << v;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Registry, EveryLaw, ::testing::ValuesIn(contact_law_names()),
                         [](const ::testing::TestParamInfo<std::string>& i) { return i.param; });

TEST(LawLimits, AdhesiveLawsWithoutAdhesionAreHertzBitForBit) {
  const LawPair hertz = make(ContactLawKind::HertzMindlin, 0.0);
  for (ContactLawKind k : {ContactLawKind::Jkr, ContactLawKind::Dmt}) {
    const LawPair p = make(k, 0.0);
    EXPECT_EQ(p.cs.pull_off, 0.0);
    EXPECT_EQ(p.cs.break_gap, 0.0);
    for (double d : {-1e-9, 0.0, 1e-9, 1e-8, 1e-7}) {
      EXPECT_EQ(contact_normal_force(p.pm, p.cs, d), contact_normal_force(hertz.pm, hertz.cs, d)) << d;
      EXPECT_EQ(contact_energy(p.pm, p.cs, d), contact_energy(hertz.pm, hertz.cs, d)) << d;
    }
  }
}

}  // namespace
}  // namespace admix::dem

// SPDX-License-Identifier: MIT
// The two-pair kernel (contact_kernel_pairs.hpp) against the one-pair kernel (contact_finish,
// contact_kernel.hpp), bit for bit, for every law: forces, rolling torques and the new tangential
// displacement of each lane, over random contacts that reach every branch of the law (sticking and
// sliding, rolling and below the rolling threshold, the rotation's series and its exact form for a
// normal turned by a large angle, a new contact with xi = 0, frictionless and rolling-free pairs);
// and the first stage (contact_normal_x2 against contact_normal): touch state, normal force and
// the contact radius of each lane over new, attached, breaking and cold-started contacts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <random>

#include "dem_micro/contact/contact_kernel_pairs.hpp"

namespace admix::dem {
namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool same_bits(const Real3& a, const Real3& b) { return same_bits(a.x, b.x) && same_bits(a.y, b.y) && same_bits(a.z, b.z); }

struct Lane {
  Real3 n;
  double F_ne = 0.0;
  ContactHistory h;
  PairMotion kin;
  PairMotion damp;
};

struct Tally {
  int sliding = 0;
  int sticking = 0;
  int rolling = 0;
  int not_rolling = 0;
  int turned = 0;  // the normal turned by more than the rotation's series covers
  int fresh = 0;   // xi = 0
};

class PairKernel : public ::testing::Test {
 protected:
  std::mt19937_64 rng{20261221};
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }
  Real3 vec(double scale) { return {uniform(-scale, scale), uniform(-scale, scale), uniform(-scale, scale)}; }
  Real3 unit() {
    const Real3 v = vec(1.0);
    return (1.0 / std::sqrt(dot(v, v))) * v;
  }

  // A contact of radius ~ 0.1 um on 5 um primaries, its motion and last tangential displacement
  // drawn over ranges that make every branch likely.
  Lane draw(Tally& t) {
    Lane l;
    l.n = unit();
    l.F_ne = uniform(-2e-7, 4e-7);
    l.h.a = uniform(2e-8, 2e-7);
    l.h.s = std::sqrt(l.h.a);
    l.h.touching = true;
    const int kind = static_cast<int>(uniform(0.0, 4.0));
    Real3 xi = vec(kind == 0 ? 1e-8 : 1e-9);
    if (kind == 1) {
      xi = Real3{};  // a new contact
      ++t.fresh;
    } else if (kind == 2) {
      ++t.turned;  // xi far out of the tangent plane of n
    } else {
      xi = xi - dot(xi, l.n) * l.n + 1e-4 * dot(xi, l.n) * l.n;  // almost in the plane: the series
    }
    l.h.xi = to_vec3(xi);
    const double spin = uniform(0.0, 1.0) < 0.5 ? 3e2 : 3e4;
    l.kin = PairMotion{.dv = vec(1.0), .wsum = vec(1e-6 * spin), .w_rel = vec(spin)};
    l.damp = PairMotion{.dv = vec(1.0), .wsum = vec(1e-6 * spin), .w_rel = vec(spin)};
    return l;
  }

  template <class Law>
  void compare(ContactLawKind kind, double mu_s, double mu_r, Tally& t) {
    Material m;
    m.sliding_friction = mu_s;
    m.rolling_friction = mu_r;
    PairMaterial pm = make_pair_material(m, m, kind == ContactLawKind::Jkr || kind == ContactLawKind::Dmt ? 0.02 : 0.0);
    pm.law = kind;
    const ContactScale cs = make_contact_scale(pm, 1.25e-6, 4.9e-14);
    const double dt = 5e-9;
    for (int trial = 0; trial < 400; ++trial) {
      Lane l[2] = {draw(t), draw(t)};
      ContactHistory h[2] = {l[0].h, l[1].h};
      PairForces one[2];
      for (int k = 0; k < 2; ++k) {
        one[k] = contact_finish<Law>(pm, cs, l[k].n, l[k].F_ne, l[k].kin, l[k].damp, dt, h[k]);
        (one[k].sliding ? t.sliding : t.sticking) += 1;
        (dot(one[k].rolling_torque_on_i, one[k].rolling_torque_on_i) > 0.0 ? t.rolling : t.not_rolling) += 1;
      }
      auto both = [&](auto field) {
        return Real3x2{Lanes2{field(l[0]).x, field(l[1]).x}, Lanes2{field(l[0]).y, field(l[1]).y},
                       Lanes2{field(l[0]).z, field(l[1]).z}};
      };
      const PairMotionx2 kin{.dv = both([](const Lane& q) { return q.kin.dv; }),
                             .wsum = both([](const Lane& q) { return q.kin.wsum; }),
                             .w_rel = both([](const Lane& q) { return q.kin.w_rel; })};
      const PairMotionx2 damp{.dv = both([](const Lane& q) { return q.damp.dv; }),
                              .wsum = both([](const Lane& q) { return q.damp.wsum; }),
                              .w_rel = both([](const Lane& q) { return q.damp.w_rel; })};
      const PairForcesx2 two = contact_finish_x2<Law>(
          pm, cs, both([](const Lane& q) { return q.n; }), Lanes2{l[0].F_ne, l[1].F_ne}, Lanes2{l[0].h.a, l[1].h.a},
          Lanes2{l[0].h.s, l[1].h.s}, real3x2(l[0].h.xi, l[1].h.xi), kin, damp, dt);
      for (int k = 0; k < 2; ++k) {
        ASSERT_TRUE(same_bits(lane(two.force_on_i, k), one[k].force_on_i)) << "law " << contact_law_name(kind) << ", trial " << trial << ", lane " << k;
        ASSERT_TRUE(same_bits(lane(two.rolling_torque_on_i, k), one[k].rolling_torque_on_i)) << "trial " << trial;
        ASSERT_TRUE(same_bits(lane(two.xi, k), real3(h[k].xi))) << "trial " << trial;
      }
    }
  }
};

TEST_F(PairKernel, TwoPairsGiveTheBitsOfOneEachForEveryLaw) {
  Tally t;
  compare<JkrLaw>(ContactLawKind::Jkr, 0.5, 0.05, t);
  compare<DmtLaw>(ContactLawKind::Dmt, 0.5, 0.05, t);
  compare<HertzLaw>(ContactLawKind::HertzMindlin, 0.5, 0.05, t);
  compare<LinearLaw>(ContactLawKind::LinearSpringDashpot, 0.5, 0.05, t);
  compare<AnyLaw>(ContactLawKind::Jkr, 0.3, 0.1, t);
  compare<JkrLaw>(ContactLawKind::Jkr, 0.0, 0.0, t);  // no friction, no rolling resistance
  // Every branch was reached (else the comparison proves less than it claims).
  EXPECT_GT(t.sliding, 100);
  EXPECT_GT(t.sticking, 100);
  EXPECT_GT(t.rolling, 100);
  EXPECT_GT(t.not_rolling, 100);
  EXPECT_GT(t.turned, 100);
  EXPECT_GT(t.fresh, 100);
}


// Counts of the first stage's branches over the trials.
struct NormalTally {
  int fresh = 0;     // a new contact (the closed-form root)
  int warm = 0;      // an attached contact from the last step's root
  int cold = 0;      // an attached contact whose warm start is far off (Newton steps or the closed form)
  int inactive = 0;  // apart, or broken
};

class PairNormal : public ::testing::Test {
 protected:
  std::mt19937_64 rng{20261222};
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }

  // A pair at overlap delta with a history that reaches every branch of the touch rule and of
  // the JKR solve (in units of the break range delta_C where it has one).
  void draw(const PairMaterial& pm, const ContactScale& cs, double& delta, ContactHistory& h, NormalTally& t) {
    const double dc = cs.break_gap > 0.0 ? cs.break_gap : 1e-9;
    delta = uniform(-1.3 * dc, 4.0 * dc);
    h = ContactHistory{};
    const int kind = static_cast<int>(uniform(0.0, 4.0));
    if (kind == 0) {
      ++t.fresh;
      return;
    }
    h.touching = true;
    h.xi = Vec3(uniform(-1e-9, 1e-9), uniform(-1e-9, 1e-9), uniform(-1e-9, 1e-9));
    const double last = kind == 3 ? delta + uniform(-2.0, 2.0) * dc : delta * (1.0 + uniform(-1e-3, 1e-3));
    (kind == 3 ? t.cold : t.warm) += 1;
    // The last step's contact radius as the law left it.
    ContactHistory g;
    g.touching = true;
    double F = 0.0;
    contact_normal<AnyLaw>(pm, cs, std::max(last, -0.99 * dc), g, F);
    h.a = g.a;
    h.s = g.s;
  }

  template <class Law>
  void compare(ContactLawKind kind, double gamma, NormalTally& t) {
    Material m;
    PairMaterial pm = make_pair_material(m, m, gamma);
    pm.law = kind;
    const ContactScale cs = make_contact_scale(pm, 1.25e-6, 4.9e-14);
    for (int trial = 0; trial < 2000; ++trial) {
      double delta[2];
      ContactHistory h1[2];
      for (int k = 0; k < 2; ++k) draw(pm, cs, delta[k], h1[k], t);
      ContactHistory h2[2] = {h1[0], h1[1]};
      double F1[2] = {0.0, 0.0};
      bool act1[2];
      for (int k = 0; k < 2; ++k) {
        act1[k] = contact_normal<Law>(pm, cs, delta[k], h1[k], F1[k]);
        if (!act1[k]) ++t.inactive;
      }
      Lanes2 F2{};
      const Mask2 act2 = contact_normal_x2<Law>(pm, cs, Lanes2{delta[0], delta[1]}, h2[0], h2[1], F2);
      for (int k = 0; k < 2; ++k) {
        ASSERT_EQ(act2[k] != 0, act1[k]) << "law " << contact_law_name(kind) << ", trial " << trial << ", lane " << k;
        if (act1[k]) {
          ASSERT_TRUE(same_bits(F2[k], F1[k])) << "law " << contact_law_name(kind) << ", trial " << trial;
        }
        ASSERT_TRUE(same_bits(h2[k].a, h1[k].a) && same_bits(h2[k].s, h1[k].s)) << "trial " << trial;
        ASSERT_EQ(h2[k].touching, h1[k].touching) << "trial " << trial;
        ASSERT_TRUE(same_bits(real3(h2[k].xi), real3(h1[k].xi))) << "trial " << trial;
      }
    }
  }
};

TEST_F(PairNormal, TwoPairsGiveTheBitsOfOneEachForEveryLaw) {
  NormalTally t;
  compare<JkrLaw>(ContactLawKind::Jkr, 0.02, t);
  compare<JkrLaw>(ContactLawKind::Jkr, 0.0, t);  // Gamma = 0: Hertz
  compare<DmtLaw>(ContactLawKind::Dmt, 0.02, t);
  compare<HertzLaw>(ContactLawKind::HertzMindlin, 0.0, t);
  compare<LinearLaw>(ContactLawKind::LinearSpringDashpot, 0.0, t);
  compare<AnyLaw>(ContactLawKind::Jkr, 0.02, t);
  EXPECT_GT(t.fresh, 1000);
  EXPECT_GT(t.warm, 1000);
  EXPECT_GT(t.cold, 1000);
  EXPECT_GT(t.inactive, 1000);
}

}  // namespace
}  // namespace admix::dem

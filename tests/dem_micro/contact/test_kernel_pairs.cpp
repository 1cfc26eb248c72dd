// SPDX-License-Identifier: MIT
// The kernel over two and four pairs at once (contact_kernel_pairs.hpp; four lanes in code compiled
// for AVX2, on processors that have it) against the one-pair kernel (contact_finish,
// contact_kernel.hpp), bit for bit, for every law: forces, rolling torques and the new tangential
// displacement of each lane, over random contacts that reach every branch of the law (sticking and
// sliding, rolling and below the rolling threshold, the rotation's series and its exact form for a
// normal turned by a large angle, a new contact with xi = 0, frictionless and rolling-free pairs);
// and the first stage (contact_normal_lanes against contact_normal): touch state, normal force and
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

// A fixture whose comparison (Fixture::compare_every_law<V>) runs at two lanes and at four, the
// four as the AVX2 pair loop compiles them (on x86-64 only where the processor has AVX2).
template <class Fixture>
class EveryWidth : public ::testing::Test {
 protected:
  void compare_two() { static_cast<Fixture*>(this)->template compare_every_law<Lanes2>(); }
#if defined(__x86_64__) && defined(__GNUC__)
  [[gnu::target("avx2")]] void compare_four() { static_cast<Fixture*>(this)->template compare_every_law<Lanes4>(); }
  static bool four_lanes_run() { return __builtin_cpu_supports("avx2"); }
#else
  void compare_four() { static_cast<Fixture*>(this)->template compare_every_law<Lanes4>(); }
  static bool four_lanes_run() { return true; }
#endif
};

class PairKernel : public EveryWidth<PairKernel> {
 protected:
  friend class EveryWidth<PairKernel>;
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

  template <class Law, class V>
  [[gnu::always_inline]] void compare_lanes(ContactLawKind kind, double mu_s, double mu_r, Tally& t) {
    constexpr int W = kWidth<V>;
    Material m;
    m.sliding_friction = mu_s;
    m.rolling_friction = mu_r;
    PairMaterial pm = make_pair_material(m, m, kind == ContactLawKind::Jkr || kind == ContactLawKind::Dmt ? 0.02 : 0.0);
    pm.law = kind;
    const ContactScale cs = make_contact_scale(pm, 1.25e-6, 4.9e-14);
    const double dt = 5e-9;
    for (int trial = 0; trial < 400; ++trial) {
      Lane l[W];
      ContactHistory h[W];
      PairForces one[W];
      for (int k = 0; k < W; ++k) {
        l[k] = draw(t);
        h[k] = l[k].h;
        one[k] = contact_finish<Law>(pm, cs, l[k].n, l[k].F_ne, l[k].kin, l[k].damp, dt, h[k]);
        (one[k].sliding ? t.sliding : t.sticking) += 1;
        (dot(one[k].rolling_torque_on_i, one[k].rolling_torque_on_i) > 0.0 ? t.rolling : t.not_rolling) += 1;
      }
      auto all = [&](auto field) __attribute__((always_inline)) {
        return Real3s<V>{lanes::from<V>([&](int k) { return field(l[k]).x; }),
                         lanes::from<V>([&](int k) { return field(l[k]).y; }),
                         lanes::from<V>([&](int k) { return field(l[k]).z; })};
      };
      const PairMotions<V> kin{.dv = all([](const Lane& q) { return q.kin.dv; }),
                               .wsum = all([](const Lane& q) { return q.kin.wsum; }),
                               .w_rel = all([](const Lane& q) { return q.kin.w_rel; })};
      const PairMotions<V> damp{.dv = all([](const Lane& q) { return q.damp.dv; }),
                                .wsum = all([](const Lane& q) { return q.damp.wsum; }),
                                .w_rel = all([](const Lane& q) { return q.damp.w_rel; })};
      const double* xi[W];
      for (int k = 0; k < W; ++k) xi[k] = l[k].h.xi.data();
      const PairForcesLanes<V> lanes = contact_finish_lanes<Law>(
          pm, cs, all([](const Lane& q) { return q.n; }), lanes::from<V>([&](int k) { return l[k].F_ne; }),
          lanes::from<V>([&](int k) { return l[k].h.a; }), lanes::from<V>([&](int k) { return l[k].h.s; }),
          gather3<V>(xi), kin, damp, dt);
      for (int k = 0; k < W; ++k) {
        ASSERT_TRUE(same_bits(lane(lanes.force_on_i, k), one[k].force_on_i))
            << W << " lanes, law " << contact_law_name(kind) << ", trial " << trial << ", lane " << k;
        ASSERT_TRUE(same_bits(lane(lanes.rolling_torque_on_i, k), one[k].rolling_torque_on_i)) << "trial " << trial;
        ASSERT_TRUE(same_bits(lane(lanes.xi, k), real3(h[k].xi))) << "trial " << trial;
      }
    }
  }
  // Every law and friction setting at width V; every branch must have been reached (else the
  // comparison proves less than it claims).
  template <class V>
  [[gnu::always_inline]] void compare_every_law() {
    Tally t;
    compare_lanes<JkrLaw, V>(ContactLawKind::Jkr, 0.5, 0.05, t);
    compare_lanes<DmtLaw, V>(ContactLawKind::Dmt, 0.5, 0.05, t);
    compare_lanes<HertzLaw, V>(ContactLawKind::HertzMindlin, 0.5, 0.05, t);
    compare_lanes<LinearLaw, V>(ContactLawKind::LinearSpringDashpot, 0.5, 0.05, t);
    compare_lanes<AnyLaw, V>(ContactLawKind::Jkr, 0.3, 0.1, t);
    compare_lanes<JkrLaw, V>(ContactLawKind::Jkr, 0.0, 0.0, t);  // no friction, no rolling resistance
    EXPECT_GT(t.sliding, 100);
    EXPECT_GT(t.sticking, 100);
    EXPECT_GT(t.rolling, 100);
    EXPECT_GT(t.not_rolling, 100);
    EXPECT_GT(t.turned, 100);
    EXPECT_GT(t.fresh, 100);
  }
};

TEST_F(PairKernel, TwoPairsGiveTheBitsOfOneEachForEveryLaw) { compare_two(); }

TEST_F(PairKernel, FourPairsGiveTheBitsOfOneEachForEveryLaw) {
  if (!four_lanes_run()) GTEST_SKIP() << "four lanes run only on processors with AVX2";
  compare_four();
}

// Counts of the first stage's branches over the trials.
struct NormalTally {
  int fresh = 0;     // a new contact (the closed-form root)
  int warm = 0;      // an attached contact from the last step's root
  int cold = 0;      // an attached contact whose warm start is far off (Newton steps or the closed form)
  int inactive = 0;  // apart, or broken
};

class PairNormal : public EveryWidth<PairNormal> {
 protected:
  friend class EveryWidth<PairNormal>;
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

  template <class Law, class V>
  [[gnu::always_inline]] void compare_lanes(ContactLawKind kind, double gamma, NormalTally& t) {
    constexpr int W = kWidth<V>;
    Material m;
    PairMaterial pm = make_pair_material(m, m, gamma);
    pm.law = kind;
    const ContactScale cs = make_contact_scale(pm, 1.25e-6, 4.9e-14);
    for (int trial = 0; trial < 2000; ++trial) {
      double delta[W];
      ContactHistory h1[W];
      ContactHistory h2[W];
      ContactHistory* h2p[W];
      double F1[W];
      bool act1[W];
      for (int k = 0; k < W; ++k) {
        draw(pm, cs, delta[k], h1[k], t);
        h2[k] = h1[k];
        h2p[k] = &h2[k];
        F1[k] = 0.0;
        act1[k] = contact_normal<Law>(pm, cs, delta[k], h1[k], F1[k]);
        if (!act1[k]) ++t.inactive;
      }
      V F2{};
      const MaskOf<V> act2 =
          contact_normal_lanes<Law>(pm, cs, lanes::from<V>([&](int k) { return delta[k]; }), h2p, F2);
      for (int k = 0; k < W; ++k) {
        ASSERT_EQ(act2[k] != 0, act1[k]) << W << " lanes, law " << contact_law_name(kind) << ", trial " << trial
                                         << ", lane " << k;
        if (act1[k]) {
          ASSERT_TRUE(same_bits(F2[k], F1[k])) << "law " << contact_law_name(kind) << ", trial " << trial;
        }
        ASSERT_TRUE(same_bits(h2[k].a, h1[k].a) && same_bits(h2[k].s, h1[k].s)) << "trial " << trial;
        ASSERT_EQ(h2[k].touching, h1[k].touching) << "trial " << trial;
        ASSERT_TRUE(same_bits(real3(h2[k].xi), real3(h1[k].xi))) << "trial " << trial;
      }
    }
  }
  template <class V>
  [[gnu::always_inline]] void compare_every_law() {
    NormalTally t;
    compare_lanes<JkrLaw, V>(ContactLawKind::Jkr, 0.02, t);
    compare_lanes<JkrLaw, V>(ContactLawKind::Jkr, 0.0, t);  // Gamma = 0: Hertz
    compare_lanes<DmtLaw, V>(ContactLawKind::Dmt, 0.02, t);
    compare_lanes<HertzLaw, V>(ContactLawKind::HertzMindlin, 0.0, t);
    compare_lanes<LinearLaw, V>(ContactLawKind::LinearSpringDashpot, 0.0, t);
    compare_lanes<AnyLaw, V>(ContactLawKind::Jkr, 0.02, t);
    EXPECT_GT(t.fresh, 1000);
    EXPECT_GT(t.warm, 1000);
    EXPECT_GT(t.cold, 1000);
    EXPECT_GT(t.inactive, 1000);
  }
};

TEST_F(PairNormal, TwoPairsGiveTheBitsOfOneEachForEveryLaw) { compare_two(); }

TEST_F(PairNormal, FourPairsGiveTheBitsOfOneEachForEveryLaw) {
  if (!four_lanes_run()) GTEST_SKIP() << "four lanes run only on processors with AVX2";
  compare_four();
}

}  // namespace
}  // namespace admix::dem

// SPDX-License-Identifier: MIT
// The normal contact laws as evaluators (docs/methods/contact.md#contact-laws), in the manner of
// HOOMD-blue's pair evaluators: each law is a type with its derived parameters (`Params`, made and
// checked once per pair by make_contact_scale) and static functions that answer
//   normal(P, pm, delta, h)   the elastic normal force F_ne at overlap delta (> 0 repulsive) of an
//                             attached contact; writes the contact radius a and sqrt(a) to h
//   normal_dashpot(P, cs, a, s)  the normal dashpot coefficient c_n (F_nd = c_n v_n) at contact
//                             radius a (s = sqrt(a)), as the law's normal() left them in the history
//   tangential(P, pm, cs, a, s)  the tangential spring k_t and its dashpot c_t (asked only where the
//                             pair has friction, so a frictionless pair does not form them)
//                             These two are templates on the number type: double, or two pairs
//                             at once (contact_kernel_pairs.hpp), with the same operations per lane.
//   energy(P, pm, delta)      the energy stored in an attached contact, zero at its break, with
//                             dU/d delta = F_ne
// The touch state (a contact begins at delta >= 0 and ends at delta <= -break_gap, or delta < 0
// when break_gap = 0), the pull-off force and the break range are the same fields of ContactScale
// for every law (contact_kernel.hpp). SI units.
//   JkrLaw        JKR (Johnson, Kendall & Roberts 1971) with displacement-controlled hysteresis:
//                 delta = a^2/R* - c sqrt(a), F_ne = 4E* a^3/(3R*) - 2E* c a^(3/2), c = sqrt(2 pi Gamma/E*)
//                 (jkr_normal.cpp); pull-off 1.5 pi Gamma R*, break at -delta_C; Gamma = 0 is Hertz.
//   DmtLaw        DMT (Derjaguin, Muller & Toporov 1975): F_ne = (4/3) E* sqrt(R*) delta^(3/2) - 2 pi Gamma R*
//                 while touching (delta >= 0); pull-off 2 pi Gamma R* at delta = 0.
//   HertzLaw      Hertz (1882) with the Mindlin spring: F_ne = (4/3) E* sqrt(R*) delta^(3/2).
//   LinearLaw     linear spring-dashpot (Cundall & Strack 1979): F_ne = k_n delta, F_nd = c_n v_n,
//                 k_t = 2/7 k_n; restitution e exactly (make_contact_scale).
// The Hertz-type laws share the EDEM/LIGGGHTS dashpots c = damp sqrt(a) and k_t = 8 G* a, a the
// contact radius (sqrt(R* delta) for Hertz and DMT).
// AnyLaw dispatches on the pair's kind; the engine compiles its pair loop for the one law of a
// world and uses AnyLaw only where laws mix.
#pragma once

#include "dem_micro/contact/contact_law.hpp"

#include <algorithm>
#include <cmath>
#include <type_traits>

namespace admix::dem {

// The tangential coefficients of an active contact (T: double, or one lane per pair).
template <class T>
struct TangentialOf {
  T k_t;  // N/m
  T c_t;  // N s/m (<= 0): F_td = c_t v_t
};
using Tangential = TangentialOf<double>;

// A constant in every lane of T (the identity for double).
template <class T>
[[gnu::always_inline]] inline T splat(double c) {
  if constexpr (std::is_same_v<T, double>) {
    return c;
  } else {
    T v{};
    for (std::size_t l = 0; l < sizeof(T) / sizeof(double); ++l) v[l] = c;
    return v;
  }
}

namespace detail {

// Closed-form (Ferrari) stable root s = sqrt(a) of s^4 - c R* s - R* delta = 0, polished;
// jkr_normal.cpp. For -delta_C < delta, Gamma > 0.
double jkr_stable_root_closed(const JkrScale& js, double delta);

// The stable root from a warm start s_guess = sqrt(a) of the last step (<= 0: none).
// Halley's iteration on the convex quartic f(s) = s^4 - cR s - R delta (f' = 4 s^3 - cR,
// f'' = 12 s^2): one division per step, cubic convergence. A step of relative size <= 1e-5
// leaves an error of order (1e-5)^3 away from the fold, which is where it stops; from the last
// step's root most contacts stop after the first step (1.28 steps per call on the 480-fine
// impact). Beyond the fold (f' <= 0), or no convergence in a few steps: the closed form, so the
// work per call is bounded. (Near the fold the error constant grows like (f''/f')^2: at
// a = 1.01 a_min a last step of 1e-5 still leaves ~1e-11, inside the curve tests' 1e-10.)
[[gnu::always_inline]] inline double jkr_stable_root(const JkrScale& js, double delta, double s_guess) {
  constexpr int kMaxSteps = 6;
  constexpr double kTol = 1e-5;
  const double cR = js.c_jkr * js.R_star;
  const double Rdelta = js.R_star * delta;
  if (s_guess > 0.0) {
    double s = s_guess;
    for (int it = 0; it < kMaxSteps; ++it) {
      const double s2 = s * s;
      const double fp = 4.0 * s2 * s - cR;
      if (!(fp > 0.0)) break;  // at or beyond the fold
      const double f = s2 * s2 - cR * s - Rdelta;
      const double fp2 = fp * fp;
      const double ffpp = 12.0 * f * s2;  // f f''
      // Halley where |f f''| <= f'^2 (its denominator 2 f'^2 - f f'' >= f'^2 > 0, and the step
      // is near its cubic regime); otherwise (far off, or near the fold, where Halley's step
      // shrinks with f' although the root is far) a Newton step, which on the convex f moves
      // towards the stable root, and no convergence test.
      const bool halley = std::abs(ffpp) <= fp2;
      const double step = halley ? 2.0 * f * fp / (2.0 * fp2 - ffpp) : f / fp;
      s -= step;
      if (halley && std::abs(step) <= kTol * s) return std::max(s, js.s_min);
    }
  }
  return jkr_stable_root_closed(js, delta);
}

// Contact radius, its square root and the elastic force at overlap delta (delta > -delta_C
// unless Gamma = 0).
[[gnu::always_inline]] inline JkrPoint jkr_point_warm(const PairMaterial& pm, const JkrScale& js, double delta,
                                                      double s_guess) {
  JkrPoint p;
  if (pm.gamma <= 0.0) {
    // Hertz: a = sqrt(R* delta), F = (4/3) E* sqrt(R*) delta^(3/2) = (4/3) E* a delta.
    if (delta > 0.0) {
      p.a = std::sqrt(js.R_star * delta);
      p.sqrt_a = std::sqrt(p.a);
      p.F_ne = (4.0 / 3.0) * pm.E_star * p.a * delta;
    }
    return p;
  }
  const double s = delta <= -js.delta_C ? js.s_min : jkr_stable_root(js, delta, s_guess);
  const double s3 = s * s * s;
  p.a = s * s;
  p.sqrt_a = s;
  // F_ne = 4 E* a^3 / (3 R*) - 2 E* c a^(3/2)
  p.F_ne = s3 * (js.f_cubic * s3 - js.f_adhesive);
  return p;
}

// Hertz contact radius and force, (4/3) E* a delta with a = sqrt(R* delta); writes a, sqrt(a).
[[gnu::always_inline]] inline double hertz_normal(double R_star, double E_star, double delta, ContactHistory& h) {
  h.a = 0.0;
  h.s = 0.0;
  if (!(delta > 0.0)) return 0.0;
  h.a = std::sqrt(R_star * delta);
  h.s = std::sqrt(h.a);
  return (4.0 / 3.0) * E_star * h.a * delta;
}
inline double hertz_energy(double R_star, double E_star, double delta) {
  return delta > 0.0 ? (8.0 / 15.0) * E_star * std::sqrt(R_star) * delta * delta * std::sqrt(delta) : 0.0;
}
// EDEM/LIGGGHTS dashpots and the Mindlin spring of the Hertz-type laws.
template <class T>
[[gnu::always_inline]] inline T hertz_type_normal_dashpot(const ContactScale& cs, T s) {
  return cs.damp_n * s;
}
template <class T>
[[gnu::always_inline]] inline TangentialOf<T> hertz_type_tangential(const PairMaterial& pm, const ContactScale& cs,
                                                                    T a, T s) {
  return TangentialOf<T>{.k_t = 8.0 * pm.G_star * a, .c_t = cs.damp_t * s};
}

}  // namespace detail

// The dashpots and the tangential spring that JKR, Hertz-Mindlin and DMT share (the laws differ
// in the normal elastic force only); a law with parameters P inherits them.
template <class P>
struct HertzTypeDissipation {
  template <class T>
  [[gnu::always_inline]] static T normal_dashpot(const P&, const ContactScale& cs, T, T s) {
    return detail::hertz_type_normal_dashpot(cs, s);
  }
  template <class T>
  [[gnu::always_inline]] static TangentialOf<T> tangential(const P&, const PairMaterial& pm, const ContactScale& cs,
                                                           T a, T s) {
    return detail::hertz_type_tangential(pm, cs, a, s);
  }
};

struct JkrLaw : HertzTypeDissipation<JkrScale> {
  using Params = JkrScale;
  [[gnu::always_inline]] static const Params& params(const LawParams& lp) { return lp.jkr; }
  [[gnu::always_inline]] static double normal(const Params& P, const PairMaterial& pm, double delta,
                                              ContactHistory& h) {
    const JkrPoint jp = detail::jkr_point_warm(pm, P, delta, h.s);
    h.a = jp.a;
    h.s = jp.sqrt_a;
    return jp.F_ne;
  }
  static double energy(const Params& P, const PairMaterial& pm, double delta) { return jkr_energy(pm, P, delta); }
};

struct HertzLaw : HertzTypeDissipation<HertzParams> {
  using Params = HertzParams;
  [[gnu::always_inline]] static const Params& params(const LawParams& lp) { return lp.hertz; }
  [[gnu::always_inline]] static double normal(const Params& P, const PairMaterial&, double delta, ContactHistory& h) {
    return detail::hertz_normal(P.R_star, P.E_star, delta, h);
  }
  static double energy(const Params& P, const PairMaterial&, double delta) {
    return detail::hertz_energy(P.R_star, P.E_star, delta);
  }
};

struct DmtLaw : HertzTypeDissipation<DmtParams> {
  using Params = DmtParams;
  [[gnu::always_inline]] static const Params& params(const LawParams& lp) { return lp.dmt; }
  [[gnu::always_inline]] static double normal(const Params& P, const PairMaterial&, double delta, ContactHistory& h) {
    return detail::hertz_normal(P.R_star, P.E_star, delta, h) - P.F_po;
  }
  // Zero at the break (delta = 0): U = U_Hertz - F_po delta.
  static double energy(const Params& P, const PairMaterial&, double delta) {
    return delta > 0.0 ? detail::hertz_energy(P.R_star, P.E_star, delta) - P.F_po * delta : 0.0;
  }
};

struct LinearLaw {
  using Params = LinearParams;
  [[gnu::always_inline]] static const Params& params(const LawParams& lp) { return lp.linear; }
  // No contact radius: a = 0 is reported.
  [[gnu::always_inline]] static double normal(const Params& P, const PairMaterial&, double delta, ContactHistory& h) {
    h.a = 0.0;
    h.s = 0.0;
    return P.k_n * delta;
  }
  template <class T>
  [[gnu::always_inline]] static T normal_dashpot(const Params& P, const ContactScale&, T, T) {
    return splat<T>(P.c_n);
  }
  template <class T>
  [[gnu::always_inline]] static TangentialOf<T> tangential(const Params& P, const PairMaterial&, const ContactScale&,
                                                           T, T) {
    return TangentialOf<T>{.k_t = splat<T>(P.k_t), .c_t = splat<T>(P.c_t)};
  }
  static double energy(const Params& P, const PairMaterial&, double delta) {
    return delta > 0.0 ? 0.5 * P.k_n * delta * delta : 0.0;
  }
};

// Calls f(Law{}) for the law of kind k.
template <class F>
[[gnu::always_inline]] inline decltype(auto) with_law(ContactLawKind k, F&& f) {
  switch (k) {
    case ContactLawKind::Dmt: return f(DmtLaw{});
    case ContactLawKind::HertzMindlin: return f(HertzLaw{});
    case ContactLawKind::LinearSpringDashpot: return f(LinearLaw{});
    case ContactLawKind::Jkr: break;
  }
  return f(JkrLaw{});
}

// Any law, chosen per pair by the kind in its parameters (worlds where laws mix).
struct AnyLaw {
  using Params = LawParams;
  [[gnu::always_inline]] static const Params& params(const LawParams& lp) { return lp; }
  [[gnu::always_inline]] static double normal(const Params& P, const PairMaterial& pm, double delta,
                                              ContactHistory& h) {
    return with_law(P.kind, [&](auto law) { return decltype(law)::normal(decltype(law)::params(P), pm, delta, h); });
  }
  template <class T>
  [[gnu::always_inline]] static T normal_dashpot(const Params& P, const ContactScale& cs, T a, T s) {
    return with_law(P.kind,
                    [&](auto law) { return decltype(law)::normal_dashpot(decltype(law)::params(P), cs, a, s); });
  }
  template <class T>
  [[gnu::always_inline]] static TangentialOf<T> tangential(const Params& P, const PairMaterial& pm,
                                                           const ContactScale& cs, T a, T s) {
    return with_law(P.kind,
                    [&](auto law) { return decltype(law)::tangential(decltype(law)::params(P), pm, cs, a, s); });
  }
  static double energy(const Params& P, const PairMaterial& pm, double delta) {
    return with_law(P.kind, [&](auto law) { return decltype(law)::energy(decltype(law)::params(P), pm, delta); });
  }
};

}  // namespace admix::dem

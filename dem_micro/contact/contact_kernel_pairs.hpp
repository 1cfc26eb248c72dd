// SPDX-License-Identifier: MIT
// Both stages of the contact kernel (contact_normal and contact_finish, contact_kernel.hpp) for
// several pairs at once, one pair per lane of a vector of doubles (GCC/Clang vector extension):
// two lanes (Lanes2, one SSE2 register on x86-64) or four (Lanes4, one AVX register; used only
// in code compiled for AVX2, where its square root and lane mask are single instructions). Every
// lane performs the operations of the one-pair kernel in the same order (IEEE arithmetic is exact
// per lane, and nothing is reassociated or fused), so each pair gets the bits it would get alone,
// whatever the width; branches of the one-pair kernel become per-lane selects, and the rarely
// taken branches (the tangential rotation's exact form, the closed-form JKR root) fall back to the
// one-pair code for their lane. Per pair, 1/width of the arithmetic instructions of one-pair
// evaluations, and fewer register spills.
#pragma once

#include "dem_micro/contact/contact_kernel.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <type_traits>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace admix::dem {

using Lanes2 = double __attribute__((vector_size(16)));
using Lanes4 = double __attribute__((vector_size(32)));
// The number of lanes of V, and its mask type (per lane all ones, true, or zero).
template <class V>
inline constexpr int kWidth = static_cast<int>(sizeof(V) / sizeof(double));
template <class V>
using MaskOf = decltype(V{} < V{});
using Mask2 = MaskOf<Lanes2>;
using Mask4 = MaskOf<Lanes4>;

namespace lanes {

[[gnu::always_inline]] inline Lanes2 sqrt(Lanes2 a) {
#if defined(__SSE2__)
  return reinterpret_cast<Lanes2>(_mm_sqrt_pd(reinterpret_cast<__m128d>(a)));
#else
  return Lanes2{std::sqrt(a[0]), std::sqrt(a[1])};
#endif
}
// Four lanes as two halves of two: SSE2 operations, which inside the AVX2 loop are its 128-bit
// forms (the four-lane AVX intrinsics carry a target of their own, which the generic code that
// calls these cannot inline).
[[gnu::always_inline]] inline Lanes2 low(Lanes4 a) { return __builtin_shufflevector(a, a, 0, 1); }
[[gnu::always_inline]] inline Lanes2 high(Lanes4 a) { return __builtin_shufflevector(a, a, 2, 3); }
[[gnu::always_inline]] inline Lanes4 sqrt(Lanes4 a) {
  return __builtin_shufflevector(sqrt(low(a)), sqrt(high(a)), 0, 1, 2, 3);
}
[[gnu::always_inline]] inline bool any(Mask4 m) {
  const Mask2 h = __builtin_shufflevector(m, m, 0, 1) | __builtin_shufflevector(m, m, 2, 3);
  return (h[0] | h[1]) != 0;
}
[[gnu::always_inline]] inline bool all(Mask4 m) {
  const Mask2 h = __builtin_shufflevector(m, m, 0, 1) & __builtin_shufflevector(m, m, 2, 3);
  return (h[0] & h[1]) != 0;
}
// |a|: the sign bit cleared, as std::abs.
template <class V>
[[gnu::always_inline]] inline V abs(V a) {
  return reinterpret_cast<V>(reinterpret_cast<MaskOf<V>>(a) & ~(std::int64_t{1} << 63));
}
[[gnu::always_inline]] inline bool any(Mask2 m) { return (m[0] | m[1]) != 0; }
[[gnu::always_inline]] inline bool all(Mask2 m) { return (m[0] & m[1]) != 0; }
// The lanes of V from one double per lane.
template <class V, class F>
[[gnu::always_inline]] inline V from(F&& f) {
  if constexpr (kWidth<V> == 2) {
    return V{f(0), f(1)};
  } else {
    return V{f(0), f(1), f(2), f(3)};
  }
}
// A mask from one bool per lane.
template <class V>
[[gnu::always_inline]] inline MaskOf<V> mask(const bool* b) {
  MaskOf<V> m{};
  for (int l = 0; l < kWidth<V>; ++l) m[l] = b[l] ? -1 : 0;
  return m;
}

}  // namespace lanes

// Three components, one pair per lane.
template <class V>
struct Real3s {
  V x;
  V y;
  V z;
};

// The 3-vectors p[l] (three consecutive doubles each) in lanes: (x, y) of each in one load, then
// shuffles, z in scalars (two lanes: six instructions for six doubles).
template <class V>
[[gnu::always_inline]] inline Real3s<V> gather3(const double* const* p) {
  Lanes2 a[kWidth<V>];
  for (int l = 0; l < kWidth<V>; ++l) std::memcpy(&a[l], p[l], sizeof a[l]);
  if constexpr (kWidth<V> == 2) {
    return {__builtin_shufflevector(a[0], a[1], 0, 2), __builtin_shufflevector(a[0], a[1], 1, 3),
            Lanes2{p[0][2], p[1][2]}};
  } else {
    // (x0 y0 x2 y2) and (x1 y1 x3 y3), then x and y unpacked from them.
    const Lanes4 e = __builtin_shufflevector(a[0], a[2], 0, 1, 2, 3);
    const Lanes4 o = __builtin_shufflevector(a[1], a[3], 0, 1, 2, 3);
    return {__builtin_shufflevector(e, o, 0, 4, 2, 6), __builtin_shufflevector(e, o, 1, 5, 3, 7),
            Lanes4{p[0][2], p[1][2], p[2][2], p[3][2]}};
  }
}
// The 3-vectors v[idx[l]] in lanes.
template <class V, class Vec>
[[gnu::always_inline]] inline Real3s<V> gather3(const Vec* v, const std::size_t* idx) {
  const double* p[kWidth<V>];
  for (int l = 0; l < kWidth<V>; ++l) p[l] = v[idx[l]].data();
  return gather3<V>(p);
}
// The reverse: lane l to out[l], as stores of doubles (a memcpy would be a store that may alias
// anything, after which the compiler reloads every pointer it holds).
template <class V>
[[gnu::always_inline]] inline void scatter3(const Real3s<V>& v, double* const* out) {
  for (int l = 0; l < kWidth<V>; ++l) {
    out[l][0] = v.x[l];
    out[l][1] = v.y[l];
    out[l][2] = v.z[l];
  }
}
template <class V>
[[gnu::always_inline]] inline Real3 lane(const Real3s<V>& a, int l) {
  return {a.x[l], a.y[l], a.z[l]};
}
template <class V>
[[gnu::always_inline]] inline void set_lane(Real3s<V>& a, int l, const Real3& b) {
  a.x[l] = b.x;
  a.y[l] = b.y;
  a.z[l] = b.z;
}
template <class V>
[[gnu::always_inline]] inline Real3s<V> operator+(const Real3s<V>& a, const Real3s<V>& b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <class V>
[[gnu::always_inline]] inline Real3s<V> operator-(const Real3s<V>& a, const Real3s<V>& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <class V>
[[gnu::always_inline]] inline Real3s<V> operator-(const Real3s<V>& a) {
  return {-a.x, -a.y, -a.z};
}
template <class V>
[[gnu::always_inline]] inline Real3s<V> operator*(V s, const Real3s<V>& a) {
  return {s * a.x, s * a.y, s * a.z};
}
template <class V>
[[gnu::always_inline]] inline Real3s<V> operator*(double s, const Real3s<V>& a) {
  return {s * a.x, s * a.y, s * a.z};
}
template <class V>
[[gnu::always_inline]] inline V dot(const Real3s<V>& a, const Real3s<V>& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <class V>
[[gnu::always_inline]] inline Real3s<V> cross(const Real3s<V>& a, const Real3s<V>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <class V>
[[gnu::always_inline]] inline Real3s<V> select(MaskOf<V> m, const Real3s<V>& a, const Real3s<V>& b) {
  return {m ? a.x : b.x, m ? a.y : b.y, m ? a.z : b.z};
}

// PairMotion, one pair per lane.
template <class V>
struct PairMotions {
  Real3s<V> dv;
  Real3s<V> wsum;
  Real3s<V> w_rel;
};

// contact_finish's results, one pair per lane, with the new tangential displacement of each (to
// be stored in its history).
template <class V>
struct PairForcesLanes {
  Real3s<V> force_on_i;
  Real3s<V> rolling_torque_on_i;
  Real3s<V> xi;
};

namespace detail {

// rotate_into_tangent_plane per lane: the series branch in lanes, any other branch (a new contact,
// xi = 0; a normal turned by more than ~0.2 degrees in a step; NaN) with the one-pair code.
template <class V>
[[gnu::always_inline]] inline Real3s<V> rotate_into_tangent_plane(const Real3s<V>& xi, const Real3s<V>& n) {
  const V len2 = dot(xi, xi);
  const V c = dot(n, xi);
  const Real3s<V> p = xi - c * n;
  const V x = c * c / len2;
  const MaskOf<V> series = (len2 != 0.0) & (x < 1e-5);
  Real3s<V> out = (1.0 + x * (0.5 + 0.375 * x)) * p;
  if (!lanes::all(series)) [[unlikely]] {
    for (int l = 0; l < kWidth<V>; ++l) {
      if (!series[l]) set_lane(out, l, rotate_into_tangent_plane(lane(xi, l), lane(n, l)));
    }
  }
  return out;
}

// jkr_stable_root per lane for the lanes in `pending`: Halley's iteration from each lane's warm start
// with a lane leaving the loop where the one-pair loop returns (converged) or breaks (the fold);
// those, a lane without a warm start and one not converged in kMaxSteps take the closed form.
template <class V>
[[gnu::always_inline]] inline V jkr_stable_root(const JkrScale& js, V delta, V s_guess, MaskOf<V> pending) {
  constexpr int kMaxSteps = 6;
  constexpr double kTol = 1e-5;
  const double cR = js.c_jkr * js.R_star;
  const V Rdelta = js.R_star * delta;
  V s = s_guess;
  MaskOf<V> run = pending & (s_guess > 0.0);
  MaskOf<V> converged = run & ~run;
  for (int it = 0; it < kMaxSteps && lanes::any(run); ++it) {
    const V s2 = s * s;
    const V fp = 4.0 * s2 * s - cR;
    run &= fp > 0.0;
    const V f = s2 * s2 - cR * s - Rdelta;
    const V fp2 = fp * fp;
    const V ffpp = 12.0 * f * s2;
    const MaskOf<V> halley = lanes::abs(ffpp) <= fp2;
    // One division for both steps: the quotient of the selected operands is the selected quotient.
    const V step = (halley ? 2.0 * f * fp : f) / (halley ? 2.0 * fp2 - ffpp : fp);
    s = run ? s - step : s;
    const MaskOf<V> done = run & halley & (lanes::abs(step) <= kTol * s);
    converged |= done;
    run &= ~done;
  }
  const V s_min = js.s_min - V{};
  V out = s < s_min ? s_min : s;  // std::max(s, s_min)
  const MaskOf<V> closed = pending & ~converged;
  if (lanes::any(closed)) [[unlikely]] {
    for (int l = 0; l < kWidth<V>; ++l) {
      if (closed[l]) out[l] = jkr_stable_root_closed(js, delta[l]);
    }
  }
  return out;
}

}  // namespace detail

// Law::normal for attached contacts of one pair model at overlaps delta, one per lane, histories
// h[l]: the elastic force per lane; writes a and sqrt(a) to each history. JKR's warm-started solve
// runs in lanes (Hertz, Gamma = 0, per lane); the other laws, whose normal force has no iteration,
// per lane.
template <class Law, class V>
[[gnu::always_inline]] inline V normal_lanes(const typename Law::Params& P, const PairMaterial& pm, V delta,
                                             ContactHistory* const* h) {
  if constexpr (std::is_same_v<Law, JkrLaw>) {
    if (pm.gamma > 0.0) {
      // jkr_point_warm per lane.
      const MaskOf<V> beyond = delta <= -P.delta_C;
      const V root = detail::jkr_stable_root(P, delta, lanes::from<V>([&](int l) { return h[l]->s; }), ~beyond);
      const V s = beyond ? P.s_min - V{} : root;
      const V s3 = s * s * s;
      const V a = s * s;
      for (int l = 0; l < kWidth<V>; ++l) {
        h[l]->a = a[l];
        h[l]->s = s[l];
      }
      return s3 * (P.f_cubic * s3 - P.f_adhesive);
    }
  }
  return lanes::from<V>([&](int l) { return Law::normal(P, pm, delta[l], *h[l]); });
}

// contact_normal<Law> for pairs of one pair model at overlaps delta, one per lane, histories h[l]:
// the touch state of each (hysteresis, ended contacts' histories cleared), and F_ne of each active
// lane (inactive lanes: unspecified). Returns the active lanes.
template <class Law, class V>
[[gnu::always_inline]] inline MaskOf<V> contact_normal_lanes(const PairMaterial& pm, const ContactScale& cs, V delta,
                                                             ContactHistory* const* h, V& F_ne) {
  bool act[kWidth<V>];
  bool all = true;
  for (int l = 0; l < kWidth<V>; ++l) {
    act[l] = contact_touch(cs, delta[l], *h[l]);
    all = all && act[l];
  }
  const typename Law::Params& P = Law::params(cs.law);
  if (all) {
    F_ne = normal_lanes<Law>(P, pm, delta, h);
  } else {
    for (int l = 0; l < kWidth<V>; ++l) {
      if (act[l]) F_ne[l] = Law::normal(P, pm, delta[l], *h[l]);
    }
  }
  return lanes::mask<V>(act);
}

// contact_finish<Law> for active contacts of one pair model (pm, cs), one per lane: normal n,
// elastic force F_ne, contact radius a (s = sqrt(a)) and tangential displacement xi of the last
// step per lane.
template <class Law, class V>
[[gnu::always_inline]] inline PairForcesLanes<V> contact_finish_lanes(const PairMaterial& pm, const ContactScale& cs,
                                                                      const Real3s<V>& n, V F_ne, V a, V s,
                                                                      const Real3s<V>& xi_old,
                                                                      const PairMotions<V>& kin,
                                                                      const PairMotions<V>& damp, double dt) {
  PairForcesLanes<V> r;  // each member assigned below (a zeroing of the whole was a rep stos per call)
  const typename Law::Params& P = Law::params(cs.law);
  const V v_n = dot(damp.dv, n);
  const V F_nd = Law::normal_dashpot(P, cs, a, s) * v_n;
  Real3s<V> force_on_j = (F_ne + F_nd) * n;
  const V adhesive_load = lanes::abs(F_ne + 2.0 * cs.pull_off);

  if (pm.mu_s > 0.0) {
    const Real3s<V> vk = kin.dv - cross(kin.wsum, n);
    const Real3s<V> vt_kin = vk - dot(vk, n) * n;
    Real3s<V> xi = detail::rotate_into_tangent_plane(xi_old, n) + dt * vt_kin;
    const TangentialOf<V> tg = Law::tangential(P, pm, cs, a, s);
    const V k_t = tg.k_t;
    const Real3s<V> vd = damp.dv - cross(damp.wsum, n);
    const Real3s<V> F_td = tg.c_t * (vd - dot(vd, n) * n);
    Real3s<V> F_t = F_td - k_t * xi;
    const V limit = pm.mu_s * adhesive_load;
    const V F_t2 = dot(F_t, F_t);
    const MaskOf<V> sliding = F_t2 > limit * limit;
    if (lanes::any(sliding)) {
      const Real3s<V> F_slide = (limit / lanes::sqrt(F_t2)) * F_t;
      const Real3s<V> xi_slide = select(k_t > 0.0, (1.0 / k_t) * (F_td - F_slide), Real3s<V>{});
      F_t = select(sliding, F_slide, F_t);
      xi = select(sliding, xi_slide, xi);
    }
    r.xi = xi;
    force_on_j = force_on_j + F_t;
  } else {
    r.xi = Real3s<V>{};
  }
  r.force_on_i = -force_on_j;
  r.rolling_torque_on_i = Real3s<V>{};

  if (pm.mu_r > 0.0) {
    const V M = pm.mu_r * cs.R_star * adhesive_load;
    const V w2 = dot(damp.w_rel, damp.w_rel);
    const V w_min = M * dt * cs.inv_roll_inertia;
    const MaskOf<V> rolling = (w2 > w_min * w_min) & (w2 > 0.0);
    if (lanes::any(rolling)) {
      r.rolling_torque_on_i = select(rolling, -(M * (1.0 / lanes::sqrt(w2))) * damp.w_rel, Real3s<V>{});
    }
  }
  return r;
}

}  // namespace admix::dem

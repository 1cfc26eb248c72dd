// SPDX-License-Identifier: MIT
// Both stages of the contact kernel (contact_normal and contact_finish, contact_kernel.hpp) for
// two pairs at once, one pair per lane of a two-double vector (GCC/Clang vector extension: one
// SSE2 register on x86-64). Every lane performs the operations of the one-pair kernel in the same
// order (IEEE arithmetic is exact per lane, and nothing is reassociated), so each pair gets the
// bits it would get alone; branches of the one-pair kernel become per-lane selects, and the rarely
// taken branches (the tangential rotation's exact form, the closed-form JKR root) fall back to the
// one-pair code for their lane. Half the arithmetic instructions of two one-pair evaluations, and
// half the register spills.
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
using Mask2 = decltype(Lanes2{} < Lanes2{});  // per lane all ones (true) or zero

namespace lanes {

[[gnu::always_inline]] inline Lanes2 sqrt(Lanes2 a) {
#if defined(__SSE2__)
  return reinterpret_cast<Lanes2>(_mm_sqrt_pd(reinterpret_cast<__m128d>(a)));
#else
  return Lanes2{std::sqrt(a[0]), std::sqrt(a[1])};
#endif
}
// |a|: the sign bit cleared, as std::abs.
[[gnu::always_inline]] inline Lanes2 abs(Lanes2 a) {
  using U2 = std::uint64_t __attribute__((vector_size(16)));
  return reinterpret_cast<Lanes2>(reinterpret_cast<U2>(a) & ~(std::uint64_t{1} << 63));
}
[[gnu::always_inline]] inline bool any(Mask2 m) { return (m[0] | m[1]) != 0; }
[[gnu::always_inline]] inline bool all(Mask2 m) { return (m[0] & m[1]) != 0; }

}  // namespace lanes

// Three components, two pairs.
struct Real3x2 {
  Lanes2 x;
  Lanes2 y;
  Lanes2 z;
};
// From two 3-vectors of three consecutive doubles (x, y) of each in one load, then two shuffles,
// z in halves: six instructions for six doubles.
[[gnu::always_inline]] inline Real3x2 real3x2(const double* a, const double* b) {
  Lanes2 pa;
  Lanes2 pb;
  std::memcpy(&pa, a, sizeof pa);
  std::memcpy(&pb, b, sizeof pb);
  return {__builtin_shufflevector(pa, pb, 0, 2), __builtin_shufflevector(pa, pb, 1, 3), Lanes2{a[2], b[2]}};
}
[[gnu::always_inline]] inline Real3x2 real3x2(const Vec3& a, const Vec3& b) { return real3x2(a.data(), b.data()); }
// The reverse: lane 0 to a, lane 1 to b, as stores of doubles (a memcpy would be a store that may
// alias anything, after which the compiler reloads every pointer it holds).
[[gnu::always_inline]] inline void store_lanes(const Real3x2& v, double* a, double* b) {
  a[0] = v.x[0];
  a[1] = v.y[0];
  a[2] = v.z[0];
  b[0] = v.x[1];
  b[1] = v.y[1];
  b[2] = v.z[1];
}
[[gnu::always_inline]] inline void store_lanes(const Real3x2& v, Vec3& a, Vec3& b) { store_lanes(v, a.data(), b.data()); }
[[gnu::always_inline]] inline void store_lanes(const Real3x2& v, Real3& a, Real3& b) { store_lanes(v, &a.x, &b.x); }
[[gnu::always_inline]] inline Real3 lane(const Real3x2& a, int l) { return {a.x[l], a.y[l], a.z[l]}; }
[[gnu::always_inline]] inline void set_lane(Real3x2& a, int l, const Real3& b) {
  a.x[l] = b.x;
  a.y[l] = b.y;
  a.z[l] = b.z;
}
[[gnu::always_inline]] inline Real3x2 operator+(const Real3x2& a, const Real3x2& b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
[[gnu::always_inline]] inline Real3x2 operator-(const Real3x2& a, const Real3x2& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
[[gnu::always_inline]] inline Real3x2 operator-(const Real3x2& a) { return {-a.x, -a.y, -a.z}; }
[[gnu::always_inline]] inline Real3x2 operator*(Lanes2 s, const Real3x2& a) { return {s * a.x, s * a.y, s * a.z}; }
[[gnu::always_inline]] inline Real3x2 operator*(double s, const Real3x2& a) { return {s * a.x, s * a.y, s * a.z}; }
[[gnu::always_inline]] inline Lanes2 dot(const Real3x2& a, const Real3x2& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
[[gnu::always_inline]] inline Real3x2 cross(const Real3x2& a, const Real3x2& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
[[gnu::always_inline]] inline Real3x2 select(Mask2 m, const Real3x2& a, const Real3x2& b) {
  return {m ? a.x : b.x, m ? a.y : b.y, m ? a.z : b.z};
}

// PairMotion of two pairs.
struct PairMotionx2 {
  Real3x2 dv;
  Real3x2 wsum;
  Real3x2 w_rel;
};

// contact_finish's results for two pairs, with the new tangential displacement of each (to be
// stored in its history).
struct PairForcesx2 {
  Real3x2 force_on_i;
  Real3x2 rolling_torque_on_i;
  Real3x2 xi;
};

namespace detail {

// rotate_into_tangent_plane per lane: the series branch in lanes, any other branch (a new contact,
// xi = 0; a normal turned by more than ~0.2 degrees in a step; NaN) with the one-pair code.
[[gnu::always_inline]] inline Real3x2 rotate_into_tangent_plane(const Real3x2& xi, const Real3x2& n) {
  const Lanes2 len2 = dot(xi, xi);
  const Lanes2 c = dot(n, xi);
  const Real3x2 p = xi - c * n;
  const Lanes2 x = c * c / len2;
  const Mask2 series = (len2 != 0.0) & (x < 1e-5);
  Real3x2 out = (1.0 + x * (0.5 + 0.375 * x)) * p;
  if (!lanes::all(series)) [[unlikely]] {
    for (int l = 0; l < 2; ++l) {
      if (!series[l]) set_lane(out, l, rotate_into_tangent_plane(lane(xi, l), lane(n, l)));
    }
  }
  return out;
}

// jkr_stable_root per lane for the lanes in `pending`: Halley's iteration from each lane's warm start
// with a lane leaving the loop where the one-pair loop returns (converged) or breaks (the fold);
// those, a lane without a warm start and one not converged in kMaxSteps take the closed form.
[[gnu::always_inline]] inline Lanes2 jkr_stable_root(const JkrScale& js, Lanes2 delta, Lanes2 s_guess, Mask2 pending) {
  constexpr int kMaxSteps = 6;
  constexpr double kTol = 1e-5;
  const double cR = js.c_jkr * js.R_star;
  const Lanes2 Rdelta = js.R_star * delta;
  Lanes2 s = s_guess;
  Mask2 run = pending & (s_guess > 0.0);
  Mask2 converged = run & ~run;
  for (int it = 0; it < kMaxSteps && lanes::any(run); ++it) {
    const Lanes2 s2 = s * s;
    const Lanes2 fp = 4.0 * s2 * s - cR;
    run &= fp > 0.0;
    const Lanes2 f = s2 * s2 - cR * s - Rdelta;
    const Lanes2 fp2 = fp * fp;
    const Lanes2 ffpp = 12.0 * f * s2;
    const Mask2 halley = lanes::abs(ffpp) <= fp2;
    // One division for both steps: the quotient of the selected operands is the selected quotient.
    const Lanes2 step = (halley ? 2.0 * f * fp : f) / (halley ? 2.0 * fp2 - ffpp : fp);
    s = run ? s - step : s;
    const Mask2 done = run & halley & (lanes::abs(step) <= kTol * s);
    converged |= done;
    run &= ~done;
  }
  const Lanes2 s_min{js.s_min, js.s_min};
  Lanes2 out = s < s_min ? s_min : s;  // std::max(s, s_min)
  const Mask2 closed = pending & ~converged;
  if (lanes::any(closed)) [[unlikely]] {
    for (int l = 0; l < 2; ++l) {
      if (closed[l]) out[l] = jkr_stable_root_closed(js, delta[l]);
    }
  }
  return out;
}

}  // namespace detail

// Law::normal for two attached contacts of one pair model at overlaps delta: the elastic force per
// lane; writes a and sqrt(a) to each history. JKR's warm-started solve runs in lanes (Hertz,
// Gamma = 0, per lane); the other laws, whose normal force has no iteration, per lane.
template <class Law>
[[gnu::always_inline]] inline Lanes2 normal_x2(const typename Law::Params& P, const PairMaterial& pm, Lanes2 delta,
                                               ContactHistory& h0, ContactHistory& h1) {
  if constexpr (std::is_same_v<Law, JkrLaw>) {
    if (pm.gamma > 0.0) {
      // jkr_point_warm per lane.
      const Mask2 beyond = delta <= -P.delta_C;
      const Lanes2 root = detail::jkr_stable_root(P, delta, Lanes2{h0.s, h1.s}, ~beyond);
      const Lanes2 s = beyond ? Lanes2{P.s_min, P.s_min} : root;
      const Lanes2 s3 = s * s * s;
      const Lanes2 a = s * s;
      h0.a = a[0];
      h1.a = a[1];
      h0.s = s[0];
      h1.s = s[1];
      return s3 * (P.f_cubic * s3 - P.f_adhesive);
    }
  }
  return Lanes2{Law::normal(P, pm, delta[0], h0), Law::normal(P, pm, delta[1], h1)};
}

// contact_normal<Law> for two pairs of one pair model at overlaps delta: the touch state of each
// (hysteresis, ended contacts' histories cleared), and F_ne of each active lane (inactive lanes:
// unspecified). Returns the active lanes.
template <class Law>
[[gnu::always_inline]] inline Mask2 contact_normal_x2(const PairMaterial& pm, const ContactScale& cs, Lanes2 delta,
                                                      ContactHistory& h0, ContactHistory& h1, Lanes2& F_ne) {
  const bool a0 = contact_touch(cs, delta[0], h0);
  const bool a1 = contact_touch(cs, delta[1], h1);
  const typename Law::Params& P = Law::params(cs.law);
  if (a0 && a1) {
    F_ne = normal_x2<Law>(P, pm, delta, h0, h1);
  } else if (a0) {
    F_ne[0] = Law::normal(P, pm, delta[0], h0);
  } else if (a1) {
    F_ne[1] = Law::normal(P, pm, delta[1], h1);
  }
  return Mask2{a0 ? -1 : 0, a1 ? -1 : 0};
}

// contact_finish<Law> for two active contacts of one pair model (pm, cs): normal n, elastic force
// F_ne, contact radius a (s = sqrt(a)) and tangential displacement xi of the last step per lane.
template <class Law>
[[gnu::always_inline]] inline PairForcesx2 contact_finish_x2(const PairMaterial& pm, const ContactScale& cs,
                                                             const Real3x2& n, Lanes2 F_ne, Lanes2 a, Lanes2 s,
                                                             const Real3x2& xi_old, const PairMotionx2& kin,
                                                             const PairMotionx2& damp, double dt) {
  PairForcesx2 r;  // each member assigned below (a zeroing of the whole was a rep stos per call)
  const typename Law::Params& P = Law::params(cs.law);
  const Lanes2 v_n = dot(damp.dv, n);
  const Lanes2 F_nd = Law::normal_dashpot(P, cs, a, s) * v_n;
  Real3x2 force_on_j = (F_ne + F_nd) * n;
  const Lanes2 adhesive_load = lanes::abs(F_ne + 2.0 * cs.pull_off);

  if (pm.mu_s > 0.0) {
    const Real3x2 vk = kin.dv - cross(kin.wsum, n);
    const Real3x2 vt_kin = vk - dot(vk, n) * n;
    Real3x2 xi = detail::rotate_into_tangent_plane(xi_old, n) + dt * vt_kin;
    const TangentialOf<Lanes2> tg = Law::tangential(P, pm, cs, a, s);
    const Lanes2 k_t = tg.k_t;
    const Real3x2 vd = damp.dv - cross(damp.wsum, n);
    const Real3x2 F_td = tg.c_t * (vd - dot(vd, n) * n);
    Real3x2 F_t = F_td - k_t * xi;
    const Lanes2 limit = pm.mu_s * adhesive_load;
    const Lanes2 F_t2 = dot(F_t, F_t);
    const Mask2 sliding = F_t2 > limit * limit;
    if (lanes::any(sliding)) {
      const Real3x2 F_slide = (limit / lanes::sqrt(F_t2)) * F_t;
      const Real3x2 xi_slide = select(k_t > 0.0, (1.0 / k_t) * (F_td - F_slide), Real3x2{});
      F_t = select(sliding, F_slide, F_t);
      xi = select(sliding, xi_slide, xi);
    }
    r.xi = xi;
    force_on_j = force_on_j + F_t;
  } else {
    r.xi = Real3x2{};
  }
  r.force_on_i = -force_on_j;
  r.rolling_torque_on_i = Real3x2{};

  if (pm.mu_r > 0.0) {
    const Lanes2 M = pm.mu_r * cs.R_star * adhesive_load;
    const Lanes2 w2 = dot(damp.w_rel, damp.w_rel);
    const Lanes2 w_min = M * dt * cs.inv_roll_inertia;
    const Mask2 rolling = (w2 > w_min * w_min) & (w2 > 0.0);
    if (lanes::any(rolling)) {
      r.rolling_torque_on_i = select(rolling, -(M * (1.0 / lanes::sqrt(w2))) * damp.w_rel, Real3x2{});
    }
  }
  return r;
}

}  // namespace admix::dem

// SPDX-License-Identifier: MIT
// The per-step contact law as an inline kernel (DESIGN.md §3; the law itself is documented in
// contact_law.cpp): the engine's pair and wall loops call it directly, so the law is compiled
// into the loop (no call, no result structs in memory, only the branches a pair needs), and
// evaluate_contact is this kernel with one velocity. The rarely taken closed-form JKR root stays
// out of line (jkr_normal.cpp).
//
// Two velocities: the tangential spring advances by the relative tangential displacement of the
// step, xi += v_t dt, which velocity Verlet's drift makes exactly dt v(t+dt/2) (`kin`); the
// dashpots and the rolling-torque direction are functions of the velocity at the time the force
// acts, v(t+dt), which the engine predicts as v(t+dt/2) + dt/2 F(t)/m (`damp`). Passing the same
// motion twice gives the single-velocity law.
#pragma once

#include "dem_micro/contact/contact_law.hpp"

#include <algorithm>
#include <cmath>

namespace admix::dem {

// Relative motion of a pair at the contact point, in the form the engine has it:
// v_rel = dv - wsum x n, with dv = v_j - v_i (centre velocities, or wall surface velocity minus
// particle velocity) and wsum = l_j w_j + l_i w_i (lever arms l along n); w_rel = w_i - w_j.
struct PairMotion {
  Vec3 dv = Vec3::Zero();
  Vec3 wsum = Vec3::Zero();
  Vec3 w_rel = Vec3::Zero();
};

namespace detail {

// Scalar cross product: for 3-vectors this is shorter than Eigen's SSE shuffles.
[[gnu::always_inline]] inline Vec3 cross3(const Vec3& a, const Vec3& b) {
  return Vec3(a.y() * b.z() - a.z() * b.y(), a.z() * b.x() - a.x() * b.z(), a.x() * b.y() - a.y() * b.x());
}

// Closed-form (Ferrari) stable root s = sqrt(a) of s^4 - c R* s - R* delta = 0, polished;
// jkr_normal.cpp. For -delta_C < delta, Gamma > 0.
double jkr_stable_root_closed(const ContactScale& cs, double delta);

// The stable root from a warm start s_guess = sqrt(a) of the last step (<= 0: none).
// Halley's iteration on the convex quartic f(s) = s^4 - cR s - R delta (f' = 4 s^3 - cR,
// f'' = 12 s^2): one division per step, cubic convergence, so from the last step's root (relative
// change ~1e-3 per step in a slowly loaded contact) the second step already lands at round-off.
// A step of relative size <= 1e-5 leaves an error of order (1e-5)^3 away from the fold, which is
// where it stops. Beyond the fold (f' <= 0), or no
// convergence in a few steps: the closed form, so the work per call is bounded.
// (Near the fold the error constant grows like (f''/f')^2: at a = 1.01 a_min a last step of
// 1e-5 still leaves ~1e-11, inside the curve tests' 1e-10.)
[[gnu::always_inline]] inline double jkr_stable_root(const ContactScale& cs, double delta, double s_guess) {
  constexpr int kMaxSteps = 6;
  constexpr double kTol = 1e-5;
  const double cR = cs.c_jkr * cs.R_star;
  const double Rdelta = cs.R_star * delta;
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
      if (halley && std::abs(step) <= kTol * s) return std::max(s, cs.s_min);
    }
  }
  return jkr_stable_root_closed(cs, delta);
}

// Contact radius, its square root and the elastic force at overlap delta (delta > -delta_C
// unless Gamma = 0).
[[gnu::always_inline]] inline JkrPoint jkr_point_warm(const PairMaterial& pm, const ContactScale& cs, double delta,
                                                      double s_guess) {
  JkrPoint p;
  if (pm.gamma <= 0.0) {
    // Hertz: a = sqrt(R* delta), F = (4/3) E* sqrt(R*) delta^(3/2) = (4/3) E* a delta.
    if (delta > 0.0) {
      p.a = std::sqrt(cs.R_star * delta);
      p.sqrt_a = std::sqrt(p.a);
      p.F_ne = (4.0 / 3.0) * pm.E_star * p.a * delta;
    }
    return p;
  }
  const double s = delta <= -cs.delta_C ? cs.s_min : jkr_stable_root(cs, delta, s_guess);
  const double s3 = s * s * s;
  p.a = s * s;
  p.sqrt_a = s;
  // F_ne = 4 E* a^3 / (3 R*) - 2 E* c a^(3/2)
  p.F_ne = s3 * (cs.f_cubic * s3 - cs.f_adhesive);
  return p;
}

// Keeps |xi| and turns it into the plane normal to n (the contact frame rotates with the pair).
[[gnu::always_inline]] inline Vec3 rotate_into_tangent_plane(const Vec3& xi, const Vec3& n) {
  const double len2 = xi.squaredNorm();
  if (len2 == 0.0) return xi;
  const Vec3 p = xi - n.dot(xi) * n;
  const double p2 = p.squaredNorm();
  if (p2 == 0.0) return Vec3::Zero();  // xi along n: no tangential direction left to keep
  return p * std::sqrt(len2 / p2);
}

}  // namespace detail

// One step of the law for a pair at overlap delta with unit normal n (i -> j). Same contract as
// evaluate_contact (contact_law.hpp), with the spring driven by `kin` and the dashpots and the
// rolling direction by `damp` (see the file comment).
[[gnu::always_inline]] inline ContactResult contact_step(const PairMaterial& pm, const ContactScale& cs, double delta,
                                                         const Vec3& n, const PairMotion& kin, const PairMotion& damp,
                                                         double dt, ContactHistory& h) {
  ContactResult r;
  if (!h.touching) {
    h = ContactHistory{};
    if (!(delta >= 0.0)) return r;
    h.touching = true;
  } else if (cs.delta_C > 0.0 ? delta <= -cs.delta_C : delta < 0.0) {
    h = ContactHistory{};
    return r;
  }
  r.active = true;

  const JkrPoint jp = detail::jkr_point_warm(pm, cs, delta, h.s);
  const double a = jp.a;
  const double F_ne = jp.F_ne;
  h.a = a;
  h.s = jp.sqrt_a;
  r.a = a;
  r.F_ne = F_ne;

  // Normal dashpot (v_n > 0: separating): damp_n sqrt(a) = 2 sqrt(5/6) beta sqrt(S_n m*). The
  // rotational part of v_rel is normal to n, so v_n needs only the centre velocities.
  const double v_n = damp.dv.dot(n);
  r.F_nd = cs.damp_n * jp.sqrt_a * v_n;
  Vec3 force_on_j = (F_ne + r.F_nd) * n;
  const double adhesive_load = std::abs(F_ne + 2.0 * cs.F_C);

  // Tangential spring with the adhesive Coulomb limit.
  if (pm.mu_s > 0.0) {
    const Vec3 vk = kin.dv - detail::cross3(kin.wsum, n);
    const Vec3 vt_kin = vk - vk.dot(n) * n;
    h.xi = detail::rotate_into_tangent_plane(h.xi, n) + vt_kin * dt;
    const double k_t = 8.0 * pm.G_star * a;
    const Vec3 vd = damp.dv - detail::cross3(damp.wsum, n);
    const Vec3 F_td = (cs.damp_t * jp.sqrt_a) * (vd - vd.dot(n) * n);  // 2 sqrt(5/6) beta sqrt(S_t m*) v_t
    Vec3 F_t = -k_t * h.xi + F_td;
    const double limit = pm.mu_s * adhesive_load;
    const double F_t2 = F_t.squaredNorm();
    if (F_t2 > limit * limit) {
      F_t *= limit / std::sqrt(F_t2);
      h.xi = k_t > 0.0 ? Vec3((F_td - F_t) / k_t) : Vec3::Zero();
      r.sliding = true;
    }
    force_on_j += F_t;
  } else {
    h.xi.setZero();
  }
  r.force_on_i = -force_on_j;

  // Constant directional rolling torque, off below the chatter threshold
  // w_min = M dt / (0.4 m* R*^2) (contact_law.cpp).
  if (pm.mu_r > 0.0) {
    const double M = pm.mu_r * cs.R_star * adhesive_load;
    const double w2 = damp.w_rel.squaredNorm();
    const double w_min = M * dt * cs.inv_roll_inertia;
    if (w2 > w_min * w_min && w2 > 0.0) r.rolling_torque_on_i = -(M / std::sqrt(w2)) * damp.w_rel;
  }
  return r;
}

}  // namespace admix::dem

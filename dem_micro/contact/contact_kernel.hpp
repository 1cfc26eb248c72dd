// SPDX-License-Identifier: MIT
// The per-step contact law as an inline kernel (docs/methods/contact.md; the law-independent part
// is documented in contact_law.cpp): the touch state, then the normal law of an evaluator
// (contact_laws.hpp, the template parameter Law), then damping, the tangential spring and the
// rolling torque. The engine's pair and wall loops call it directly, so the law is compiled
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

#include "dem_micro/contact/contact_laws.hpp"

#include <algorithm>
#include <cmath>

namespace admix::dem {

// Plain 3-vector for the kernel (named apart from the scenes' `using V3 = Eigen::Vector3d`):
// Eigen's Vector3d (24 bytes) goes through 2-wide SSE packets plus a scalar lane, and the
// shuffles between them made up a large part of the pair loop's instructions; scalar code on
// three doubles is shorter.
struct Real3 {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
};
[[gnu::always_inline]] inline Real3 real3(const Vec3& a) { return {a.x(), a.y(), a.z()}; }
[[gnu::always_inline]] inline Vec3 to_vec3(const Real3& a) { return Vec3(a.x, a.y, a.z); }
[[gnu::always_inline]] inline Real3 operator+(const Real3& a, const Real3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
[[gnu::always_inline]] inline Real3 operator-(const Real3& a, const Real3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
[[gnu::always_inline]] inline Real3 operator-(const Real3& a) { return {-a.x, -a.y, -a.z}; }
[[gnu::always_inline]] inline Real3 operator*(double s, const Real3& a) { return {s * a.x, s * a.y, s * a.z}; }
[[gnu::always_inline]] inline double dot(const Real3& a, const Real3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
[[gnu::always_inline]] inline Real3 cross(const Real3& a, const Real3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

// Relative motion of a pair at the contact point, in the form the engine has it:
// v_rel = dv - wsum x n, with dv = v_j - v_i (centre velocities, or wall surface velocity minus
// particle velocity) and wsum = l_j w_j + l_i w_i (lever arms l along n); w_rel = w_i - w_j.
struct PairMotion {
  Real3 dv;
  Real3 wsum;
  Real3 w_rel;
};

// Output of the second stage: force and rolling torque on i (j receives their negatives).
struct PairForces {
  Real3 force_on_i;
  Real3 rolling_torque_on_i;
  double F_nd = 0.0;
  bool sliding = false;
};

namespace detail {

// Keeps |xi| and turns it into the plane normal to n (the contact frame rotates with the pair).
// The scale is |xi| / |p| = (1 - x)^(-1/2) with x = (n.xi)^2 / |xi|^2 (|n| = 1), the squared
// sine of the angle the normal turned by in one step: tiny, so the series 1 + x/2 + 3x^2/8 (next
// term 5x^3/16 < 1e-16 for x < 1e-5) replaces a square root on the pair's longest dependency chain.
[[gnu::always_inline]] inline Real3 rotate_into_tangent_plane(const Real3& xi, const Real3& n) {
  const double len2 = dot(xi, xi);
  if (len2 == 0.0) return xi;
  const double c = dot(n, xi);
  const Real3 p = xi - c * n;
  const double x = c * c / len2;
  if (x < 1e-5) return (1.0 + x * (0.5 + 0.375 * x)) * p;
  const double p2 = dot(p, p);
  if (p2 == 0.0) return Real3{};  // xi along n: no tangential direction left to keep
  return std::sqrt(len2 / p2) * p;
}

}  // namespace detail

// The touch state (hysteresis, the same rule for every law): a contact begins when the surfaces
// touch (delta >= 0) and ends at delta <= -break_gap, or when they part (delta < 0) where
// break_gap = 0. Returns whether the contact is active; an ended contact's history is cleared.
[[gnu::always_inline]] inline bool contact_touch(const ContactScale& cs, double delta, ContactHistory& h) {
  if (!h.touching) {
    h = ContactHistory{};
    if (!(delta >= 0.0)) return false;
    h.touching = true;
  } else if (cs.break_gap > 0.0 ? delta <= -cs.break_gap : delta < 0.0) {
    h = ContactHistory{};
    return false;
  }
  return true;
}

// The law in two stages, so that a loop can run the first (the normal law, for JKR a short
// dependency chain of divisions) over many pairs before the second: contact_normal updates the
// touch state and evaluates the normal law; it returns false when the contact is not active
// (history cleared), else writes the elastic force F_ne (history.a, history.s hold a and
// sqrt(a)). contact_finish adds damping, tangential and rolling terms. contact_step is both.
template <class Law>
[[gnu::always_inline]] inline bool contact_normal(const PairMaterial& pm, const ContactScale& cs, double delta,
                                                  ContactHistory& h, double& F_ne) {
  if (!contact_touch(cs, delta, h)) return false;
  F_ne = Law::normal(Law::params(cs.law), pm, delta, h);
  return true;
}

// Second stage of an active contact (contact_normal returned true): damping, tangential spring
// with the adhesive Coulomb limit, rolling torque (contact_law.cpp), with the spring driven by
// `kin` and the dashpots and the rolling direction by `damp` (see the file comment).
template <class Law>
[[gnu::always_inline]] inline PairForces contact_finish(const PairMaterial& pm, const ContactScale& cs,
                                                        const Real3& n, double F_ne, const PairMotion& kin,
                                                        const PairMotion& damp, double dt, ContactHistory& h) {
  PairForces r;
  const typename Law::Params& P = Law::params(cs.law);

  // Normal dashpot (v_n > 0: separating), for the Hertz-type laws damp_n sqrt(a) =
  // 2 sqrt(5/6) beta sqrt(S_n m*). The rotational part of v_rel is normal to n, so v_n needs only
  // the centre velocities.
  const double v_n = dot(damp.dv, n);
  r.F_nd = Law::normal_dashpot(P, cs, h.a, h.s) * v_n;
  Real3 force_on_j = (F_ne + r.F_nd) * n;
  const double adhesive_load = std::abs(F_ne + 2.0 * cs.pull_off);

  // Tangential spring with the adhesive Coulomb limit.
  if (pm.mu_s > 0.0) {
    const Real3 vk = kin.dv - cross(kin.wsum, n);
    const Real3 vt_kin = vk - dot(vk, n) * n;
    Real3 xi = detail::rotate_into_tangent_plane(real3(h.xi), n) + dt * vt_kin;
    const Tangential tg = Law::tangential(P, pm, cs, h.a, h.s);
    const double k_t = tg.k_t;
    const Real3 vd = damp.dv - cross(damp.wsum, n);
    const Real3 F_td = tg.c_t * (vd - dot(vd, n) * n);  // for Hertz-type laws 2 sqrt(5/6) beta sqrt(S_t m*) v_t
    Real3 F_t = F_td - k_t * xi;
    const double limit = pm.mu_s * adhesive_load;
    const double F_t2 = dot(F_t, F_t);
    if (F_t2 > limit * limit) {
      F_t = (limit / std::sqrt(F_t2)) * F_t;
      xi = k_t > 0.0 ? (1.0 / k_t) * (F_td - F_t) : Real3{};
      r.sliding = true;
    }
    h.xi = to_vec3(xi);
    force_on_j = force_on_j + F_t;
  } else {
    h.xi.setZero();
  }
  r.force_on_i = -force_on_j;

  // Constant directional rolling torque, off below the chatter threshold
  // w_min = M dt / (0.4 m* R*^2) (contact_law.cpp).
  if (pm.mu_r > 0.0) {
    const double M = pm.mu_r * cs.R_star * adhesive_load;
    const double w2 = dot(damp.w_rel, damp.w_rel);
    const double w_min = M * dt * cs.inv_roll_inertia;
    // 1/|w_rel| does not wait for M (the normal law), so it is formed apart.
    if (w2 > w_min * w_min && w2 > 0.0) r.rolling_torque_on_i = -(M * (1.0 / std::sqrt(w2))) * damp.w_rel;
  }
  return r;
}

// One step of the law for a pair at overlap delta with unit normal n (i -> j), as evaluate_contact.
template <class Law>
[[gnu::always_inline]] inline ContactResult contact_step(const PairMaterial& pm, const ContactScale& cs, double delta,
                                                         const Real3& n, const PairMotion& kin, const PairMotion& damp,
                                                         double dt, ContactHistory& h) {
  ContactResult r;
  double F_ne = 0.0;
  if (!contact_normal<Law>(pm, cs, delta, h, F_ne)) return r;
  const PairForces law = contact_finish<Law>(pm, cs, n, F_ne, kin, damp, dt, h);
  r.force_on_i = to_vec3(law.force_on_i);
  r.rolling_torque_on_i = to_vec3(law.rolling_torque_on_i);
  r.F_ne = F_ne;
  r.F_nd = law.F_nd;
  r.a = h.a;
  r.active = true;
  r.sliding = law.sliding;
  return r;
}

}  // namespace admix::dem

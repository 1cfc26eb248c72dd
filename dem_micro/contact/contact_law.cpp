// SPDX-License-Identifier: MIT
// One step of the contact law (DESIGN.md §3), on top of the JKR curves of jkr_normal.cpp.
//   Hysteresis: a contact forms when delta >= 0 and persists until delta <= -delta_C
//     (displacement-controlled pull-off; with Gamma = 0, delta_C = 0 and it ends when delta < 0).
//   Damping (EDEM / LIGGGHTS form; Tsuji et al. 1992, Antypov & Elliott 2011, EPL 94:50004):
//     F_nd = 2 sqrt(5/6) beta sqrt(S_n m*) v_n,  F_td = 2 sqrt(5/6) beta sqrt(S_t m*) v_t,
//     S_n = 2 E* a, S_t = 8 G* a, beta = ln e / sqrt(ln^2 e + pi^2) <= 0, v = v_rel components;
//     these are forces on j, so they oppose the relative motion.
//   Tangential (Mindlin 1949 no-slip spring, Thornton 1991 adhesive Coulomb limit,
//     J. Phys. D 24:1942, doi:10.1088/0022-3727/24/11/007):
//     xi is rotated into the current tangent plane (length kept), then xi += v_t dt;
//     F_t(on j) = -k_t xi + F_td with k_t = 8 G* a; |F_t| <= mu_s |F_ne + 2 F_C|; on sliding
//     F_t is scaled to the limit and xi reset to (F_td - F_t) / k_t (so |k_t xi| is the limit
//     when there is no damping).
//   Rolling (Zhou et al. 1999, Physica A 269:536, doi:10.1016/S0378-4371(99)00183-1):
//     M_r(on i) = -(w_rel / |w_rel|) mu_r R* |F_ne + 2 F_C|, w_rel = w_i - w_j.
//     A constant torque chatters when |w_rel| is of the order of the change it makes in one
//     step, so it is switched off below w_min = M_r dt / (0.4 m* R*^2): the spin change one step
//     of M_r gives a sphere of mass m* and radius R* (exact for a sphere on a wall; for two equal
//     spheres the true relative change is 4x smaller, so w_min errs on the side of switching
//     off). w_min -> 0 as dt -> 0, so the law converges to the ideal one.
//   mu_s = 0 skips the tangential spring, mu_r = 0 the rolling torque, Gamma = 0 the JKR solve.
#include "dem_micro/contact/contact_law.hpp"

#include <cmath>

namespace admix::dem {
namespace {

bool contact_breaks(const ContactScale& cs, double delta) {
  return cs.delta_C > 0.0 ? delta <= -cs.delta_C : delta < 0.0;
}

// Keeps |xi| and turns it into the plane normal to n (the contact frame rotates with the pair).
Vec3 rotate_into_tangent_plane(const Vec3& xi, const Vec3& n) {
  const double len2 = xi.squaredNorm();
  if (len2 == 0.0) {
    return xi;
  }
  const Vec3 p = xi - n.dot(xi) * n;
  const double p2 = p.squaredNorm();
  if (p2 == 0.0) {
    return Vec3::Zero();  // xi along n: no tangential direction left to keep
  }
  return p * std::sqrt(len2 / p2);
}

}  // namespace

ContactResult evaluate_contact(const PairMaterial& pm, const ContactScale& cs,
                               const ContactKinematics& k, double dt, ContactHistory& history) {
  ContactResult r;
  const double delta = k.delta;
  if (!history.touching) {
    if (!(delta >= 0.0)) {
      history = ContactHistory{};
      return r;
    }
    history = ContactHistory{};
    history.touching = true;
  } else if (contact_breaks(cs, delta)) {
    history = ContactHistory{};
    return r;
  }
  r.active = true;

  // Normal elastic force (Gamma = 0: Hertz, no JKR solve).
  const double R = cs.R_star;
  const JkrPoint jp = jkr_point(pm, cs, delta, history.a);
  const double a = jp.a;
  const double F_ne = jp.F_ne;
  history.a = a;
  r.a = a;
  r.F_ne = F_ne;

  // Normal dashpot (v_n > 0: separating); cs.damp_n = 2 sqrt(5/6) beta sqrt(2 E* m*), so
  // damp_n sqrt(a) = 2 sqrt(5/6) beta sqrt(S_n m*).
  const double v_n = k.v_rel.dot(k.n);
  r.F_nd = cs.damp_n * jp.sqrt_a * v_n;
  Vec3 force_on_j = (F_ne + r.F_nd) * k.n;

  const double adhesive_load = std::abs(F_ne + 2.0 * cs.F_C);

  // Tangential spring with the adhesive Coulomb limit.
  if (pm.mu_s > 0.0) {
    const Vec3 v_t = k.v_rel - v_n * k.n;
    history.xi = rotate_into_tangent_plane(history.xi, k.n) + v_t * dt;
    const double k_t = 8.0 * pm.G_star * a;
    const Vec3 F_td = (cs.damp_t * jp.sqrt_a) * v_t;  // 2 sqrt(5/6) beta sqrt(S_t m*) v_t
    Vec3 F_t = -k_t * history.xi + F_td;
    const double limit = pm.mu_s * adhesive_load;
    const double F_t_norm = F_t.norm();
    if (F_t_norm > limit) {
      F_t *= limit / F_t_norm;
      history.xi = k_t > 0.0 ? Vec3((F_td - F_t) / k_t) : Vec3::Zero();
      r.sliding = true;
    }
    force_on_j += F_t;
  } else {
    history.xi.setZero();
  }
  r.force_on_i = -force_on_j;

  // Constant directional rolling torque, off below the chatter threshold.
  if (pm.mu_r > 0.0) {
    const double M = pm.mu_r * R * adhesive_load;
    const double w = k.omega_rel.norm();
    const double w_min = M * dt / (0.4 * cs.m_star * R * R);
    if (w > w_min && w > 0.0) {
      r.rolling_torque_on_i = -(M / w) * k.omega_rel;
    }
  }
  return r;
}

}  // namespace admix::dem

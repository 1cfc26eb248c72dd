// SPDX-License-Identifier: MIT
// One step of the contact law (docs/methods/contact.md), on top of the JKR curves of jkr_normal.cpp.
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
//   The hysteresis is the same for every law: touch at delta >= 0, break at delta <= -break_gap
//   (JKR: -delta_C; 0 for the others, which part at delta < 0).
//   The normal law is the pair's evaluator (contact_laws.hpp); for the linear spring-dashpot the
//   dashpots and k_t are constants (F_nd = c_n v_n, F_td = c_t v_t), and the adhesive load is
//   |F_ne + 2 F_po| with the law's pull-off force F_po (F_C for JKR, 2 pi Gamma R* for DMT, 0 else).
//   The code is the inline kernel contact_step of contact_kernel.hpp, which the engine calls
//   directly; here it runs with one velocity for the spring and the dashpots.
#include "dem_micro/contact/contact_law.hpp"

#include "dem_micro/contact/contact_kernel.hpp"

namespace admix::dem {

ContactResult evaluate_contact(const PairMaterial& pm, const ContactScale& cs,
                               const ContactKinematics& k, double dt, ContactHistory& history) {
  const PairMotion motion{.dv = real3(k.v_rel), .wsum = Real3{}, .w_rel = real3(k.omega_rel)};
  return with_law(cs.law.kind, [&](auto law) {
    return contact_step<decltype(law)>(pm, cs, k.delta, real3(k.n), motion, motion, dt, history);
  });
}

double contact_normal_force(const PairMaterial& pm, const ContactScale& cs, double delta) {
  ContactHistory h;
  return AnyLaw::normal(cs.law, pm, delta, h);
}

double contact_energy(const PairMaterial& pm, const ContactScale& cs, double delta) {
  if (cs.break_gap > 0.0 ? delta <= -cs.break_gap : delta < 0.0) return 0.0;
  return AnyLaw::energy(cs.law, pm, delta);
}

}  // namespace admix::dem

// SPDX-License-Identifier: MIT
// The contact laws of admix (docs/methods/contact.md): a normal law chosen per species pair
// (JKR with displacement-controlled hysteresis, Johnson, Kendall & Roberts 1971, the reference;
// DMT; Hertz-Mindlin; a linear spring-dashpot), and, for all of them, viscous damping, the
// Mindlin no-slip tangential spring with the adhesion-aware Coulomb limit (Thornton 1991) and the
// constant directional rolling torque (Zhou et al. 1999). SI units throughout.
// Implementation: material.cpp (pair properties, validation, the derived scales),
// law_registry.cpp (the table of laws), jkr_normal.cpp (the JKR curves), contact_laws.hpp (one
// evaluator per law), contact_kernel.hpp (the law-independent rest of the step, the inline
// kernel the engine's loops use), contact_law.cpp (the step with one velocity, for tests).
//
// Conventions (the engine relies on them):
//   * n is the unit normal pointing from body i to body j; delta = R_i + R_j - |x_j - x_i|
//     is the overlap (positive when the surfaces interpenetrate).
//   * v_rel is the velocity of j relative to i at the contact point,
//     v_rel = (v_j + w_j x r_j) - (v_i + w_i x r_i), r_k = contact point - x_k.
//   * omega_rel = w_i - w_j.
//   * The result is the force on i (j receives its negative, applied at the same point) and the
//     rolling torque on i (j receives its negative). F_ne > 0 is repulsive.
//   * Walls: R* = R_particle, m* = m_particle, and the wall's own material in the pair.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace admix::dem {

using Vec3 = Eigen::Vector3d;

// Material of one species or wall (validated by the caller's config layer and by make_pair_material).
struct Material {
  double youngs_modulus = 1e8;  // E, Pa
  double poisson_ratio = 0.3;   // nu, in (-1, 0.5)
  double restitution = 0.5;     // e, in (0, 1]
  double sliding_friction = 0.5;  // mu_s >= 0
  double rolling_friction = 0.0;  // mu_r >= 0 (dimensionless, multiplies R*)
};

// Throws std::invalid_argument naming the offending value: E <= 0, nu outside (-1, 0.5),
// e outside (0, 1], mu_s < 0, mu_r < 0 (NaN fails every check).
void validate_material(const Material& m);

enum class ContactLawKind : std::uint8_t;

// Per species pair, derived once (derive and validate once).
struct PairMaterial {
  double E_star = 0.0;  // 1/E* = (1-nu_i^2)/E_i + (1-nu_j^2)/E_j
  double G_star = 0.0;  // 1/G* = 2(2-nu_i)(1+nu_i)/E_i + 2(2-nu_j)(1+nu_j)/E_j
  double gamma = 0.0;   // work of adhesion Gamma_ij, J/m^2 (= 2 x LAMMPS's per-surface gamma)
  double beta = 0.0;    // ln e / sqrt(ln^2 e + pi^2), <= 0
  double mu_s = 0.0;
  double mu_r = 0.0;
  ContactLawKind law{};  // set by the pair table (pair_contact_law of the two species)
};

// Pair restitution and friction are the arithmetic means of the two materials unless the
// config gives them per pair (the caller then overwrites the fields; beta_from_restitution
// gives beta for a pair restitution). Validates both materials and gamma_ij >= 0.
PairMaterial make_pair_material(const Material& i, const Material& j, double gamma_ij);
// beta = ln e / sqrt(ln^2 e + pi^2); throws std::invalid_argument for e outside (0, 1].
double beta_from_restitution(double e);

// The contact laws (docs/methods/contact.md#contact-laws), one evaluator each
// (contact_laws.hpp), listed in one table (law_registry.cpp) in order of precedence: a pair of
// species with different laws takes the one listed first (the adhesive law of a fine wins over
// the cheap law of a carrier).
enum class ContactLawKind : std::uint8_t {
  Jkr = 0,                  // JKR with displacement-controlled hysteresis (the reference law)
  Dmt,                  // DMT: Hertz minus a constant 2 pi Gamma R* while touching
  HertzMindlin,         // Hertz, no adhesion
  LinearSpringDashpot,  // linear spring and dashpot, no adhesion (cheap carrier-only runs)
};
inline constexpr int kContactLawCount = 4;
// Registry: the config keyword of a law ("jkr", "dmt", "hertz_mindlin", "linear"), and back
// (std::invalid_argument listing the keywords for an unknown name).
const char* contact_law_name(ContactLawKind k);
ContactLawKind contact_law_from_name(const std::string& name);
// The keywords in registry order, for config choices and messages.
std::vector<std::string> contact_law_names();
// The law of a pair of species with laws a and b: the one of higher precedence (registry order).
ContactLawKind pair_contact_law(ContactLawKind a, ContactLawKind b);

// JKR scales of a pair (Johnson, Kendall & Roberts 1971), derived once per R*: the JKR law's
// parameters, and the units in which the scenes measure adhesive agglomerates whatever law runs.
struct JkrScale {
  double R_star = 0.0;
  double a0 = 0.0;       // a0^3 = 9 pi Gamma R*^2 / (2 E*)   (0 when Gamma = 0)
  double F_C = 0.0;      // 1.5 pi Gamma R*
  double delta_C = 0.0;  // a0^2 / (2 6^(1/3) R*): the contact breaks at delta <= -delta_C
  double a_min = 0.0;    // contact radius at delta = -delta_C: a0 / 6^(2/3)
  // Cached for the per-step law (no square roots of material constants in the hot loop):
  double c_jkr = 0.0;      // sqrt(2 pi Gamma / E*), m^(1/2): delta = a^2 / R* - c_jkr sqrt(a)
  double s_min = 0.0;      // sqrt(a_min)
  double f_cubic = 0.0;    // 4 E* / (3 R*):  F_ne = f_cubic a^3 - f_adhesive a^(3/2)
  double f_adhesive = 0.0; // 2 E* c_jkr
};
// Throws std::invalid_argument unless R_star > 0 (finite).
JkrScale make_jkr_scale(const PairMaterial& pm, double R_star);

// Parameters of the other laws, derived once per pair (make_contact_scale).
struct HertzParams {
  double R_star = 0.0;
  double E_star = 0.0;
};
struct DmtParams {
  double R_star = 0.0;
  double E_star = 0.0;
  double F_po = 0.0;  // 2 pi Gamma R* (Derjaguin, Muller & Toporov 1975)
};
struct LinearParams {
  double k_n = 0.0;  // N/m, normal spring
  double k_t = 0.0;  // N/m, tangential spring, 2/7 k_n
  double c_n = 0.0;  // N s/m, 2 beta sqrt(k_n m*) (<= 0: F_nd = c_n v_n opposes v_n)
  double c_t = 0.0;  // N s/m, 2 beta sqrt(k_t m*)
};
// The derived parameters of each law; only the one of `kind` is filled.
struct LawParams {
  ContactLawKind kind = ContactLawKind::Jkr;
  JkrScale jkr{};
  HertzParams hertz{};
  DmtParams dmt{};
  LinearParams linear{};
};

// Per pair and contact geometry (R* of the touching (sub-)spheres, m* of the bodies): what the
// law-independent part of the step needs, and the derived parameters of the pair's law.
struct ContactScale {
  double R_star = 0.0;
  double m_star = 0.0;
  // The law's pull-off force (N, 0 without adhesion): the Coulomb and rolling limits use the
  // adhesive load |F_ne + 2 F_po| (Thornton 1991).
  double pull_off = 0.0;
  // m: an attached contact ends at delta <= -break_gap (0: when the surfaces part, delta < 0).
  // The neighbour skin must exceed it.
  double break_gap = 0.0;
  double damp_n = 0.0;     // 2 sqrt(5/6) beta sqrt(2 E* m*): F_nd = damp_n sqrt(a) v_n (Hertz-type laws)
  double damp_t = 0.0;     // 2 sqrt(5/6) beta sqrt(8 G* m*): F_td = damp_t sqrt(a) v_t
  double inv_roll_inertia = 0.0;  // 1 / (0.4 m* R*^2), for the rolling switch-off threshold
  LawParams law{};
};
// Throws std::invalid_argument unless R_star > 0 and m_star > 0 (both finite). The scale is
// derived from the final pair material (its law included): make it again after changing any
// field of pm.
ContactScale make_contact_scale(const PairMaterial& pm, double R_star, double m_star);

// Persistent per-contact state (the hysteresis is explicit here, as LAMMPS's touch flag).
struct ContactHistory {
  Vec3 xi = Vec3::Zero();  // Mindlin tangential displacement, in the current tangent plane
  double a = 0.0;          // contact radius of the last step
  double s = 0.0;          // its square root (warm start of the JKR solve, which works in sqrt(a))
  bool touching = false;   // true from first touch until the law breaks it (JKR: delta <= -delta_C)
};

struct ContactKinematics {
  double delta = 0.0;
  Vec3 n = Vec3::UnitZ();
  Vec3 v_rel = Vec3::Zero();
  Vec3 omega_rel = Vec3::Zero();
};

struct ContactResult {
  Vec3 force_on_i = Vec3::Zero();
  Vec3 rolling_torque_on_i = Vec3::Zero();
  double F_ne = 0.0;     // elastic normal force (JKR or Hertz), > 0 repulsive
  double F_nd = 0.0;     // normal dashpot force, > 0 repulsive (so F_ne + F_nd is the normal force on j along n)
  double a = 0.0;        // contact radius
  bool active = false;   // false: no force, and history.touching is false
  bool sliding = false;  // the Coulomb limit capped the tangential force this step
};

// JKR normal law on its own, for tests, tables, the scenes' JKR units and energy bookkeeping.
// Contact radius a(delta) on the stable (a >= a_min) branch: a safeguarded Halley iteration on
// the quartic in sqrt(a) from a_guess (at most a few steps), falling back to its closed-form
// (Ferrari) root when a_guess <= 0 or the iteration does not converge quickly. For delta <= -delta_C it
// returns a_min; with Gamma = 0 it is the Hertz radius sqrt(R* max(delta, 0)).
double jkr_contact_radius(const PairMaterial& pm, const JkrScale& js, double delta, double a_guess);
// Contact radius, its square root and the elastic force from one solve.
struct JkrPoint {
  double a = 0.0;
  double sqrt_a = 0.0;
  double F_ne = 0.0;
};
JkrPoint jkr_point(const PairMaterial& pm, const JkrScale& js, double delta, double a_guess);
// F_ne(a) = 4 E* a^3 / (3 R*) - sqrt(8 pi Gamma E* a^3)
double jkr_force(const PairMaterial& pm, const JkrScale& js, double a);
// delta(a) = a^2 / R* - sqrt(2 pi Gamma a / E*)
double jkr_overlap(const PairMaterial& pm, const JkrScale& js, double a);
// Elastic + surface energy stored in an attached contact at overlap delta, zero at separation
// (delta = -delta_C); its derivative dU/d delta equals jkr_force on the attached branch.
// Zero for delta <= -delta_C. With Gamma = 0: U = (8/15) E* sqrt(R*) delta^(5/2).
double jkr_energy(const PairMaterial& pm, const JkrScale& js, double delta);

// Any registered law (the pair's law, pm.law), for tests, tables and energy bookkeeping:
// the elastic normal force of an attached contact at overlap delta (> -break_gap), > 0 repulsive,
// and its energy, zero at the break (dU/d delta = F_ne between touch and break).
double contact_normal_force(const PairMaterial& pm, const ContactScale& cs, double delta);
double contact_energy(const PairMaterial& pm, const ContactScale& cs, double delta);

// The whole law for one step. dt is the time step (for the incremental tangential spring and the
// rolling-torque switch-off threshold, see contact_law.cpp).
// Updates history; returns zero force and clears history when the contact is not active.
ContactResult evaluate_contact(const PairMaterial& pm, const ContactScale& cs,
                               const ContactKinematics& k, double dt, ContactHistory& history);

}  // namespace admix::dem

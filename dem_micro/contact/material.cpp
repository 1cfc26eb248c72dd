// SPDX-License-Identifier: MIT
// Pair material and per-contact scales of the contact law (docs/methods/contact.md#species-and-pair-properties).
//   1/E* = (1-nu_i^2)/E_i + (1-nu_j^2)/E_j
//   1/G* = 2(2-nu_i)(1+nu_i)/E_i + 2(2-nu_j)(1+nu_j)/E_j      (Mindlin 1949, with G = E/(2(1+nu)))
//   beta = ln e / sqrt(ln^2 e + pi^2)                          (EDEM / LIGGGHTS damping ratio)
//   a0^3 = 9 pi Gamma R*^2 / (2 E*),  F_C = 1.5 pi Gamma R*,  delta_C = a0^2 / (2 6^(1/3) R*)
//   a_min = a0 / 6^(2/3)   (the contact radius where d delta / d a = 0, i.e. delta = -delta_C)
// (Johnson, Kendall & Roberts 1971, Proc. R. Soc. A 324:301, doi:10.1098/rspa.1971.0141.)
// The other laws' parameters (DMT pull-off 2 pi Gamma R*, Derjaguin, Muller & Toporov 1975,
// J. Colloid Interface Sci. 53:314; the linear spring's stiffness) are derived here too.
// Bad values are rejected here with messages that name the value, so every caller (config layer,
// tests, scenes) gets the same wording.
#include "dem_micro/contact/contact_law.hpp"

#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>

namespace admix::dem {
namespace {

std::string format_value(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

[[noreturn]] void reject(const std::string& what, double value, const std::string& rule) {
  throw std::invalid_argument(what + " = " + format_value(value) + " " + rule);
}

}  // namespace

void validate_material(const Material& m) {
  if (!(m.youngs_modulus > 0.0) || !std::isfinite(m.youngs_modulus)) {
    reject("Young's modulus E", m.youngs_modulus, "must be positive and finite (Pa)");
  }
  if (!(m.poisson_ratio > -1.0 && m.poisson_ratio < 0.5)) {
    reject("Poisson ratio nu", m.poisson_ratio, "must be between -1 and 0.5 (exclusive)");
  }
  if (!(m.restitution > 0.0 && m.restitution <= 1.0)) {
    reject("restitution coefficient e", m.restitution, "must be in (0, 1]");
  }
  if (!(m.sliding_friction >= 0.0) || !std::isfinite(m.sliding_friction)) {
    reject("sliding friction mu_s", m.sliding_friction, "must be >= 0 and finite");
  }
  if (!(m.rolling_friction >= 0.0) || !std::isfinite(m.rolling_friction)) {
    reject("rolling friction mu_r", m.rolling_friction, "must be >= 0 and finite");
  }
}

double beta_from_restitution(double e) {
  if (!(e > 0.0 && e <= 1.0)) {
    reject("restitution coefficient e", e, "must be in (0, 1]");
  }
  const double l = std::log(e);
  return l / std::sqrt(l * l + std::numbers::pi * std::numbers::pi);
}

PairMaterial make_pair_material(const Material& i, const Material& j, double gamma_ij) {
  validate_material(i);
  validate_material(j);
  if (!(gamma_ij >= 0.0) || !std::isfinite(gamma_ij)) {
    reject("work of adhesion Gamma", gamma_ij, "must be >= 0 and finite (J/m^2)");
  }
  PairMaterial pm;
  const double ni = i.poisson_ratio;
  const double nj = j.poisson_ratio;
  pm.E_star = 1.0 / ((1.0 - ni * ni) / i.youngs_modulus + (1.0 - nj * nj) / j.youngs_modulus);
  pm.G_star = 1.0 / (2.0 * (2.0 - ni) * (1.0 + ni) / i.youngs_modulus +
                     2.0 * (2.0 - nj) * (1.0 + nj) / j.youngs_modulus);
  pm.gamma = gamma_ij;
  pm.beta = beta_from_restitution(0.5 * (i.restitution + j.restitution));
  pm.mu_s = 0.5 * (i.sliding_friction + j.sliding_friction);
  pm.mu_r = 0.5 * (i.rolling_friction + j.rolling_friction);
  return pm;
}

JkrScale make_jkr_scale(const PairMaterial& pm, double R_star) {
  if (!(R_star > 0.0) || !std::isfinite(R_star)) {
    reject("effective radius R*", R_star, "must be positive and finite (m)");
  }
  JkrScale js;
  js.R_star = R_star;
  if (pm.gamma > 0.0) {
    const double pi = std::numbers::pi;
    js.a0 = std::cbrt(9.0 * pi * pm.gamma * R_star * R_star / (2.0 * pm.E_star));
    js.F_C = 1.5 * pi * pm.gamma * R_star;
    js.delta_C = js.a0 * js.a0 / (2.0 * std::cbrt(6.0) * R_star);
    js.a_min = js.a0 / std::cbrt(36.0);
    js.c_jkr = std::sqrt(2.0 * pi * pm.gamma / pm.E_star);
    js.s_min = std::sqrt(js.a_min);
  }
  js.f_cubic = 4.0 * pm.E_star / (3.0 * R_star);
  js.f_adhesive = 2.0 * pm.E_star * js.c_jkr;
  return js;
}

ContactScale make_contact_scale(const PairMaterial& pm, double R_star, double m_star) {
  if (!(R_star > 0.0) || !std::isfinite(R_star)) {
    reject("effective radius R*", R_star, "must be positive and finite (m)");
  }
  if (!(m_star > 0.0) || !std::isfinite(m_star)) {
    reject("effective mass m*", m_star, "must be positive and finite (kg)");
  }
  ContactScale cs;
  cs.R_star = R_star;
  cs.m_star = m_star;
  cs.inv_roll_inertia = 1.0 / (0.4 * m_star * R_star * R_star);
  const double prefactor = 2.0 * std::sqrt(5.0 / 6.0) * pm.beta;
  cs.damp_n = prefactor * std::sqrt(2.0 * pm.E_star * m_star);
  cs.damp_t = prefactor * std::sqrt(8.0 * pm.G_star * m_star);
  LawParams& lp = cs.law;
  lp.kind = pm.law;
  switch (pm.law) {
    case ContactLawKind::Jkr:
      lp.jkr = make_jkr_scale(pm, R_star);
      cs.pull_off = lp.jkr.F_C;
      cs.break_gap = lp.jkr.delta_C;
      break;
    case ContactLawKind::Dmt:
      lp.dmt = DmtParams{.R_star = R_star, .E_star = pm.E_star, .F_po = 2.0 * std::numbers::pi * pm.gamma * R_star};
      cs.pull_off = lp.dmt.F_po;
      break;
    case ContactLawKind::HertzMindlin:
      lp.hertz = HertzParams{.R_star = R_star, .E_star = pm.E_star};
      break;
    case ContactLawKind::LinearSpringDashpot: {
      // The Hertz secant stiffness at an overlap of 1 % of R*, (4/3) E* sqrt(R*) sqrt(0.01 R*);
      // the tangential spring 2/7 of it (the ratio that gives equal normal and tangential periods
      // for a sphere, as LAMMPS's hooke default). The dashpots give the restitution e exactly:
      // with zeta = -beta, e = exp(-pi zeta / sqrt(1 - zeta^2)).
      LinearParams& L = lp.linear;
      L.k_n = (4.0 / 3.0) * 0.1 * pm.E_star * R_star;
      L.k_t = (2.0 / 7.0) * L.k_n;
      L.c_n = 2.0 * pm.beta * std::sqrt(L.k_n * m_star);
      L.c_t = 2.0 * pm.beta * std::sqrt(L.k_t * m_star);
      break;
    }
  }
  return cs;
}

}  // namespace admix::dem

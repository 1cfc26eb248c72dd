// SPDX-License-Identifier: MIT
// Species validation, the species-pair table and the Rayleigh time (docs/methods/contact.md).
#include "dem_micro/engine/species.hpp"

#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace admix::dem {
namespace {

[[noreturn]] void fail(const std::string& what, const std::string& field, const std::string& rule, double got) {
  std::ostringstream os;
  os.precision(17);
  os << what << ": " << field << " must be " << rule << " (got " << got << ")";
  throw std::invalid_argument(os.str());
}

// Every comparison is written so that NaN fails it.
void check_material(const Material& m, double gamma, const std::string& what) {
  if (!(m.youngs_modulus > 0.0) || !std::isfinite(m.youngs_modulus))
    fail(what, "Young's modulus E", "> 0 and finite", m.youngs_modulus);
  if (!(m.poisson_ratio > -1.0 && m.poisson_ratio < 0.5))
    fail(what, "Poisson's ratio nu", "in (-1, 0.5)", m.poisson_ratio);
  if (!(m.restitution > 0.0 && m.restitution <= 1.0))
    fail(what, "restitution e", "in (0, 1]", m.restitution);
  if (!(m.sliding_friction >= 0.0) || !std::isfinite(m.sliding_friction))
    fail(what, "sliding friction mu_s", ">= 0", m.sliding_friction);
  if (!(m.rolling_friction >= 0.0) || !std::isfinite(m.rolling_friction))
    fail(what, "rolling friction mu_r", ">= 0", m.rolling_friction);
  if (!(gamma >= 0.0) || !std::isfinite(gamma)) fail(what, "work of adhesion Gamma", ">= 0", gamma);
}

}  // namespace

void validate_material_named(const Material& m, double work_of_adhesion, const std::string& what) {
  check_material(m, work_of_adhesion, what);
}

void validate_species(const Species& s) {
  const std::string what = "species '" + s.name + "'";
  if (!(s.radius > 0.0) || !std::isfinite(s.radius)) fail(what, "radius", "> 0 and finite", s.radius);
  if (!(s.density > 0.0) || !std::isfinite(s.density)) fail(what, "density rho", "> 0 and finite", s.density);
  check_material(s.material, s.work_of_adhesion, what);
}

double rayleigh_time(const Species& s) {
  const double nu = s.material.poisson_ratio;
  const double G = s.material.youngs_modulus / (2.0 * (1.0 + nu));
  return std::numbers::pi * s.radius / (0.8766 + 0.1631 * nu) * std::sqrt(s.density / G);
}

PairTable::PairTable(const std::vector<Species>& species, const std::vector<PairOverride>& overrides)
    : n_(static_cast<int>(species.size())), table_(species.size() * species.size()) {
  for (const Species& s : species) validate_species(s);
  for (int a = 0; a < n_; ++a) {
    for (int b = a; b < n_; ++b) {
      const Species& sa = species[static_cast<std::size_t>(a)];
      const Species& sb = species[static_cast<std::size_t>(b)];
      const double gamma = std::sqrt(sa.work_of_adhesion * sb.work_of_adhesion);
      PairMaterial pm = make_pair_material(sa.material, sb.material, gamma);
      pm.law = pair_contact_law(sa.contact_law, sb.contact_law);
      table_[static_cast<std::size_t>(a * n_ + b)] = pm;
      table_[static_cast<std::size_t>(b * n_ + a)] = pm;
    }
  }
  for (const PairOverride& o : overrides) {
    if (o.species_a < 0 || o.species_a >= n_ || o.species_b < 0 || o.species_b >= n_) {
      throw std::invalid_argument("pair override names species index " + std::to_string(o.species_a) + ", " +
                                  std::to_string(o.species_b) + " but only " + std::to_string(n_) +
                                  " species exist");
    }
    const std::string what = "pair '" + species[static_cast<std::size_t>(o.species_a)].name + "'-'" +
                             species[static_cast<std::size_t>(o.species_b)].name + "'";
    PairMaterial pm = table_[static_cast<std::size_t>(o.species_a * n_ + o.species_b)];
    if (o.work_of_adhesion) {
      if (!(*o.work_of_adhesion >= 0.0) || !std::isfinite(*o.work_of_adhesion))
        fail(what, "work of adhesion Gamma", ">= 0", *o.work_of_adhesion);
      pm.gamma = *o.work_of_adhesion;
    }
    if (o.restitution) {
      if (!(*o.restitution > 0.0 && *o.restitution <= 1.0)) fail(what, "restitution e", "in (0, 1]", *o.restitution);
      pm.beta = beta_from_restitution(*o.restitution);
    }
    if (o.sliding_friction) {
      if (!(*o.sliding_friction >= 0.0)) fail(what, "sliding friction mu_s", ">= 0", *o.sliding_friction);
      pm.mu_s = *o.sliding_friction;
    }
    if (o.rolling_friction) {
      if (!(*o.rolling_friction >= 0.0)) fail(what, "rolling friction mu_r", ">= 0", *o.rolling_friction);
      pm.mu_r = *o.rolling_friction;
    }
    if (o.contact_law) pm.law = *o.contact_law;
    table_[static_cast<std::size_t>(o.species_a * n_ + o.species_b)] = pm;
    table_[static_cast<std::size_t>(o.species_b * n_ + o.species_a)] = pm;
  }
}

PairMaterial make_wall_pair_material(const Species& s, const Material& wall, double wall_work_of_adhesion,
                                     std::optional<double> gamma_override) {
  const double gamma = gamma_override ? *gamma_override : std::sqrt(s.work_of_adhesion * wall_work_of_adhesion);
  PairMaterial pm = make_pair_material(s.material, wall, gamma);
  pm.law = s.contact_law;
  return pm;
}

}  // namespace admix::dem

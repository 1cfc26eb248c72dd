// SPDX-License-Identifier: MIT
// Species (sphere radius, density, material, own work of adhesion) and the species-pair table
// (docs/methods/contact.md#species-and-pair-properties, "Effective properties", "Time step"). The table is derived and
// validated once: a pair not given explicitly uses Gamma_ij = sqrt(Gamma_ii Gamma_jj); pair
// restitution and friction default to the means of the two materials (make_pair_material), and
// the pair's contact law to the one of higher precedence of the two species (pair_contact_law).
// Rayleigh time (Li, Xu & Thornton 2005 form): dt_R = pi R / (0.8766 + 0.1631 nu) sqrt(rho / G),
// G = E / (2 (1 + nu)).
#pragma once

#include "dem_micro/contact/contact_law.hpp"

#include <optional>
#include <string>
#include <vector>

namespace admix::dem {

struct Species {
  std::string name = "species";
  double radius = 2.5e-6;          // m, > 0
  double density = 1500.0;         // kg/m^3, > 0
  Material material{};             // E, nu, e, mu_s, mu_r
  double work_of_adhesion = 0.0;   // Gamma_ii, J/m^2 (>= 0); 0 gives Hertz
  // Normal contact law of this species' pairs (contact_laws.hpp); a pair of two species with
  // different laws takes the one of higher precedence (pair_contact_law), and wall contacts the
  // particle's law.
  ContactLawKind contact_law = ContactLawKind::Jkr;
};

// A per-pair override; unset fields keep the defaults above. Species are named by index.
struct PairOverride {
  int species_a = 0;
  int species_b = 0;
  std::optional<double> work_of_adhesion;  // Gamma_ab, J/m^2
  std::optional<double> restitution;       // pair e, in (0, 1]
  std::optional<double> sliding_friction;  // pair mu_s >= 0
  std::optional<double> rolling_friction;  // pair mu_r >= 0
  std::optional<ContactLawKind> contact_law;  // the pair's law
};

// Throws std::invalid_argument naming the species ("species 'fine': radius must be > 0 (got 0)").
void validate_species(const Species& s);
// Same checks for a wall material; `what` names the wall in the message.
void validate_material_named(const Material& m, double work_of_adhesion, const std::string& what);

// Rayleigh time of one species.
double rayleigh_time(const Species& s);

// The symmetric species-pair table of PairMaterial.
class PairTable {
 public:
  PairTable() = default;
  PairTable(const std::vector<Species>& species, const std::vector<PairOverride>& overrides);

  [[nodiscard]] int n_species() const { return n_; }
  [[nodiscard]] const PairMaterial& at(int a, int b) const { return table_[static_cast<std::size_t>(a * n_ + b)]; }

 private:
  int n_ = 0;
  std::vector<PairMaterial> table_;
};

// Pair material of a species against a wall (Gamma = sqrt(Gamma_species Gamma_wall) unless given).
PairMaterial make_wall_pair_material(const Species& s, const Material& wall, double wall_work_of_adhesion,
                                     std::optional<double> gamma_override = std::nullopt);

}  // namespace admix::dem

// SPDX-License-Identifier: MIT
// The wall-collision dispersion test (DESIGN.md §5 "Dispersion test", Paper IV of the thesis):
// an adhesive unit (a carrier with drug particles stuck on it) is built by placing the drug at
// random (seeded) in a spherical shell around the carrier and dragging it onto the carrier with a
// weak body force until every drug is attached and the kinetic energy is gone; the unit is then
// shot normally at a plane wall at a list of speeds. Per run: dispersion ratio (detached drug /
// total drug, detached = not connected to the carrier through the contact graph), energy ratio
// eta = E_impact / sum E_adhesion with E_impact = 0.5 (m_c + m_d) V^2 and E_adhesion the JKR work
// of separation of every carrier-drug and drug-drug contact from its own R*, the histogram of
// carrier contact points per attached drug, and spherical histograms (polar angle from the
// impact direction x azimuth) of attached drug and of adhesion force, before and after.
//
// The carrier is a set of particle ids (carrier_ids): one sphere here; the sub-spheres of a rigid
// multisphere body take its place once the engine has rigid bodies, and every metric below
// (attachment, contact points, histograms) already counts contacts with any carrier id.
#pragma once

#include "dem_micro/dem.hpp"

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <vector>

namespace admix::dem {

struct DispersionDef {
  Species carrier{};  // radius, density, material, Gamma_cc
  Species drug{};     // radius, density, material, Gamma_dd
  std::optional<double> gamma_carrier_drug;  // Gamma_cd; default sqrt(Gamma_dd Gamma_cc)
  Material wall_material{};
  double wall_work_of_adhesion = 0.0;  // Gamma of the wall with itself (pairs: sqrt(Gamma_p Gamma_w))
  int n_drug = 100;
  std::vector<double> speeds{2.0, 3.0, 4.0, 5.0, 6.0, 7.0};  // m/s, > 0
  std::uint64_t seed = 1;
  // Building: drug centres uniform in volume in the shell of surface gaps
  // [shell_gap, shell_gap + shell_thickness] from the carrier, without overlaps; a constant pull
  // of pull_fraction x F_C (carrier-drug pull-off force 1.5 pi Gamma_cd R*) towards the carrier
  // centre on every drug not yet connected to the carrier (re-aimed every build_check_interval
  // steps). The carrier is frozen. Built when every drug is connected and the kinetic energy is
  // below ke_tolerance x n_drug x F_C delta_C (the work scale of one carrier-drug contact).
  double shell_gap = 0.2e-6;
  double shell_thickness = 3e-6;
  double pull_fraction = 0.005;
  double ke_tolerance = 1e-3;
  std::int64_t build_check_interval = 1000;
  std::int64_t build_max_steps = 400'000;
  // Impact: the wall (normal +z) lies wall_gap below the lowest point the shell can hold; the
  // unit moves along -z. A drug pressed between carrier and wall so far that its wall overlap
  // exceeds crush_fraction x r_drug is taken out of the simulation (counted as crushed and
  // detached): soft spheres cannot represent a particle ground between two bodies.
  double wall_gap = 0.2e-6;
  double crush_fraction = 0.25;
  // End of an impact: every impact_check_interval steps; once the carrier has rebounded (moves away
  // from the wall, +z, and no longer touches it), the run ends after stable_checks checks
  // in a row with the same set of attached drug. impact_max_steps caps it.
  std::int64_t impact_check_interval = 1000;
  int stable_checks = 3;
  std::int64_t impact_max_steps = 300'000;
  int polar_bins = 6;     // polar angle theta in [0, pi] from the impact direction, uniform in theta
  int azimuth_bins = 12;  // azimuth phi in [0, 2 pi) about it, from +x
  double dt = 0.0;  // 0: dt_fraction x the Rayleigh time
  double dt_fraction = 0.2;
  double skin = 0.0;
};

// The metrics of a unit at one moment.
struct UnitMetrics {
  int n_attached = 0;  // drug connected to the carrier through the contact graph
  int n_detached = 0;  // n_drug - n_attached (crushed and removed drug included)
  std::int64_t carrier_drug_contacts = 0;
  std::int64_t drug_drug_contacts = 0;
  // Attached drug with 0 (held only through other drug), 1, 2 and 3+ contacts with the carrier.
  std::array<int, 4> contact_points{0, 0, 0, 0};
  // [polar_bins x azimuth_bins], polar-major, by the direction of the drug centre from the carrier
  // centre relative to the impact direction (-z): attached drug, and the sum of the pull-off
  // forces F_C = 1.5 pi Gamma R* of each attached drug's carrier contacts (N).
  std::vector<double> drug_histogram;
  std::vector<double> force_histogram;
};

// JKR work of separation of one contact: the energy released from its zero-load equilibrium
// (a = a0, the zero-force point of the attached branch) to pull-off at delta = -delta_C, i.e.
// -jkr_energy(delta_eq). Zero for Gamma = 0.
double contact_work_of_separation(const PairMaterial& pm, const ContactScale& cs);

// Sum of contact_work_of_separation over the touching contacts (carrier-drug and drug-drug),
// each with its own pair material and R*.
struct AdhesionEnergy {
  double total_J = 0.0;
  double carrier_drug_J = 0.0;
  double drug_drug_J = 0.0;
};
AdhesionEnergy adhesion_energy(const World& w, std::span<const ContactInfo> contacts, int n_drug);

// eta = 0.5 m V^2 / E_adhesion (infinite for E_adhesion = 0 and V > 0).
double energy_ratio(double total_mass, double speed, double adhesion_energy_J);

struct ParticleState {
  std::int64_t step = 0;
  double time = 0.0;
  std::vector<Eigen::Vector3d> position;  // drug 0 .. n-1, then the carrier
  std::vector<Eigen::Vector3d> velocity;
};

struct AdhesiveUnit {
  std::vector<Eigen::Vector3d> drug_positions;  // carrier centre at the origin
  std::int64_t steps = 0;
  double kinetic_energy_J = 0.0;
  double ke_limit_J = 0.0;
  UnitMetrics metrics;
  AdhesionEnergy adhesion;
  double carrier_mass_kg = 0.0;
  double drug_mass_kg = 0.0;  // all drug
};

struct DispersionRun {
  double speed_m_s = 0.0;
  double impact_energy_J = 0.0;  // 0.5 (m_c + m_d) V^2
  double dispersion_ratio = 0.0;
  double energy_ratio = 0.0;
  int n_crushed = 0;  // taken out between carrier and wall (or leaving the domain)
  bool rebounded = false;
  bool settled = false;  // the end criterion was met before impact_max_steps
  double carrier_rebound_velocity_m_s = 0.0;  // carrier v_z at the end (> 0: away from the wall)
  double max_overlap_m = 0.0;
  std::int64_t steps = 0;
  UnitMetrics after;
  ParticleState state_before;
  ParticleState state_after;
};

struct DispersionResult {
  AdhesiveUnit unit;
  std::vector<DispersionRun> runs;
  double dt = 0.0;
  double wall_z_m = 0.0;
};

// Throws std::invalid_argument naming the item (no drug, a speed <= 0, bad species, ...).
void validate_dispersion(const DispersionDef& def);

// Progress: stage (0 building, 1 + k impact k), steps so far in it.
using DispersionProgress = std::function<void(int stage, std::int64_t step)>;

// Builds the unit once and shoots a copy of it at every speed. std::runtime_error when the
// build does not attach every drug and come to rest within build_max_steps.
DispersionResult run_dispersion(const DispersionDef& def, const DispersionProgress& progress = {});

// Metrics of the drug 0 .. n_drug-1 of a world whose carrier is `carrier_ids`, relative to
// carrier_centre; removed particles count as detached.
UnitMetrics measure_unit(const World& w, int n_drug, std::span<const int> carrier_ids,
                         const Eigen::Vector3d& carrier_centre, int polar_bins, int azimuth_bins);

}  // namespace admix::dem

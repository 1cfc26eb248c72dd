// SPDX-License-Identifier: MIT
// The wall-collision dispersion test (docs/methods/scenes_and_metrics.md#dispersion-test, Paper IV of the thesis):
// an adhesive unit (a carrier with drug particles stuck on it) is built by placing the drug at
// random (seeded) in a spherical shell around the carrier (outside its bounding sphere) and
// dragging it onto the carrier with a weak body force towards the carrier's centre (of mass)
// until every drug is attached and the kinetic energy is gone; the unit is then shot normally at a
// plane wall at a list of speeds. Per run: dispersion ratio (detached drug / total drug, detached
// = not connected to the carrier through the contact graph), energy ratio eta = E_impact / sum
// E_adhesion with E_impact = 0.5 (m_c + m_d) V^2 and E_adhesion the JKR work of separation of
// every carrier-drug and drug-drug contact from its own R*, the histogram of carrier contact
// points per attached drug, drug layers, the F_C distributions and spherical histograms of
// attached drug and of adhesion force, before and after (dispersion_metrics.hpp).
//
// The carrier is a sphere (the carrier species' radius) or a rigid multisphere body
// (DispersionDef::body, a template from a carrier set): frozen while the unit is built, then a
// free rigid body with the template's mass and inertia; its body frame is aligned with the world
// at the moment of impact (principal axis of largest moment along the impact direction), and the
// histograms are taken in the body frame, so "after" shows where on the carrier drug was lost.
#pragma once

#include "dem_micro/dem.hpp"
#include "dem_micro/scenes/carrier_body.hpp"
#include "dem_micro/scenes/dispersion_metrics.hpp"

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace admix::dem {

// A rigid multisphere carrier: sub-spheres in the body (principal) frame, centre of mass at the
// origin; mass and inertia from its template (mesh or union grid, never summed spheres).
using DispersionCarrier = CarrierBody;

// Radius of the smallest sphere about the centre of mass that holds every sub-sphere.
double bounding_radius(const DispersionCarrier& c);

struct DispersionDef {
  // Sphere carrier: radius, density, material, Gamma_cc. With `body` only the material and
  // Gamma_cc are used (the body's sub-spheres, mass and inertia replace radius and density).
  Species carrier{};
  std::optional<DispersionCarrier> body;
  Species drug{};     // radius, density, material, Gamma_dd
  std::optional<double> gamma_carrier_drug;  // Gamma_cd; default sqrt(Gamma_dd Gamma_cc)
  Material wall_material{};
  double wall_work_of_adhesion = 0.0;  // Gamma of the wall with itself (pairs: sqrt(Gamma_p Gamma_w))
  int n_drug = 100;
  std::vector<double> speeds{2.0, 3.0, 4.0, 5.0, 6.0, 7.0};  // m/s, > 0
  std::uint64_t seed = 1;
  // Building: drug centres uniform in volume in the shell of gaps [shell_gap, shell_gap +
  // shell_thickness] outside the carrier's bounding sphere (radius R_b: the sphere's radius, or
  // bounding_radius of the body), without overlaps; a constant pull of pull_fraction x F_C
  // (the reference carrier-drug pull-off force 1.5 pi Gamma_cd R*, R* from r_drug and R_b)
  // towards the carrier centre on every drug not yet connected to the carrier (re-aimed every
  // build_check_interval steps). The carrier is frozen. Built when every drug is connected and
  // the kinetic energy is below ke_tolerance x n_drug x F_C delta_C (the work scale of one
  // reference carrier-drug contact).
  double shell_gap = 0.2e-6;
  double shell_thickness = 3e-6;
  double pull_fraction = 0.005;
  double ke_tolerance = 1e-3;
  std::int64_t build_check_interval = 1000;
  std::int64_t build_max_steps = 400'000;
  // Impact: the wall (normal +z) lies wall_gap below the lowest point the shell can hold; the
  // unit moves along -z. A drug pressed between carrier and wall so far that its wall overlap
  // exceeds crush_fraction x r_drug, or the overlap of one of its contacts exceeds
  // crush_fraction x R* of that contact (ground between the carrier and drug on the wall; of two
  // drug the one nearer the wall), is taken out of the simulation (counted as crushed and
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
  int force_bins = 20;    // bins of the F_C distributions (equal in ln F)
  // Impacts at different speeds run concurrently on this many OpenMP threads (each one serial
  // world, a copy of the built unit, so results do not depend on it); 0: omp_get_max_threads().
  int threads = 1;
  double dt = 0.0;  // 0: dt_fraction x the Rayleigh time
  double dt_fraction = 0.2;
  double skin = 0.0;
  double watch_shell = -1.0;  // m; < 0: the engine's (WorldOptions::watch_shell)
};

struct ParticleState {
  std::int64_t step = 0;
  double time = 0.0;
  std::vector<Eigen::Vector3d> position;  // drug 0 .. n-1, then the carrier (sphere or sub-spheres)
  std::vector<Eigen::Vector3d> velocity;
  Eigen::Vector3d carrier_position = Eigen::Vector3d::Zero();  // centre (of mass)
  Eigen::Quaterniond carrier_orientation = Eigen::Quaterniond::Identity();  // body -> world (bodies)
};

// Site energies against the adhesion forces they produce (a body with site Gamma): on a
// contact with site k, Gamma = Gamma_cd sqrt(Gamma_k / Gamma_cc) (BodyDef), so
// ln F_C = ln(1.5 pi Gamma_cd / sqrt(Gamma_cc)) + ln(Gamma_k) / 2 + ln R*: a log-normal Gamma_k
// of geometric sd s gives F_C a geometric sd exp(sqrt(ln^2(s) / 4 + var ln R*)) when R* and the
// site are independent, and median 1.5 pi Gamma_cd sqrt(median Gamma_k / Gamma_cc) median R*.
struct SiteEnergyCheck {
  double input_median = 0.0;        // J/m^2, the distribution the sites were drawn from
  double input_geometric_sd = 1.0;
  LogStats sites;                   // over all sub-spheres (the realised draw)
  LogStats contacted;               // site Gamma over the carrier contacts (each contact once)
  LogStats r_star;                  // R* over the carrier contacts
  int distinct_sites = 0;           // sub-spheres touched by drug
  double predicted_median_N = 0.0;  // from the input distribution and the measured R* median
  double predicted_geometric_sd = 1.0;  // from the input sd and the measured var ln R*
  double measured_median_N = 0.0;
  double measured_geometric_sd = 1.0;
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
  double bounding_radius_m = 0.0;
  double build_wall_s = 0.0;
  std::optional<SiteEnergyCheck> site_energy;  // bodies with site Gamma
};

struct DispersionRun {
  double speed_m_s = 0.0;
  double impact_energy_J = 0.0;  // 0.5 (m_c + m_d) V^2
  double dispersion_ratio = 0.0;
  double energy_ratio = 0.0;
  int n_crushed = 0;  // drug taken out between carrier and wall (or leaving the domain)
  bool rebounded = false;
  bool settled = false;  // the end criterion was met before impact_max_steps
  double carrier_rebound_velocity_m_s = 0.0;  // carrier v_z at the end (> 0: away from the wall)
  Eigen::Vector3d momentum_before = Eigen::Vector3d::Zero();  // of carrier + drug, kg m/s
  Eigen::Vector3d carrier_omega_after = Eigen::Vector3d::Zero();  // rad/s, world frame
  double wall_s = 0.0;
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

// Throws std::invalid_argument naming the item (no drug, a speed <= 0, bad species, more drug
// than the placement shell holds, ...).
void validate_dispersion(const DispersionDef& def);

// About the most drug particles the placement shell can take without overlaps: random sequential
// addition saturates at a packing fraction of 0.3841 (Torquato, Uche and Stillinger 2006, Phys.
// Rev. E 74, 061308), here of the shell swept by the drug spheres, [R_in - r, R_out + r]. Thin
// shells are near the surface value (0.547 of the area) within 5 %. A load above it cannot be
// placed, however long the placement tries.
int shell_capacity(const DispersionDef& def);

// Progress: stage (0 building, 1 + k impact k), steps so far in it.
using DispersionProgress = std::function<void(int stage, std::int64_t step)>;

// Which speeds to shoot the built unit at (indices into DispersionDef::speeds; empty: all), and
// a call per finished run with the result so far (the unit, dt and wall_z_m complete, and of
// the runs only runs[speed]: others may be in flight), from worker threads, serialised: a sweep stores each run as it finishes and a resumed one
// shoots only the speeds left. The unit is built the same whichever speeds follow.
struct DispersionRuns {
  std::vector<std::size_t> speeds;
  std::function<void(std::size_t speed, const DispersionResult& partial)> finished;
};

// Builds the unit once and shoots a copy of it at every speed (or those of `runs`; the others
// stay default runs). std::runtime_error when the build does not attach every drug and come to
// rest within build_max_steps.
DispersionResult run_dispersion(const DispersionDef& def, const DispersionProgress& progress = {},
                                const DispersionRuns& runs = {});

}  // namespace admix::dem

// SPDX-License-Identifier: MIT
// The agglomerate builder (DESIGN.md §5): primaries placed at random in a sphere or a cube (or on
// a simple-cubic lattice in a sphere, the benchmark's anchor), pulled together by a weak
// centripetal body force, and relaxed until the kinetic energy has dissipated and size, packing
// fraction and coordination number are steady. The result is plain data (positions, radii, the
// primaries' species and the measured structure) that the impact scene and the HDF5 store reuse.
//
// Structure measures (metrics.hpp): radius of gyration R_g of the primary centres; packing
// fraction phi = N V_p / (4/3 pi R_e^3) with R_e = sqrt(5/3) R_g, the radius of the uniform ball
// whose centres have the same R_g (for a simple-cubic lattice in a ball this gives pi/6 up to the
// surface roughness); coordination number 2 C / N over the touching (attached) contacts.
#pragma once

#include "dem_micro/dem.hpp"

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace admix::dem {

enum class AgglomeratePlacement {
  RandomSphere,  // uniform, non-overlapping, in a ball
  RandomCube,    // uniform, non-overlapping, in a cube
  LatticeSphere  // simple-cubic lattice of spacing 2 r - lattice_overlap, centred on a cell centre
};

struct AgglomerateDef {
  Species primary{};  // radius, density, material, work of adhesion Gamma_ff
  AgglomeratePlacement placement = AgglomeratePlacement::RandomSphere;
  int n_primaries = 200;  // random placements (the lattice fills its sphere instead)
  // Random placements: the region is sized so that the primaries fill this fraction of it.
  double initial_packing_fraction = 0.1;
  // Lattice: radius of the sphere holding the lattice points, and the overlap of lattice
  // neighbours (spacing d - overlap; 10 nm is close to the JKR equilibrium overlap of 5 um primaries).
  double lattice_radius = 24.5e-6;
  double lattice_overlap = 10e-9;
  std::uint64_t seed = 1;
  // Centripetal pull: a constant force of this fraction of the pull-off force F_C = 1.5 pi Gamma R*
  // on every primary, towards the centroid, re-aimed every check. 0: no pull phase.
  double pull_fraction = 0.01;
  // Time step (0: dt_fraction x the Rayleigh time) and Verlet skin (0: the engine's default).
  double dt = 0.0;
  double dt_fraction = 0.2;
  double skin = 0.0;
  double watch_shell = -1.0;  // m; < 0: the engine's (WorldOptions::watch_shell)
  // Steadiness: every check_interval steps, R_g, phi and Z are compared with the previous check.
  // The pull phase ends when their relative changes are below steady_tolerance twice in a row.
  // Then the pull is removed and the agglomerate relaxes for relax_steps; with settle, it goes
  // on until, in addition, the kinetic energy is below ke_tolerance x F_C delta_C per primary
  // (the work scale of one contact). max_steps caps each of the two phases.
  std::int64_t check_interval = 2000;
  double steady_tolerance = 1e-3;
  double ke_tolerance = 1e-3;
  std::int64_t max_steps = 2'000'000;
  std::int64_t relax_steps = 4000;
  bool settle = true;  // false: exactly relax_steps (the benchmark's lattice)
};

struct Agglomerate {
  Species primary{};
  std::vector<Eigen::Vector3d> positions;  // centroid at the origin
  std::vector<double> radii;
  // Measured structure (DESIGN.md §5 and the JSON of `admix agglomerate`).
  int n_particles = 0;
  double radius_of_gyration_m = 0.0;
  double packing_fraction = 0.0;
  double coordination_number = 0.0;
  std::int64_t n_contacts = 0;
  double outer_radius_m = 0.0;  // max |x_i| + r_i about the centroid
  double kinetic_energy_J = 0.0;  // at the end of the build
  std::int64_t steps = 0;
  bool converged = true;  // false: a phase hit max_steps before becoming steady
  std::uint64_t seed = 0;
  std::string placement;  // "random_sphere", "random_cube", "lattice_sphere"
};

// Progress of a build: steps so far, the cap, and the current structure.
using AgglomerateProgress = std::function<void(std::int64_t step, std::int64_t max_steps, const Agglomerate& now)>;

// Throws std::invalid_argument for a bad definition (species checks, counts, fractions).
Agglomerate build_agglomerate(const AgglomerateDef& def, const AgglomerateProgress& progress = {});

// Structure of a set of primaries given their touching contact count.
void measure_structure(Agglomerate& a, std::int64_t n_contacts);

const char* placement_name(AgglomeratePlacement p);

// Checks a stored or loaded agglomerate before use: at least one primary, positive radii,
// finite positions, and no pair of primaries overlapping by more than max_overlap_fraction of
// the smaller radius. Throws std::invalid_argument naming the pair.
void validate_agglomerate(const Agglomerate& a, double max_overlap_fraction);

}  // namespace admix::dem

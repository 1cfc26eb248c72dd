// SPDX-License-Identifier: MIT
// The plain records a World is made from and reports a run with: its options (time step bounds,
// energy check, skin, threads, events), its definition (species, pairs, walls), the spheres and
// rigid bodies added to it, a contact event and the error that stops a run. They are what scenes
// and configs fill in and read back, with no engine state in them; world.hpp includes this, so
// its users need no other header.
#pragma once

#include "dem_micro/engine/species.hpp"
#include "dem_micro/engine/walls.hpp"

#include <Eigen/Geometry>

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace admix::dem {

// An axis-aligned box the particles must stay in.
struct Domain {
  Vec3 lo = Vec3::Constant(-1.0);
  Vec3 hi = Vec3::Constant(1.0);
  enum class Policy { Throw, Remove } policy = Policy::Throw;  // Remove: flag the particle removed, record it
};

// What the world does when an undriven run gains energy (World::energy_creation).
enum class EnergyCheck { Off, Warn, Fail };

struct WorldOptions {
  // Time step: dt > 0 is taken as given; 0 = the smallest of three bounds (World::dt_bounds):
  //   rayleigh         dt_fraction x the Rayleigh time of the smallest species (Thornton's
  //                    elastic bound; it ignores adhesion and speed);
  //   adhesive_stroke  v dt <= stroke_fraction x delta_C, the smallest break range (JKR: delta_C)
  //                    of an adhesive species or wall pair, so an attached contact is crossed from touch
  //                    to pull-off in several steps (at 0.2 of the Rayleigh time and 1-3 m/s one
  //                    step skips the attached branch and an undamped pair rebounds with e > 1);
  //   hertz_contact    dt <= contact_fraction x the shortest Hertz contact time of a species or
  //                    wall pair at v, 2.87 (m*^2 / (R* E*^2 v))^(1/5) (Johnson 1985, §11.4), and
  //                    x the contact time pi sqrt(m*/k_n) of a linear spring-dashpot pair (any v).
  // v is max_relative_speed, or when that is 0 the largest relative speed of the initial state:
  // the diagonal of the box spanned by the velocities of the particles added so far (and zero,
  // for targets at rest), or a particle's speed plus the fastest wall surface. Until the first
  // step the time step follows the particles added; a scene that reads dt() earlier, or gives
  // its particles their speed later (set_velocity), sets max_relative_speed. The fractions
  // come from the error table in BENCHMARKS.md ("Time step against error and cost").
  // A given dt at or above the Rayleigh time is an error.
  double dt = 0.0;                  // s
  double dt_fraction = 0.2;         // of the Rayleigh time, in (0, 1)
  double max_relative_speed = 0.0;  // m/s, >= 0; 0 = from the initial state
  double stroke_fraction = 0.5;     // of delta_C per step at max_relative_speed, > 0
  double contact_fraction = 0.05;   // of the Hertz contact time at max_relative_speed, > 0
  // Energy creation: every energy_check_interval steps of a run with no drive (no gravity, no
  // moving wall, no body force), the total energy KE + contact_potential_energy() is compared
  // with the one measured at the first check after the last outside change (a setter, an added
  // particle, a loaded state). A rise above energy_tolerance x (|KE| + |U|) of that reference is
  // recorded (World::energy_creation); with Fail it also stops the run (SimulationError).
  EnergyCheck energy_check = EnergyCheck::Warn;
  double energy_tolerance = 1e-3;
  std::int64_t energy_check_interval = 1000;
  double skin = 0.0;                // m; 0 = automatic (0.4 R_min, at least twice the largest break range); must
                                    // exceed every pair's break range (ContactScale::break_gap; JKR: delta_C)
  // m; pairs whose gap at a rebuild is in [skin, skin + watch_shell) are watched with their own
  // gap, so the list is rebuilt only when one of them may close or displacements exceed the whole
  // watch distance (world_step.cpp, stage_detect); < 0 = automatic (3 x skin, at most
  // R_min - skin), 0 = none.
  double watch_shell = -1.0;
  double max_overlap_fraction = 0.5;  // delta > this x R* stops the run (runaway overlap)
  std::optional<Vec3> gravity;      // m/s^2; none unless a scene asks
  std::optional<Domain> domain;     // none: unbounded
  int threads = 1;                  // OpenMP threads for large scenes; 0 = omp_get_max_threads()
  // Below this the serial path runs (no OpenMP overhead): two threads give 1.35x on the 1260
  // particles of configs/mix/couette_small.toml (BENCHMARKS.md, "couette_small on two threads").
  std::size_t parallel_min_particles = 1000;
  // Contact begin/end events (World::events): off unless a scene counts collisions. With
  // event_species non-empty only pairs with at least one particle of a listed species (a body's
  // sub-spheres have the body's species) and wall contacts of such particles are recorded.
  bool contact_events = false;
  std::vector<int> event_species;
};

struct WorldDef {
  std::vector<Species> species;
  std::vector<PairOverride> pairs;
  std::vector<WallDef> walls;
  WorldOptions options{};
};

struct SphereDef {
  int species = 0;
  Vec3 position = Vec3::Zero();
  Vec3 velocity = Vec3::Zero();
  Vec3 omega = Vec3::Zero();
  bool frozen = false;  // fixed in space (infinite mass for contacts), never integrated
};

// A rigid multisphere body (docs/methods/engine.md#integration, §4): the sub-spheres are particles of the
// world (ids first .. first + count - 1) that carry contacts with their own radius, so R* and
// adhesion follow the local curvature, and a fine touching two or three sub-spheres has two or
// three contacts. The body integrates as one rigid body (rigid_body.hpp: NO_SQUISH splitting);
// m* of a contact with a sub-sphere uses the body's mass. Sub-spheres of one body never contact
// each other. Mass and inertia come from the template (mesh or union grid, never summed spheres).
struct BodyDef {
  int species = 0;                   // material (E, nu, e, mu, Gamma); the species radius and density are not used
  std::vector<Vec3> offsets;         // sub-sphere centres in the body (principal) frame, m
  std::vector<double> radii;         // sub-sphere radii, m, > 0
  // Optional per sub-sphere ("site") work of adhesion Gamma_k of the body's surface, J/m^2. It
  // replaces the species' own Gamma_bb in every pair with this site: Gamma_k,j = Gamma_bj
  // sqrt(Gamma_k / Gamma_bb), which is sqrt(Gamma_k Gamma_jj) under the default combining rule and
  // scales an explicit pair value by the same factor; it needs Gamma_bb > 0. Empty: the species' value.
  std::vector<double> site_work_of_adhesion;
  double mass = 0.0;                         // kg, > 0
  Vec3 principal_inertia = Vec3::Zero();     // body-frame diagonal, kg m^2, > 0
  Vec3 position = Vec3::Zero();              // centre of mass, m
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // body -> space
  Vec3 velocity = Vec3::Zero();
  Vec3 omega = Vec3::Zero();                 // space frame, rad/s
  bool frozen = false;                       // fixed in space (infinite mass for contacts), never integrated
  // Bodies with the same shape id (>= 0) share one template: their sub-sphere radii, site energies,
  // mass and inertia must be equal (checked), and the contact models of a template sub-sphere
  // (with every species and wall) are derived once for all of them, so hundreds of carriers of
  // one shape cost no more models than one. -1: a shape of its own.
  int shape = -1;
};

// A contact that began (surfaces touched, history.touching false -> true) or ended (pull-off,
// true -> false) in a step. normal_speed is the approach speed (v_i - v_j) . n at the step's
// half-step velocities, n from i to j (> 0: closing); for a wall event j = -1 - wall index and
// v_j is the wall's surface velocity.
struct ContactEvent {
  std::int64_t step = 0;
  int i = 0;
  int j = 0;
  bool begin = true;
  double normal_speed = 0.0;
};

// A stopped run: which check, which step, which particles and contact (-1 where none).
class SimulationError : public std::runtime_error {
 public:
  enum class Kind { NonFinite, RunawayOverlap, LeftDomain, EnergyCreated };
  SimulationError(Kind kind, std::int64_t step, int particle_i, int particle_j, int contact, const std::string& what)
      : std::runtime_error(what), kind_(kind), step_(step), i_(particle_i), j_(particle_j), contact_(contact) {}
  [[nodiscard]] Kind kind() const { return kind_; }
  [[nodiscard]] std::int64_t step() const { return step_; }
  [[nodiscard]] int particle_i() const { return i_; }
  [[nodiscard]] int particle_j() const { return j_; }
  [[nodiscard]] int contact() const { return contact_; }

 private:
  Kind kind_;
  std::int64_t step_;
  int i_;
  int j_;
  int contact_;
};

}  // namespace admix::dem

// SPDX-License-Identifier: MIT
// The DEM world: species, spheres in structure-of-arrays storage, walls, the Verlet list and the
// time step (docs/methods/contact.md). A step is four named stages sharing one explicit StepContext:
//   detect          rebuilds the hierarchical-grid list once a pair not in it may touch: the
//                   displacements since the build (measured in the drift) exceed the skin, and a
//                   watched pair's own gap or the skin + watch shell; NaN and domain checks
//   contact_forces  the pair law (contact_law.hpp) on every listed pair
//   reduce          pair results summed onto particles in ascending pair order, walls, body forces
//   integrate       velocity Verlet (half kick, drift / half kick); spheres use I = 2/5 m R^2
// The sum order is fixed by the list, not by the threads, so a run gives the same bits for any
// thread count, serial or OpenMP. Particle ids are indices, stable for the life of the world
// (a particle that leaves a bounded domain is flagged removed, never renumbered).
#pragma once

#include "dem_micro/contact/contact_law.hpp"
#include "dem_micro/engine/neighbor_list.hpp"
#include "dem_micro/engine/rigid_body.hpp"
#include "dem_micro/engine/species.hpp"
#include "dem_micro/engine/walls.hpp"

#include <algorithm>
#include <cstdint>
#include <exception>
#include <limits>
#include <optional>
#include <span>
#include <unordered_map>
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

// Which bound set the time step (World::dt_bound; docs/methods/engine.md#time-step).
enum class DtBound { Given, Rayleigh, AdhesiveStroke, HertzContact };
// "given", "rayleigh", "adhesive_stroke", "hertz_contact" (the names of the summaries and JSON).
const char* dt_bound_name(DtBound b);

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

// A listed particle pair as the last force evaluation saw it.
struct ContactInfo {
  int i = 0;
  int j = 0;
  bool touching = false;          // attached (JKR: from touch until delta <= -delta_C)
  double overlap = 0.0;           // delta, m (negative: stretched adhesive neck)
  Vec3 force_on_i = Vec3::Zero(); // N; j receives the negative
  double contact_radius = 0.0;    // a, m
};

struct WallContactInfo {
  int wall = 0;
  int particle = 0;
  double overlap = 0.0;
  Vec3 force_on_particle = Vec3::Zero();
};

struct RemovedParticle {
  int id = 0;
  std::int64_t step = 0;
  Vec3 position = Vec3::Zero();
};

// The bounds of World::dt_bounds, s (infinity: no such bound, e.g. no adhesive pair or v = 0).
struct DtBounds {
  double rayleigh = 0.0;         // dt_fraction x the Rayleigh time
  double adhesive_stroke = 0.0;  // stroke_fraction x delta_C / v
  double hertz_contact = 0.0;    // contact_fraction x the Hertz contact time at v
  double speed = 0.0;            // v, m/s
  double delta_C = 0.0;          // the smallest adhesive break distance, m (infinity: none)
};

// Energy created by an undriven run (WorldOptions::energy_check): the first check that saw it.
struct EnergyCreation {
  std::int64_t checks = 0;     // checks that saw a rise (0: none)
  std::int64_t step = -1;      // step count at the first of them
  double reference_J = 0.0;    // total energy of its reference
  double energy_J = 0.0;       // total energy then
  double scale_J = 0.0;        // |KE| + |U| of the reference
  [[nodiscard]] double relative_rise() const { return scale_J > 0.0 ? (energy_J - reference_J) / scale_J : 0.0; }
};

struct WorldStats {
  std::int64_t steps = 0;
  std::int64_t rebuilds = 0;
  double particle_steps = 0.0;  // sum over steps of the particles in the simulation
  double seconds = 0.0;         // wall time inside step()/run()
  [[nodiscard]] double particle_steps_per_second() const { return seconds > 0.0 ? particle_steps / seconds : 0.0; }
};

// Everything the stages of one step share (no globals).
struct StepContext {
  double dt = 0.0;
  double time = 0.0;         // time at the end of the step
  std::int64_t step = 0;     // index of the step being taken (0-based)
  bool parallel = false;
  int threads = 1;
  double max_overlap = 0.0;  // over pairs and walls, this step
  double max_displacement2 = 0.0;  // largest squared displacement since the last rebuild (from the drift)
  double displacement_box2 = 0.0;  // squared diagonal of the box spanned by those displacements
  double displacement2_sum = 0.0;  // their sum: non-finite exactly when a position is
};

struct KickArrays;  // world_step.cpp

class World {
 public:
  explicit World(WorldDef def);

  // ---- particles ----
  int add_sphere(const SphereDef& s);
  [[nodiscard]] std::size_t n_particles() const { return x_.size(); }
  [[nodiscard]] std::size_t n_active() const { return n_particles() - removed_.size(); }
  [[nodiscard]] const Vec3& position(int id) const { return x_[u(id)]; }
  [[nodiscard]] const Vec3& velocity(int id) const { return v_[u(id)]; }
  [[nodiscard]] const Vec3& omega(int id) const { return w_[u(id)]; }
  [[nodiscard]] const Vec3& force(int id) const { return f_[u(id)]; }
  [[nodiscard]] const Vec3& torque(int id) const { return t_[u(id)]; }
  [[nodiscard]] double radius(int id) const { return r_[u(id)]; }
  [[nodiscard]] double mass(int id) const { return m_[u(id)]; }
  [[nodiscard]] int species_of(int id) const { return sp_[u(id)]; }
  [[nodiscard]] bool is_frozen(int id) const { return (flags_[u(id)] & kFrozen) != 0; }
  [[nodiscard]] bool is_removed(int id) const { return (flags_[u(id)] & kRemoved) != 0; }
  [[nodiscard]] std::span<const Vec3> positions() const { return x_; }
  [[nodiscard]] std::span<const Vec3> velocities() const { return v_; }
  [[nodiscard]] std::span<const Vec3> omegas() const { return w_; }
  [[nodiscard]] std::span<const double> radii() const { return r_; }
  void set_position(int id, const Vec3& x);  // forces a list rebuild
  void set_velocity(int id, const Vec3& v);
  void set_omega(int id, const Vec3& w);
  void set_frozen(int id, bool frozen);      // freezing zeroes the velocities
  void set_external_force(int id, const Vec3& f);  // a constant body force on one particle
  [[nodiscard]] const std::vector<RemovedParticle>& removed() const { return removed_; }

  // ---- rigid multisphere bodies ----
  // Adds the body and its sub-spheres (ids are returned by body_first / body_size); throws
  // std::invalid_argument naming the body and the sub-sphere for bad input.
  int add_body(const BodyDef& b);
  [[nodiscard]] std::size_t n_bodies() const { return bodies_.size(); }
  [[nodiscard]] int body_of(int id) const { return body_of_[u(id)]; }  // -1: a free sphere
  [[nodiscard]] int body_first(int body) const { return bodies_[u(body)].first; }
  [[nodiscard]] int body_size(int body) const { return bodies_[u(body)].count; }
  [[nodiscard]] const RigidBodyState& body_state(int body) const { return bodies_[u(body)].state; }
  [[nodiscard]] bool body_frozen(int body) const { return bodies_[u(body)].frozen; }
  [[nodiscard]] bool body_removed(int body) const { return bodies_[u(body)].removed; }
  [[nodiscard]] Vec3 body_omega(int body) const;
  // Force and torque (about the centre of mass) on the body from the last force evaluation.
  [[nodiscard]] const BodyWrench& body_wrench(int body) const { return bodies_[u(body)].wrench; }
  // Moves a body rigidly (forces a list rebuild); velocities of a frozen body stay zero.
  void set_body_pose(int body, const Vec3& position, const Eigen::Quaterniond& orientation);
  void set_body_velocity(int body, const Vec3& velocity, const Vec3& omega);
  // Freezes (velocities zeroed, infinite mass for contacts) or frees a body; contact history is
  // kept, the contact models (m*) are re-derived at the forced rebuild.
  void set_body_frozen(int body, bool frozen);

  // ---- time ----
  // The time step (WorldOptions::dt): reading it marks it read, and a particle added later that
  // would change it is then an error (std::logic_error) instead of a silent change.
  [[nodiscard]] double dt() const {
    dt_read_ = true;
    return dt_;
  }
  [[nodiscard]] DtBound dt_bound() const { return dt_bound_; }
  [[nodiscard]] const DtBounds& dt_bounds() const { return dt_bounds_; }
  [[nodiscard]] const EnergyCreation& energy_creation() const { return energy_created_; }
  [[nodiscard]] double rayleigh_time() const { return dt_rayleigh_; }
  [[nodiscard]] double time() const { return time_; }
  [[nodiscard]] std::int64_t step_count() const { return step_; }
  [[nodiscard]] double skin() const { return skin_; }
  [[nodiscard]] double watch_shell() const { return shell_; }
  void step();
  void run(std::int64_t n_steps);
  // Forces, torques and contact observables at the current state, without a step (for the
  // initial state or a quasi-static driver). It is one evaluation of the law: the tangential
  // springs advance by v_t dt as in a step.
  void evaluate_forces();
  // Checkpoints (world_checkpoint.cpp): the whole dynamic state as bytes, and back into a world
  // built again from the same definition and particles (checked by counts; std::invalid_argument
  // for a foreign or truncated state). A restored world continues with the same bits.
  [[nodiscard]] std::vector<std::uint8_t> save_state() const;
  void load_state(std::span<const std::uint8_t> bytes);
  // Rebuild the neighbour list at the next detect stage (history is carried; results do not change).
  void request_rebuild() { list_dirty_ = true; }

  // ---- observables ----
  [[nodiscard]] double kinetic_energy_translational() const;
  [[nodiscard]] double kinetic_energy_rotational() const;
  // Sum of contact_energy over attached pair and wall contacts (elastic + surface energy of each
  // pair's law, zero at break).
  [[nodiscard]] double contact_potential_energy() const;
  [[nodiscard]] Vec3 linear_momentum() const;
  [[nodiscard]] Vec3 angular_momentum(const Vec3& origin = Vec3::Zero()) const;
  [[nodiscard]] std::vector<ContactInfo> contacts(bool touching_only = true) const;
  [[nodiscard]] std::vector<WallContactInfo> wall_contacts() const;
  [[nodiscard]] std::size_t n_touching() const;
  [[nodiscard]] double max_overlap() const { return max_overlap_step_; }   // last step
  [[nodiscard]] double max_overlap_peak() const { return max_overlap_peak_; }  // since reset
  void reset_max_overlap_peak() { max_overlap_peak_ = 0.0; }
  [[nodiscard]] const WorldStats& stats() const { return stats_; }
  // Events since the last clear_events() (WorldOptions::contact_events), in step order and,
  // within a step, pairs in list order then walls by particle: the same for any thread count.
  [[nodiscard]] const std::vector<ContactEvent>& events() const { return events_; }
  void clear_events() { events_.clear(); }
  // Work done on the particles by each wall since the start, J: the time integral of
  // F_p . v_wall(contact point) + M_roll . omega_wall over its contacts (the drive of a moving
  // wall; zero for a wall at rest).
  [[nodiscard]] const std::vector<double>& wall_work() const { return wall_work_; }

  // ---- definitions and internals (tests, scenes) ----
  [[nodiscard]] const std::vector<Species>& species() const { return def_.species; }
  [[nodiscard]] const WorldDef& definition() const { return def_; }
  [[nodiscard]] PairMaterial pair_material(int id_i, int id_j) const;
  [[nodiscard]] ContactScale contact_scale(int id_i, int id_j) const;
  // The JKR scales (F_C, delta_C, a0) of the pair's material and R*, whatever its law: the units
  // the scenes measure adhesive agglomerates in.
  [[nodiscard]] JkrScale jkr_scale(int id_i, int id_j) const {
    return make_jkr_scale(pair_material(id_i, id_j), contact_scale(id_i, id_j).R_star);
  }
  [[nodiscard]] WallState wall_state_now(int wall) const { return wall_now_[u(wall)]; }
  [[nodiscard]] const NeighborList& neighbor_list() const { return list_; }
  [[nodiscard]] bool uses_parallel_path() const;

 private:
  struct PairModel {
    PairMaterial pm{};
    ContactScale cs{};
  };
  struct Body {
    RigidBodyState state;
    std::vector<Vec3> offsets;
    int species = 0;
    int first = 0;
    int count = 0;
    bool frozen = false;
    bool removed = false;
    BodyWrench wrench;
  };
  static std::size_t u(int id) { return static_cast<std::size_t>(id); }
  [[nodiscard]] bool tracks_species(int species) const {
    if (!def_.options.contact_events) return false;
    const auto& es = def_.options.event_species;
    return es.empty() || std::find(es.begin(), es.end(), species) != es.end();
  }
  // Index into models_ of the pair (i, j): species pairs by (species, frozen flags); pairs with a
  // sub-sphere are derived on first use and cached (model_cache_), since R*, m* and Gamma vary.
  [[nodiscard]] std::size_t model_index(std::size_t i, std::size_t j);
  [[nodiscard]] std::size_t species_model_index(std::size_t i, std::size_t j) const;
  [[nodiscard]] PairModel make_pair_model(std::size_t i, std::size_t j) const;
  [[nodiscard]] const PairModel& model_of_pair(std::size_t k) const { return models_[u(pair_model_[k])]; }
  [[nodiscard]] const PairModel& wall_model(std::size_t wall, std::size_t p) const {
    return wall_models_[u(wall_row_[p]) * def_.walls.size() + wall];
  }
  // Displacements since the last list build, for the rebuild test of stage_detect.
  struct Displacements {
    double max2 = 0.0;
    double sum2 = 0.0;
    double lo[3] = {kInf, kInf, kInf};
    double hi[3] = {-kInf, -kInf, -kInf};
    void add(const Vec3& d) {
      const double d2 = d.squaredNorm();
      max2 = d2 > max2 ? d2 : max2;
      sum2 += d2;
      for (int a = 0; a < 3; ++a) {
        lo[a] = d[a] < lo[a] ? d[a] : lo[a];
        hi[a] = d[a] > hi[a] ? d[a] : hi[a];
      }
    }
    void merge(const Displacements& o) {
      max2 = o.max2 > max2 ? o.max2 : max2;
      sum2 += o.sum2;
      for (int a = 0; a < 3; ++a) {
        lo[a] = o.lo[a] < lo[a] ? o.lo[a] : lo[a];
        hi[a] = o.hi[a] > hi[a] ? o.hi[a] : hi[a];
      }
    }
    // Squared diagonal of the box the displacements span (infinite when there are none).
    [[nodiscard]] double box2() const {
      double b = 0.0;
      for (int a = 0; a < 3; ++a) b += (hi[a] - lo[a]) * (hi[a] - lo[a]);
      return b;
    }
    static constexpr double kInf = std::numeric_limits<double>::infinity();
  };
  // What one range of the threaded step collects (pair events in the pair loop, the rest in the
  // reduce), in pair and particle order; aligned so that two ranges' vectors never share a cache line.
  struct alignas(64) ThreadScratch {
    struct Walls {
      std::vector<std::vector<ContactEvent>> events;  // per wall
      std::vector<std::vector<int>> powered;          // per wall: particles whose wall power is nonzero
    };
    std::vector<ContactEvent> pair_events;
    Walls walls;       // of the particles that are not late (in the region)
    Walls late_walls;  // of the late ones (after it)
    std::size_t bad_pair = 0;    // the lowest bad pair of the range (the list size: none)
    double max_delta = 0.0;      // the largest overlap of its pairs and wall contacts
    std::exception_ptr error;    // the first error of its particles (walls), at particle error_at
    std::size_t error_at = 0;
  };
  // Sub-sphere x, v, w from the body state; their displacements go to `moved` when given.
  void place_members(Body& b, Displacements* moved = nullptr);
  void stage_reduce_bodies(StepContext& ctx);
  // First half step of every free body, then the sub-spheres' positions and the predicted
  // velocities the dashpots see (from the body's v + dt/2 F/M, L + dt/2 tau, as for a sphere).
  void integrate_bodies_first(StepContext& ctx, Displacements& moved);
  void integrate_bodies_second(const StepContext& ctx);
  void remove_body(std::size_t body, const StepContext& ctx);

  // Time step (world.cpp): the bounds at the current expected speed; the speed box grows with
  // each particle added until the first step (then the step is fixed).
  void choose_time_step();
  void note_initial_velocity(const Vec3& v);
  // Energy check (world.cpp): called by run() every energy_check_interval steps.
  void check_energy();
  void note_outside_change() { energy_reference_valid_ = false; }
  [[nodiscard]] bool driven() const;
  [[nodiscard]] std::int64_t steps_to_energy_check() const;

  void run_piece(std::int64_t n_steps);
  StepContext make_context() const;
  void stage_detect(StepContext& ctx);
  [[nodiscard]] bool list_still_valid(const StepContext& ctx) const;
  void stage_contact_forces(StepContext& ctx);
  void size_pair_scratch();
  // The pair loop, for one law (contact_laws.hpp) and one reduction (serial sums over the whole
  // list, or range `range` of plan_ with sums in place and stored wrenches for the threaded path),
  // world_pair_loop.cpp.
  template <class Law, class Reduction>
  void pair_forces(StepContext& ctx, std::size_t range);
  // The same loop compiled for AVX2 (x86-64, chosen at run time; the same bits, world_pair_loop.cpp).
  template <class Law, class Reduction>
  void pair_forces_avx2(StepContext& ctx, std::size_t range);
  template <class Law, class Reduction>
  void pair_forces_body(StepContext& ctx, std::size_t range);
  template <class Reduction>
  void dispatch_pair_loop(StepContext& ctx, std::size_t range);
  // The threaded pair loop of one range (called inside forces_parallel's region).
  void pair_range(StepContext& ctx, std::size_t range);
  void stage_reduce(StepContext& ctx);
  void stage_forces(StepContext& ctx, bool advance);
  // What the threaded step does after the forces of a step, in the same parallel region.
  enum class Kicks { None, Second, SecondFirstDrift };
  // The threaded step's force evaluation (world_threads.cpp): pair loop, reduce and, where asked,
  // the second half kick (and the next step's first half kick and drift, with its displacements
  // in `next`) in one parallel region; contact events and wall work as after_forces.
  void forces_parallel(StepContext& ctx, Kicks kicks, bool advance, StepContext* next);
  // The kicks of the particles of [lo, hi) that are not late (skip_late) or of the late ones
  // listed in `ids` (world_step.cpp); returns the running sum of the new velocities.
  double kick_particles(const std::size_t* ids, std::size_t lo, std::size_t hi, Kicks kicks, const StepContext& ctx,
                        double dt_next, Displacements& moved);
  void stage_integrate_first(StepContext& ctx);
  void stage_integrate_second(const StepContext& ctx);
  void stage_kick_kick_drift(const StepContext& ctx, StepContext& next);
  void kick_drift(std::size_t p, double h, double dt, Displacements& moved);
  KickArrays kick_arrays();  // the particle arrays as plain pointers (world_step.cpp)
  void size_predicted();
  static void set_displacements(StepContext& ctx, const Displacements& moved);
  [[noreturn]] void throw_velocity_error(const StepContext& ctx) const;
  void rebuild(StepContext& ctx);
  // The contact model of each listed pair and the law the pair loop is compiled for (after a
  // rebuild and after a restore).
  void assign_pair_models();
  // The wall contacts of particle p, for the walls within its reach (world_walls.cpp).
  void wall_forces(std::size_t p, StepContext& ctx, double& max_delta);
  void wall_contact(std::size_t p, std::size_t wi, StepContext& ctx, double& max_delta);
  // Which walls each particle can reach before the next rebuild, from the positions x_ref the
  // displacements are measured from (x_build_), and the per-step test that they still hold.
  void make_wall_reach(std::span<const Vec3> x_ref);
  void check_wall_reach(const StepContext& ctx);
  // After a force evaluation: contact events (pairs, walls) and, when time advanced, the work of
  // the moving walls. Nothing runs unless events are on or a wall moves.
  void after_forces(const StepContext& ctx, bool advance) {
    if (ctx.parallel) return;  // forces_parallel recorded the events and the wall work
    if (def_.options.contact_events) record_pair_events(ctx);
    if (def_.options.contact_events || (moving_walls_ && advance)) record_wall_events_and_work(ctx, advance);
  }
  void record_pair_events(const StepContext& ctx);
  void collect_pair_events(std::size_t kb, std::size_t ke, const StepContext& ctx, std::vector<ContactEvent>& out);
  void record_wall_events_and_work(const StepContext& ctx, bool advance);
  // The begin or end event of particle p's contact with wall wi (world_walls.cpp).
  ContactEvent wall_event(std::size_t p, std::size_t wi, std::int64_t step, bool begin) const;
  void size_wall_touch_prev();
  // The parallel reduce of particles [lo, hi), one range of plan_ (world_threads.cpp), and the wall
  // work summed from what the ranges collected.
  // With `ids` null the particles of [lo, hi) that are not late, else the late ones ids[lo..hi).
  void reduce_range(const std::size_t* ids, std::size_t lo, std::size_t hi, StepContext& ctx, ThreadScratch& s,
                    ThreadScratch::Walls& out);
  void add_wall_work_parallel(const StepContext& ctx);
  // Forces evaluated outside a step (initial state, evaluate_forces) see the velocities of now.
  void current_velocities_as_predicted();
  [[noreturn]] void throw_pair_error(std::size_t k, const StepContext& ctx) const;

  WorldDef def_;
  double dt_ = 0.0;
  double dt_rayleigh_ = 0.0;
  DtBound dt_bound_ = DtBound::Rayleigh;
  DtBounds dt_bounds_{};
  bool dt_fixed_ = false;         // set at the first step or force evaluation
  mutable bool dt_read_ = false;  // dt() was called
  Vec3 v_lo_ = Vec3::Zero();      // box of the initial velocities (it holds zero: targets at rest)
  Vec3 v_hi_ = Vec3::Zero();
  double v_max_ = 0.0;            // largest initial particle speed
  double wall_speed_max_ = 0.0;   // fastest wall surface over its motion, m/s
  double delta_c_adhesive_ = 0.0; // smallest break range > 0 of the species and wall pairs (inf: none)
  double hertz_time_unit_ = 0.0;  // shortest Hertz-type contact time at 1 m/s: t_H(v) = this x v^(-1/5) (inf: none)
  double linear_time_ = 0.0;      // shortest linear spring-dashpot contact time pi sqrt(m*/k_n) (inf: none)
  bool energy_reference_valid_ = false;
  double energy_reference_ = 0.0;
  double energy_scale_ = 0.0;
  std::int64_t energy_last_check_ = 0;
  EnergyCreation energy_created_{};
  double skin_ = 0.0;
  double shell_ = 0.0;
  int threads_ = 1;
  double time_ = 0.0;
  std::int64_t step_ = 0;
  bool forces_valid_ = false;
  bool list_dirty_ = true;

  std::vector<PairModel> models_;       // by model_index: species pairs first, then cached sub-sphere pairs
  std::unordered_map<std::uint64_t, int> model_cache_;  // (kind_i, kind_j) -> models_ index
  std::vector<PairModel> wall_models_;  // by wall_row * n_walls + wall (rows: species, then sub-spheres)
  std::vector<int> wall_row_;           // per particle: its species, or n_species + sub-sphere ordinal
  std::vector<WallState> wall_now_;

  // Structure of arrays (hot fields first).
  std::vector<Vec3> x_, v_, w_, f_, t_;
  std::vector<double> r_, inv_m_, inv_i_, m_;
  std::vector<int> sp_;
  std::vector<std::uint8_t> flags_;
  std::vector<Vec3> vp_, wp_;  // predicted v(t+dt), w(t+dt) for the dashpots (world_step.cpp)
  std::vector<Vec3> x_build_;
  std::vector<Vec3> f_ext_;  // empty unless a body force was set

  NeighborList list_;
  // Per pair: results of the last evaluation (tensile/overlap for observables; per-pair wrenches
  // for the deterministic parallel reduction).
  std::vector<int> pair_model_;
  ContactLawKind pair_law_ = ContactLawKind::Jkr;  // the law of every listed pair, unless mixed
  bool pair_laws_mixed_ = false;
  std::vector<Vec3> pair_f_, pair_ti_, pair_tj_;
  std::vector<double> pair_delta_;
  // Between the two stages of the pair loop (world_pair_loop.cpp): state, normal, elastic force.
  std::vector<std::uint8_t> pair_state_;
  std::vector<Vec3> pair_n_;
  std::vector<double> pair_fne_;
  // Per wall and particle (dense: walls are few).
  std::vector<std::vector<ContactHistory>> wall_hist_;
  std::vector<std::vector<Vec3>> wall_f_;
  std::vector<std::vector<double>> wall_delta_;
  std::vector<std::vector<double>> wall_power_;  // F_p . v_wall + M_roll . omega_wall (moving walls only)
  // The reach of the walls (make_wall_reach): per particle a bit per wall it may touch before the
  // next rebuild, per wall those particles in ascending order, the wall's point and direction
  // they were found with and the largest distance of a particle from that point. Walls in
  // wall_reach_all_ are tested on every particle (beyond kReachWalls walls, all of them).
  struct WallReachRef {
    Vec3 point = Vec3::Zero();
    Vec3 direction = Vec3::UnitZ();
    double extent = 0.0;
  };
  static constexpr std::size_t kReachWalls = 32;
  std::vector<std::uint32_t> wall_reach_;
  std::vector<std::vector<int>> wall_reach_list_;
  std::vector<WallReachRef> wall_reach_ref_;
  std::uint32_t wall_reach_all_ = 0;
  double wall_reach_margin_ = 0.0;

  std::vector<Body> bodies_;
  std::vector<int> body_of_;            // per particle, -1 for a free sphere
  std::vector<int> member_ordinal_;     // per particle, its index among all sub-spheres (-1: free sphere)
  std::vector<double> member_gamma_;    // per sub-sphere ordinal: site Gamma (NaN: the species' value)
  std::vector<int> member_kind_;        // per sub-sphere ordinal: its template sub-sphere (shared by one shape)
  struct ShapeKinds {
    int body = 0;        // the first body of the shape (the template the others are checked against)
    int first_kind = 0;  // member kinds first_kind .. first_kind + count - 1
  };
  std::unordered_map<int, ShapeKinds> shape_kinds_;
  std::size_t n_member_kinds_ = 0;
  std::size_t n_members_ = 0;

  // Contact events and wall work (WorldOptions::contact_events; moving walls).
  std::vector<std::uint8_t> track_;           // per particle: its events are recorded
  std::vector<std::uint8_t> pair_touch_prev_; // per listed pair: touching after the last evaluation
  std::vector<std::vector<std::uint8_t>> wall_touch_prev_;  // per wall and particle
  std::vector<ContactEvent> events_;
  std::vector<double> wall_work_;
  // Per range of the threaded step: its pair events (in pair order) and, per wall, its events
  // and its particles with a nonzero wall power (in particle order); merged in range order.
  std::vector<ThreadScratch> scratch_;
  std::size_t scratch_used_ = 0;  // ranges of the last parallel reduce
  // The split of the threaded step (world_threads.cpp, plan_threads), made again after each rebuild:
  // range r holds particles [first[r], first[r+1]) and evaluates the pairs they own. A particle
  // with a pair evaluated in another range ("late") is summed from stored wrenches after the pair
  // loop; every other particle's sum is added in place by its own range.
  struct ThreadPlan {
    std::vector<std::size_t> first;  // ranges + 1 particle bounds
    std::vector<std::uint8_t> late;  // per particle
    std::vector<std::size_t> late_ids;    // the late particles, ascending (so by range)
    std::vector<std::size_t> late_first;  // ranges + 1 bounds into late_ids
    std::vector<std::uint8_t> mode;  // per pair: kSumOwner | kSumPartner | kStoreWrench
    std::size_t n_particles = 0;
    std::size_t n_pairs = 0;
    bool stale = true;
    [[nodiscard]] std::size_t ranges() const { return first.empty() ? 0 : first.size() - 1; }
  };
  static constexpr std::uint8_t kSumOwner = 1, kSumPartner = 2, kStoreWrench = 4;
  void plan_threads(const StepContext& ctx);
  ThreadPlan plan_;
  bool moving_walls_ = false;

  std::vector<RemovedParticle> removed_;
  double max_overlap_step_ = 0.0;
  double max_overlap_peak_ = 0.0;
  WorldStats stats_;
};

}  // namespace admix::dem

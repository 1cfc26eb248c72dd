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
// The state is grouped by who reads it in the step: the per-particle arrays of the hot loops
// (particle_arrays.hpp), the per-pair scratch of the pair loop (pair_scratch.hpp), the rigid
// bodies (body_book.hpp) and what the step and its threads pass between stages
// (step_scratch.hpp); the records a world is made from and reports with are in world_def.hpp.
#pragma once

#include "dem_micro/contact/contact_law.hpp"
#include "dem_micro/engine/body_book.hpp"
#include "dem_micro/engine/neighbor_list.hpp"
#include "dem_micro/engine/pair_scratch.hpp"
#include "dem_micro/engine/particle_arrays.hpp"
#include "dem_micro/engine/rigid_body.hpp"
#include "dem_micro/engine/species.hpp"
#include "dem_micro/engine/step_scratch.hpp"
#include "dem_micro/engine/walls.hpp"
#include "dem_micro/engine/world_def.hpp"

#include <algorithm>
#include <cstdint>
#include <span>
#include <unordered_map>
#include <vector>

namespace admix::dem {

// Which bound set the time step (World::dt_bound; docs/methods/engine.md#time-step).
enum class DtBound { Given, Rayleigh, AdhesiveStroke, HertzContact };
// "given", "rayleigh", "adhesive_stroke", "hertz_contact" (the names of the summaries and JSON).
const char* dt_bound_name(DtBound b);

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

struct KickArrays;  // world_step.cpp

class World {
 public:
  explicit World(WorldDef def);

  // ---- particles ----
  int add_sphere(const SphereDef& s);
  [[nodiscard]] std::size_t n_particles() const { return pa_.size(); }
  [[nodiscard]] std::size_t n_active() const { return n_particles() - removed_.size(); }
  [[nodiscard]] const Vec3& position(int id) const { return pa_.x[u(id)]; }
  [[nodiscard]] const Vec3& velocity(int id) const { return pa_.v[u(id)]; }
  [[nodiscard]] const Vec3& omega(int id) const { return pa_.w[u(id)]; }
  [[nodiscard]] const Vec3& force(int id) const { return pa_.f[u(id)]; }
  [[nodiscard]] const Vec3& torque(int id) const { return pa_.t[u(id)]; }
  [[nodiscard]] double radius(int id) const { return pa_.r[u(id)]; }
  [[nodiscard]] double mass(int id) const { return pa_.m[u(id)]; }
  [[nodiscard]] int species_of(int id) const { return pa_.sp[u(id)]; }
  [[nodiscard]] bool is_frozen(int id) const { return (pa_.flags[u(id)] & kFrozen) != 0; }
  [[nodiscard]] bool is_removed(int id) const { return (pa_.flags[u(id)] & kRemoved) != 0; }
  [[nodiscard]] std::span<const Vec3> positions() const { return pa_.x; }
  [[nodiscard]] std::span<const Vec3> velocities() const { return pa_.v; }
  [[nodiscard]] std::span<const Vec3> omegas() const { return pa_.w; }
  [[nodiscard]] std::span<const double> radii() const { return pa_.r; }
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
  [[nodiscard]] std::size_t n_bodies() const { return book_.bodies.size(); }
  [[nodiscard]] int body_of(int id) const { return book_.body_of[u(id)]; }  // -1: a free sphere
  [[nodiscard]] int body_first(int body) const { return book_.bodies[u(body)].first; }
  [[nodiscard]] int body_size(int body) const { return book_.bodies[u(body)].count; }
  [[nodiscard]] const RigidBodyState& body_state(int body) const { return book_.bodies[u(body)].state; }
  [[nodiscard]] bool body_frozen(int body) const { return book_.bodies[u(body)].frozen; }
  [[nodiscard]] bool body_removed(int body) const { return book_.bodies[u(body)].removed; }
  [[nodiscard]] Vec3 body_omega(int body) const;
  // Force and torque (about the centre of mass) on the body from the last force evaluation.
  [[nodiscard]] const BodyWrench& body_wrench(int body) const { return book_.bodies[u(body)].wrench; }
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
  [[nodiscard]] const PairModel& model_of_pair(std::size_t k) const { return models_[u(pairs_.model[k])]; }
  [[nodiscard]] const PairModel& wall_model(std::size_t wall, std::size_t p) const {
    return wall_models_[u(wall_row_[p]) * def_.walls.size() + wall];
  }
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
  // The pair loop, for one law (contact_laws.hpp) and one reduction (serial sums over the whole
  // list, or range `range` of plan_ with sums in place and stored wrenches for the threaded path),
  // world_pair_loop.cpp.
  template <class Law, class Reduction>
  void pair_forces(StepContext& ctx, std::size_t range);
  // The same loop compiled for AVX2 (x86-64, chosen at run time; the same bits, world_pair_loop.cpp).
  template <class Law, class Reduction>
  void pair_forces_avx2(StepContext& ctx, std::size_t range);
  // The loop's body, with pairs evaluated up to kWidth<Wide> at a time (contact_kernel_pairs.hpp).
  template <class Law, class Reduction, class Wide>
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
  // displacements are measured from (pa_.x_build), and the per-step test that they still hold.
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

  ParticleArrays pa_;  // per particle: the state the hot loops read and write

  NeighborList list_;
  PairScratch pairs_;  // per listed pair: models, the pair loop's stages, results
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

  BodyBook book_;  // rigid bodies and which particles are their sub-spheres

  // Contact events and wall work (WorldOptions::contact_events; moving walls).
  std::vector<std::uint8_t> track_;           // per particle: its events are recorded
  std::vector<std::vector<std::uint8_t>> wall_touch_prev_;  // per wall and particle
  std::vector<ContactEvent> events_;
  std::vector<double> wall_work_;
  // Per range of the threaded step: its pair events (in pair order) and, per wall, its events
  // and its particles with a nonzero wall power (in particle order); merged in range order.
  std::vector<ThreadScratch> scratch_;
  std::size_t scratch_used_ = 0;  // ranges of the last parallel reduce
  // The split of the threaded step (plan_threads, world_threads.cpp), made again after each rebuild.
  void plan_threads(const StepContext& ctx);
  ThreadPlan plan_;
  bool moving_walls_ = false;

  std::vector<RemovedParticle> removed_;
  double max_overlap_step_ = 0.0;
  double max_overlap_peak_ = 0.0;
  WorldStats stats_;
};

}  // namespace admix::dem

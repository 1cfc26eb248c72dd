// SPDX-License-Identifier: MIT
// Small-batch DEM mixers (Papers I, II and V of the thesis: a Couette shear cell and a vibrating
// cuboid cell), composed from engine parts: prescribed moving walls (walls.hpp), free rigid
// multisphere carriers sharing one template per shape (BodyDef::shape) or carrier spheres from a
// log-normal size distribution, agglomerates of drug primaries, optional free fines (ternary
// blends), gravity, and the engine's contact begin/end events for collision statistics.
//
// A run: seeded random sequential filling without overlaps (refused when the load does not fit),
// settling under gravity with the walls at rest, then the drive (rotation with an optional linear
// spin-up, or vibration) for mix_time, sampling the blend metrics (mixer_metrics.hpp) every
// sample_interval and counting collisions (mixer_stats.hpp) during the drive.
//
// Carrier-only mode (MixerDef::carrier_only): the same cell and carriers without drug primaries
// or fines; each agglomerate is one sphere of the same mass and volume-equivalent size (packing
// fraction phi: R_eq = r_p (N_0 / phi)^(1/3), density phi rho_d) or a rigid clump of its primaries,
// so the time step is set by the carriers and agglomerate spheres instead of the 1-5 um drug.
#pragma once

#include "dem_micro/dem.hpp"
#include "dem_micro/scenes/carrier_body.hpp"
#include "dem_micro/scenes/mixer_metrics.hpp"
#include "records/collision_stats.hpp"

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace admix::dem {

enum class MixerKind { Couette, Vibrating };

// Coaxial cylinders about the z axis from z = 0 to z = height, closed by annular bottom and top
// plates; the inner (or the outer) cylinder rotates at angular_velocity, reached by a linear
// spin-up over spin_up_time after the settling.
struct CouetteCell {
  double inner_radius = 0.6e-3;      // m
  double outer_radius = 1.2e-3;      // m
  double height = 0.6e-3;            // m
  double angular_velocity = 41.8879;  // rad/s (400 rpm)
  bool rotate_outer = false;
  double spin_up_time = 0.0;         // s
};

// A cuboid [0, size] moved rigidly along x, y and z: x_k(t) = A_k sin(2 pi f_k t) after settling.
struct VibratingCell {
  Eigen::Vector3d size = Eigen::Vector3d(1.0e-3, 1.0e-3, 1.0e-3);  // m
  Eigen::Vector3d amplitude = Eigen::Vector3d(0.0, 0.0, 0.1e-3);   // m
  Eigen::Vector3d frequency = Eigen::Vector3d(0.0, 0.0, 50.0);     // Hz
};

// What an agglomerate becomes in carrier-only mode.
enum class AgglomerateStandIn { EquivalentSphere, RigidClump };

struct MixerDef {
  MixerKind kind = MixerKind::Couette;
  CouetteCell couette{};
  VibratingCell vibrating{};
  Eigen::Vector3d gravity = Eigen::Vector3d(0.0, 0.0, -9.81);  // m/s^2
  Material wall_material{};
  double wall_work_of_adhesion = 0.0;  // Gamma of the walls with themselves (pairs: sqrt(Gamma_p Gamma_w))

  // Carriers: n_carriers spheres with log-normal radii (median carrier.radius, geometric sd
  // carrier_radius_gsd, split into carrier_size_classes equal-probability classes, each a species
  // at its class's median radius), or with `bodies` non-empty multisphere carriers: body
  // k mod bodies.size() for carrier k, at a seeded random orientation.
  Species carrier{};
  int n_carriers = 20;
  double carrier_radius_gsd = 1.0;
  int carrier_size_classes = 1;
  std::vector<CarrierBody> bodies;

  // Drug: n_agglomerates copies (random orientation) of the agglomerate templates (primary
  // centres about the centroid; template a mod size), plus n_free_drug single primaries.
  Species drug{};
  std::vector<std::vector<Eigen::Vector3d>> agglomerates;
  int n_agglomerates = 0;
  int n_free_drug = 0;
  // Fines (ternary blends, Paper V): n_fines free spheres of their own species.
  Species fines{};
  int n_fines = 0;

  // Work of adhesion per species pair, J/m^2 (the species' own work_of_adhesion gives Gamma_ii);
  // an unset cross pair uses sqrt(Gamma_ii Gamma_jj).
  std::optional<double> gamma_drug_carrier;
  std::optional<double> gamma_fines_carrier;
  std::optional<double> gamma_fines_drug;

  // Carrier-only mode (collision statistics at the carriers' own time step).
  bool carrier_only = false;
  AgglomerateStandIn stand_in = AgglomerateStandIn::EquivalentSphere;
  double agglomerate_packing_fraction = 0.5;  // of the equivalent sphere (its size and density)

  // Timeline: fill, settle (walls at rest) for settle_time, drive for mix_time.
  double settle_time = 0.02;       // s
  double mix_time = 0.05;          // s
  double sample_interval = 1e-3;   // s, blend metrics and cluster labels for the statistics
  double snapshot_interval = 0.0;  // s, particle snapshots (0: start and end of the drive only)
  std::uint64_t seed = 1;
  int fill_attempts = 2000;        // random placements tried per object before the load is refused
  // Collision statistics: bins of f(V) (m/s, ascending) and of the impacting cluster size.
  std::vector<double> speed_bin_edges{0.0, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0};
  std::vector<int> cluster_size_edges{1, 2, 5, 10, 20, 50, 100, 200, 500, 1000000};
  // A new touch of two objects is a collision when the gap opened since their previous touch
  // exceeded this fraction of the smaller radius (mixer_stats.hpp); otherwise it continues the
  // previous collision.
  double collision_gap_fraction = 0.01;
  // Engine.
  double dt = 0.0;          // 0: dt_fraction x the Rayleigh time of the smallest species
  double dt_fraction = 0.2;
  double skin = 0.0;
  double watch_shell = -1.0;
  int threads = 1;
};

// A particle snapshot of the mixer (all particles, sub-spheres included) with the carrier poses.
struct MixerFrame {
  std::int64_t step = 0;
  double time = 0.0;
  std::vector<Eigen::Vector3d> position;
  std::vector<Eigen::Vector3d> velocity;
  std::vector<Eigen::Vector3d> body_position;
  std::vector<Eigen::Quaterniond> body_orientation;
  std::vector<double> wall_angle;             // rotation angle of each wall about its axis, rad
  std::vector<Eigen::Vector3d> wall_shift;    // translation of each wall from its definition, m
};

// Who is who in the world the mixer built (particle ids are the engine's).
struct MixerLayout {
  int n_particles = 0;
  std::vector<double> radius;        // per particle, m
  std::vector<int> role;             // per particle: 0 carrier (sphere or sub-sphere), 1 drug, 2 fines, 3 stand-in
  std::vector<int> carrier_of;       // per particle: carrier index or -1
  std::vector<int> agglomerate_of;   // per particle: agglomerate index (drug primary or stand-in) or -1
  std::vector<double> carrier_radius;  // per carrier: sphere radius or volume-equivalent radius, m
  std::vector<WallDef> walls;        // as defined (t = 0 of the drive)
  double drive_start_s = 0.0;        // simulated time the drive starts
};

struct MixerResult {
  MixerLayout layout;
  std::vector<MixerSample> samples;     // at the start of the drive and every sample_interval
  records::CollisionStats stats;        // over the drive
  std::vector<MixerFrame> frames;
  std::string regime;                   // classify_regime on the samples ("" when no drug)
  Plateau plateau;                      // find_plateau on the samples (whether the blend has settled)
  double st = 0.0;                      // Stokes-like number of the final sample
  double lambda = 0.0;                  // Gamma_ff / Gamma_fc (drug-drug over drug-carrier)
  double dt = 0.0;
  double rayleigh_time = 0.0;
  std::int64_t steps = 0;
  double particle_steps_per_s = 0.0;
  double fill_s = 0.0, settle_s = 0.0, drive_s = 0.0;  // wall time of each phase
  double settled_kinetic_energy_J = 0.0;
};

// Throws std::invalid_argument naming the item: counts, sizes, speeds, a cell too small for its
// load (solid volume against the cell), walls that intersect (inner radius >= outer), bad species.
void validate_mixer(const MixerDef& def);

// Progress: phase (0 settle, 1 drive), simulated time in it and its duration.
using MixerProgress = std::function<void(int phase, double t, double duration)>;

// Checkpoints of the drive, taken right after a sample: the world's state (World::save_state)
// and everything the run has gathered, as bytes the caller stores (atomically). A run given
// `resume` builds the same world (the filling is seeded), loads the state and continues: it ends
// in the same bits as a run that was never interrupted.
struct MixerCheckpoints {
  int every_samples = 0;     // after every N-th sample (0: not by count)
  double every_wall_s = 0.0;  // or once this much wall time has passed since the last one (0: not by time)
  std::function<void(const std::vector<std::uint8_t>&)> write;
  std::vector<std::uint8_t> resume;  // empty: start from the filling
};

// std::invalid_argument when the load cannot be placed (named with what was placed) or a resume
// state does not belong to this definition; SimulationError when the engine stops (NaN or
// runaway, naming particle, contact and step).
MixerResult run_mixer(const MixerDef& def, const MixerProgress& progress = {}, const MixerCheckpoints& checkpoints = {});

}  // namespace admix::dem

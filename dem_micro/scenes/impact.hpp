// SPDX-License-Identifier: MIT
// The impact scene (docs/methods/scenes_and_metrics.md#impact-test, Paper III of the thesis): a frozen target
// carrier at the origin, either one sphere or, for each of a list of multisphere carriers, a
// frozen rigid body (World::add_body) with its centre of mass at the origin; the agglomerate
// starts `gap` outside it and moves at speed V towards the carrier's centre of mass from
// directions drawn uniformly on the sphere (seeded); the run ends when the fragments have
// separated (the contact state no longer changes) or after a set number of steps. Per impact it
// fills a records::ImpactRecord with the metrics of §6 and, for a multisphere carrier, the
// normalised peak size (peak_size.hpp).
//
// Multisphere carriers keep one fixed pose (body frame = world frame: principal axes along x, y,
// z) for every impact. As in the thesis, the randomness is in the directions, uniform on the
// sphere, which samples the carrier's surface exactly as random orientations with one fixed
// direction would; a fixed pose also gives one posed mesh per carrier for the peak size and for
// ParaView, and the same 30 directions on every carrier of a set (common random numbers across
// shapes, which the factorial comparison benefits from).
//
// Sweeps run impacts in parallel over OpenMP threads; each impact is one serial world seeded by
// (master seed, direction index) alone, so the table does not depend on the thread count. The
// same directions are used at every speed (common random numbers across speeds, which a kernel
// fit against V benefits from).
#pragma once

#include "dem_micro/dem.hpp"
#include "dem_micro/scenes/agglomerate.hpp"
#include "dem_micro/scenes/carrier_body.hpp"
#include "dem_micro/shapes/triangle_mesh.hpp"
#include "records/impact_record.hpp"

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace admix::dem {

// A multisphere target carrier, posed: body frame = world frame, centre of mass at the origin.
struct CarrierTarget : CarrierBody {
  int id = 0;                              // index in its carrier set
  shapes::TriangleMesh mesh;               // the carrier surface in the body frame (peak size)
  double equivalent_radius = 0.0;          // volume-equivalent radius, m (peak-size reference sphere)
  std::vector<std::string> descriptor_names;
  std::vector<double> descriptors;         // the carrier's row in its set
};

struct ImpactDef {
  // The carrier sphere: radius, density (unused: frozen), material, Gamma_cc. With multisphere
  // carriers only the material and Gamma_cc are used (the bodies' own geometry replaces the radius).
  Species target{};
  std::string carrier_name = "sphere";
  // Multisphere carriers; empty: the sphere above. Impacts are carrier-major:
  // impact = (carrier * n_speeds + speed_index) * n_directions + direction, and every carrier
  // sees the same directions.
  std::vector<CarrierTarget> carriers;
  // Steps between samples of the deepest carrier contact point (for the normalised peak size of
  // multisphere carriers).
  std::int64_t peak_interval = 50;
  std::optional<double> gamma_carrier_drug;  // Gamma_fc; default sqrt(Gamma_ff Gamma_cc)
  std::vector<double> speeds{1.0};           // m/s, > 0
  int n_directions = 30;
  std::uint64_t master_seed = 1;
  // When set, every impact moves along this (normalised) direction instead of a seeded one
  // (benchmarks against a peer code that shoots along a lattice axis).
  std::optional<Eigen::Vector3d> fixed_direction;
  // When not empty, impact direction k moves along directions[k] (normalised; k < n_directions
  // <= its size), e.g. a carrier's principal axes among others; fixed_direction must be unset.
  std::vector<Eigen::Vector3d> directions;
  // Surface gap at the start between the agglomerate and the carrier (its nearest sub-sphere for
  // a multisphere carrier), m.
  double gap = 1e-6;
  // Engine settings (0 = the engine's defaults: the smallest of its time-step bounds at the
  // impact speed, automatic skin; WorldOptions has the bounds).
  double dt = 0.0;
  double dt_fraction = WorldOptions{}.dt_fraction;
  double stroke_fraction = WorldOptions{}.stroke_fraction;
  double contact_fraction = WorldOptions{}.contact_fraction;
  EnergyCheck energy_check = EnergyCheck::Warn;  // Fail: an impact that creates energy stops the sweep
  double skin = 0.0;
  double watch_shell = -1.0;  // m; < 0: the engine's (WorldOptions::watch_shell)
  // End of an impact: with fixed_steps > 0, exactly that many steps (benchmarks). Otherwise
  // every check_interval steps the contact state (drug-drug contacts, captured primaries,
  // fragment count) is compared with the previous check; after stable_checks unchanged checks
  // past first touch, the fragments have separated or come to rest. max_steps caps the run.
  // Both count steps of the Rayleigh bound (dt_fraction x the Rayleigh time): when the engine's
  // adhesive-stroke or Hertz bound sets a k times shorter step, both are k times larger, so an
  // impact is watched for the same time whichever bound won (a given dt leaves them as they are).
  std::int64_t fixed_steps = 0;
  std::int64_t check_interval = 2000;
  int stable_checks = 3;
  std::int64_t max_steps = 400'000;
  // A loaded agglomerate whose primaries overlap by more than this fraction of the smaller
  // radius is refused (a corrupt or foreign file).
  double max_initial_overlap_fraction = 0.02;
  int dbscan_min_points = 5;
  int threads = 1;  // impacts in parallel; 0 = all OpenMP threads
  // Particle snapshots (primaries) every snapshot_interval steps of the first snapshot_impacts
  // impacts; 0 = none.
  std::int64_t snapshot_interval = 0;
  int snapshot_impacts = 1;
};

struct ParticleSnapshot {
  std::int64_t step = 0;
  double time = 0.0;
  std::vector<Eigen::Vector3d> position;  // primaries, then the carrier (the sphere, or the body's sub-spheres)
  std::vector<Eigen::Vector3d> velocity;
};

struct ImpactOutcome {
  records::ImpactRecord record;
  int carrier_index = 0;  // into ImpactDef::carriers (0 for the sphere)
  int speed_index = 0;
  int direction_index = 0;
  std::int64_t initial_contacts = 0;  // C_0
  // Share of the stored initial contacts no longer attached at the end (Thornton, Yin and Adams,
  // J. Phys. D 29 (1996) 424, count damage so): unlike the damage ratio it is not offset by the
  // contacts the impact makes, so it shows ductile damage while compaction keeps D_r near 0.
  // 0 for a file without stored contacts.
  double broken_initial_fraction = 0.0;
  double particle_steps = 0.0;        // primaries x steps
  double engine_seconds = 0.0;        // wall time inside the engine's steps
  double engine_cpu_seconds = 0.0;    // CPU time of the impact's thread over the same steps
  double dt = 0.0;                    // s, the engine's step at this impact's speed
  DtBound dt_bound = DtBound::Rayleigh;
  EnergyCreation energy{};            // energy created with no drive (checks = 0: none)
  bool at_max_steps = false;          // ended at the (stretched) step cap, not with a steady state
  std::vector<ParticleSnapshot> snapshots;
};

struct ImpactSweep {
  // Carrier-major, then speed: impact = (carrier * n_speeds + speed_index) * n_directions + direction.
  std::vector<ImpactOutcome> impacts;
  double particle_steps = 0.0;
  double compute_seconds = 0.0;        // engine time summed over impacts (one thread each)
  double cpu_seconds = 0.0;            // the impacts' thread CPU time over their steps
  double particle_steps_per_s() const { return compute_seconds > 0.0 ? particle_steps / compute_seconds : 0.0; }
  // Per CPU second: unaffected by other processes competing for the cores.
  double particle_steps_per_cpu_s() const { return cpu_seconds > 0.0 ? particle_steps / cpu_seconds : 0.0; }
};

// Checks the definition and the agglomerate (std::invalid_argument naming the item).
void validate_impact(const Agglomerate& agglomerate, const ImpactDef& def);

// One impact; direction from impact_seed(master_seed, direction_index); carrier_index into
// def.carriers (ignored for the sphere target).
ImpactOutcome run_impact(const Agglomerate& agglomerate, const ImpactDef& def, int speed_index, int direction_index,
                         int carrier_index = 0);

// Impacts in a sweep: carriers (at least 1) x speeds x directions.
int impact_count(const ImpactDef& def);

// Start of an impact on a multisphere carrier: the distance s such that the agglomerate, its
// centroid moved to -s dir and moving along +dir (unit), first comes within `gap` of the carrier
// (the true union of sub-spheres, not a bounding sphere): the largest root over primaries p and
// sub-spheres k of |q_p - s dir - o_k| = r_p + R_k + gap, q_p relative to the centroid.
double multisphere_start_distance(const Agglomerate& agglomerate, const CarrierTarget& carrier,
                                  const Eigen::Vector3d& dir, double gap);

// Progress of a sweep: impacts finished and in all (called from worker threads, serialised).
using ImpactProgress = std::function<void(int done, int total)>;

// Called once per finished impact with its index in the sweep (from worker threads, serialised),
// e.g. to store it at once so that a killed sweep keeps what it finished.
using ImpactFinished = std::function<void(int impact, const ImpactOutcome& outcome)>;

// The impacts of a sweep whose indices are listed in `which` (each in [0, impact_count)), in that
// order: a shard, a rank's share, or what a resumed sweep has left. Impact k is the same whoever
// runs it and with whichever others (it is seeded by its own indices). Progress counts these.
std::vector<ImpactOutcome> run_impacts(const Agglomerate& agglomerate, const ImpactDef& def, const std::vector<int>& which,
                                       const ImpactProgress& progress = {}, const ImpactFinished& finished = {});

// A sweep of all its impacts in index order, with the totals summed in that order.
ImpactSweep sweep_of(std::vector<ImpactOutcome> impacts);

// All speeds x directions. An impact that stops (engine error) aborts the sweep with a
// std::runtime_error naming the impact, its speed and direction.
ImpactSweep run_impact_sweep(const Agglomerate& agglomerate, const ImpactDef& def, const ImpactProgress& progress = {});

}  // namespace admix::dem

// SPDX-License-Identifier: MIT
// The impact scene (DESIGN.md §5 "Impact test", Paper III of the thesis): a frozen spherical
// target carrier at the origin; the agglomerate starts `gap` outside it and moves at speed V
// towards the carrier's centre from directions drawn uniformly on the sphere (seeded); the run
// ends when the fragments have separated (the contact state no longer changes) or after a set
// number of steps. Per impact it fills a records::ImpactRecord with the metrics of §6.
//
// Sweeps run impacts in parallel over OpenMP threads; each impact is one serial world seeded by
// (master seed, direction index) alone, so the table does not depend on the thread count. The
// same directions are used at every speed (common random numbers across speeds, which a kernel
// fit against V benefits from).
#pragma once

#include "dem_micro/dem.hpp"
#include "dem_micro/scenes/agglomerate.hpp"
#include "records/impact_record.hpp"

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace admix::dem {

struct ImpactDef {
  Species target{};  // the carrier sphere: radius, density (unused: frozen), material, Gamma_cc
  std::string carrier_name = "sphere";
  std::optional<double> gamma_carrier_drug;  // Gamma_fc; default sqrt(Gamma_ff Gamma_cc)
  std::vector<double> speeds{1.0};           // m/s, > 0
  int n_directions = 30;
  std::uint64_t master_seed = 1;
  // When set, every impact moves along this (normalised) direction instead of a seeded one
  // (benchmarks against a peer code that shoots along a lattice axis).
  std::optional<Eigen::Vector3d> fixed_direction;
  double gap = 1e-6;  // surface gap between agglomerate and carrier at the start, m
  // Engine settings (0 = the engine's defaults: 0.2 of the Rayleigh time, automatic skin).
  double dt = 0.0;
  double dt_fraction = 0.2;
  double skin = 0.0;
  // End of an impact: with fixed_steps > 0, exactly that many steps (benchmarks). Otherwise
  // every check_interval steps the contact state (drug-drug contacts, captured primaries,
  // fragment count) is compared with the previous check; after stable_checks unchanged checks
  // past first touch, the fragments have separated or come to rest. max_steps caps the run.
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
  std::vector<Eigen::Vector3d> position;  // primaries, then the carrier
  std::vector<Eigen::Vector3d> velocity;
};

struct ImpactOutcome {
  records::ImpactRecord record;
  int speed_index = 0;
  int direction_index = 0;
  std::int64_t initial_contacts = 0;  // C_0
  double particle_steps = 0.0;        // primaries x steps
  double engine_seconds = 0.0;        // wall time inside the engine's steps
  double engine_cpu_seconds = 0.0;    // CPU time of the impact's thread over the same steps
  std::vector<ParticleSnapshot> snapshots;
};

struct ImpactSweep {
  std::vector<ImpactOutcome> impacts;  // speed-major: impact = speed_index * n_directions + direction
  double particle_steps = 0.0;
  double compute_seconds = 0.0;        // engine time summed over impacts (one thread each)
  double cpu_seconds = 0.0;            // the impacts' thread CPU time over their steps
  double particle_steps_per_s() const { return compute_seconds > 0.0 ? particle_steps / compute_seconds : 0.0; }
  // Per CPU second: unaffected by other processes competing for the cores.
  double particle_steps_per_cpu_s() const { return cpu_seconds > 0.0 ? particle_steps / cpu_seconds : 0.0; }
};

// Checks the definition and the agglomerate (std::invalid_argument naming the item).
void validate_impact(const Agglomerate& agglomerate, const ImpactDef& def);

// One impact; direction from impact_seed(master_seed, direction_index).
ImpactOutcome run_impact(const Agglomerate& agglomerate, const ImpactDef& def, int speed_index, int direction_index);

// Progress of a sweep: impacts finished and in all (called from worker threads, serialised).
using ImpactProgress = std::function<void(int done, int total)>;

// All speeds x directions. An impact that stops (engine error) aborts the sweep with a
// std::runtime_error naming the impact, its speed and direction.
ImpactSweep run_impact_sweep(const Agglomerate& agglomerate, const ImpactDef& def, const ImpactProgress& progress = {});

}  // namespace admix::dem

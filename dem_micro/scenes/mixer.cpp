// SPDX-License-Identifier: MIT
// Small-batch mixers (mixer.hpp): the definition's validation and the run, composed of the
// scene's parts: the cell and its walls (mixer_cell.hpp), the species, world and seeded filling
// (mixer_load.hpp), settling, the drive with its samples, collision counting and checkpoints
// (mixer_drive.hpp), and the result.
#include "dem_micro/scenes/mixer.hpp"

#include "dem_micro/scenes/mixer_cell.hpp"
#include "dem_micro/scenes/mixer_drive.hpp"
#include "dem_micro/scenes/mixer_load.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

namespace admix::dem {
namespace {

using mixer::body_radius;
using mixer::sphere_volume;
using mixer::template_radius;
using mixer::uz;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Settling with the walls at rest (their motion starts at settle_time); a resumed run skips it.
void settle(const MixerDef& d, World& world, const MixerProgress& progress) {
  const std::int64_t settle_steps = static_cast<std::int64_t>(std::ceil(d.settle_time / world.dt() - 1e-9));
  const std::int64_t settle_chunk = std::max<std::int64_t>(1, settle_steps / 100);
  for (std::int64_t s = 0; s < settle_steps; s += settle_chunk) {
    world.run(std::min(settle_chunk, settle_steps - s));
    if (progress) progress(0, world.time(), d.settle_time);
  }
}

// Lambda = Gamma_ff / Gamma_fc (0 without drug or without drug-carrier adhesion).
double adhesion_ratio(const MixerDef& d, bool with_drug) {
  const double gamma_fc = d.gamma_drug_carrier.value_or(std::sqrt(d.drug.work_of_adhesion * d.carrier.work_of_adhesion));
  return with_drug && gamma_fc > 0.0 ? d.drug.work_of_adhesion / gamma_fc : 0.0;
}

}  // namespace

void validate_mixer(const MixerDef& d) {
  std::vector<std::string> errors;
  auto need = [&](bool ok, const std::string& what) {
    if (!ok) errors.push_back(what);
  };
  if (d.kind == MixerKind::Couette) {
    const CouetteCell& c = d.couette;
    need(c.inner_radius > 0.0, "couette.inner_radius must be > 0");
    need(c.outer_radius > c.inner_radius, "couette: the walls intersect: outer_radius must exceed inner_radius");
    need(c.height > 0.0, "couette.height must be > 0");
    need(c.angular_velocity > 0.0 && std::isfinite(c.angular_velocity), "couette.speed must be > 0");
    need(c.spin_up_time >= 0.0, "couette.spin_up_time must be >= 0");
  } else {
    const VibratingCell& v = d.vibrating;
    need(v.size.minCoeff() > 0.0, "vibrating.size must be > 0 on every axis");
    need(v.amplitude.minCoeff() >= 0.0 && v.frequency.minCoeff() >= 0.0,
         "vibrating: amplitudes and frequencies must be >= 0");
    need((v.amplitude.array() * v.frequency.array()).maxCoeff() > 0.0,
         "vibrating: at least one axis needs an amplitude and a frequency > 0");
  }
  need(d.n_carriers >= 2, "carrier.count must be >= 2 (the mixing index compares carriers)");
  need(d.carrier.radius > 0.0 && d.drug.radius > 0.0, "carrier and drug radii must be > 0");
  need(d.carrier_size_classes >= 1, "carrier.size_classes must be >= 1");
  need(d.carrier_radius_gsd >= 1.0, "carrier.radius_gsd must be >= 1");
  need(d.n_agglomerates >= 0 && d.n_free_drug >= 0 && d.n_fines >= 0, "counts must be >= 0");
  need(d.n_agglomerates == 0 || !d.agglomerates.empty(), "agglomerates are loaded but no agglomerate is given");
  for (const auto& a : d.agglomerates) need(!a.empty(), "an agglomerate template has no primaries");
  need(d.n_fines == 0 || d.fines.radius > 0.0, "fines.radius must be > 0");
  need(d.settle_time >= 0.0 && d.mix_time > 0.0, "settle_time must be >= 0 and mix_time > 0");
  need(d.sample_interval > 0.0 && d.sample_interval <= d.mix_time, "sample_interval must be in (0, mix_time]");
  need(d.snapshot_interval >= 0.0, "snapshot_interval must be >= 0");
  need(d.agglomerate_packing_fraction > 0.0 && d.agglomerate_packing_fraction < 0.75,
       "agglomerate packing fraction of the stand-in must be in (0, 0.74]");
  need(d.fill_attempts >= 1, "fill_attempts must be >= 1");
  need(d.collision_gap_fraction >= 0.0 && std::isfinite(d.collision_gap_fraction), "collision_gap must be >= 0");
  need(d.speed_bin_edges.size() >= 2 && std::is_sorted(d.speed_bin_edges.begin(), d.speed_bin_edges.end()),
       "speed bins need at least two ascending edges");
  need(d.cluster_size_edges.size() >= 2 && std::is_sorted(d.cluster_size_edges.begin(), d.cluster_size_edges.end()),
       "cluster size bins need at least two ascending edges");
  for (const CarrierBody& b : d.bodies)
    need(!b.offsets.empty() && b.offsets.size() == b.radii.size() && b.mass > 0.0,
         "multisphere carrier '" + b.name + "' has no sub-spheres or no mass");
  if (errors.empty()) {
    // The solid volume against the cell: random filling cannot pass about 0.3 of it.
    const mixer::Cell cell = mixer::make_cell(d);
    double solid = 0.0;
    const double b_carrier = d.bodies.empty() ? d.carrier.radius : 0.0;
    for (int k = 0; k < d.n_carriers; ++k)
      solid += d.bodies.empty() ? sphere_volume(b_carrier) : sphere_volume(body_radius(d.bodies[uz(k) % d.bodies.size()]));
    for (int k = 0; k < d.n_agglomerates; ++k) {
      const auto& a = d.agglomerates[uz(k) % d.agglomerates.size()];
      solid += sphere_volume(template_radius(a, d.drug.radius));
    }
    solid += (d.n_free_drug * sphere_volume(d.drug.radius)) + d.n_fines * sphere_volume(d.fines.radius);
    if (solid > 0.3 * cell.volume) {
      std::ostringstream os;
      os.precision(4);
      os << "the cell is too small for its load: the bounding spheres of the load fill " << solid / cell.volume
         << " of the cell volume " << cell.volume << " m^3 (random filling places at most about 0.3)";
      errors.push_back(os.str());
    }
    double b_max = 0.0;
    for (const CarrierBody& b : d.bodies) b_max = std::max(b_max, body_radius(b));
    if (d.bodies.empty()) b_max = d.carrier.radius * std::pow(d.carrier_radius_gsd, 3.0);
    const double span = d.kind == MixerKind::Couette
                            ? std::min(d.couette.outer_radius - d.couette.inner_radius, d.couette.height)
                            : d.vibrating.size.minCoeff();
    if (2.0 * b_max >= span) errors.push_back("the cell is narrower than a carrier (its gap or height)");
  }
  if (!errors.empty()) {
    std::string all;
    for (const auto& e : errors) all += (all.empty() ? "" : "; ") + e;
    mixer::fail(all);
  }
}

MixerResult run_mixer(const MixerDef& d, const MixerProgress& progress, const MixerCheckpoints& checkpoints) {
  validate_mixer(d);
  const auto t0 = std::chrono::steady_clock::now();
  MixerResult res;
  const mixer::Cell cell = mixer::make_cell(d);
  const mixer::Load load = mixer::mixer_load(d);
  World world(mixer::mixer_world_def(d, load, cell));
  res.dt = world.dt();
  res.rayleigh_time = world.rayleigh_time();
  res.layout = mixer::fill_mixer(d, load, cell, world);
  res.fill_s = seconds_since(t0);

  const auto t_settle = std::chrono::steady_clock::now();
  const bool resuming = !checkpoints.resume.empty();
  if (!resuming) settle(d, world, progress);
  const double settled_ke = world.kinetic_energy_translational() + world.kinetic_energy_rotational();
  res.settle_s = seconds_since(t_settle);

  const auto t_drive = std::chrono::steady_clock::now();
  mixer::Drive drive(d, world, res.layout, load.with_drug);
  drive.settled_kinetic_energy_J = settled_ke;
  if (resuming) drive.resume(checkpoints.resume);
  else drive.start();
  drive.run(progress, checkpoints);
  res.drive_s = seconds_since(t_drive);

  res.settled_kinetic_energy_J = drive.settled_kinetic_energy_J;
  res.samples = std::move(drive.samples);
  res.frames = std::move(drive.frames);
  res.stats = drive.collision_stats();
  res.steps = world.step_count();
  res.particle_steps_per_s = world.stats().particle_steps_per_second();
  res.lambda = adhesion_ratio(d, load.with_drug);
  res.st = res.samples.back().stokes;
  res.regime = load.with_drug ? classify_regime(res.samples, res.lambda) : "";
  if (load.with_drug) res.plateau = find_plateau(res.samples);
  return res;
}

}  // namespace admix::dem

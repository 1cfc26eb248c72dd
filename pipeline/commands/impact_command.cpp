// SPDX-License-Identifier: MIT
// `admix impact CONFIG`: impacts of an agglomerate on a frozen spherical carrier from N seeded
// directions at a list of speeds (dem_micro/scenes/impact.hpp; DESIGN.md §5, §6). The
// agglomerate is read from agglomerate.file or built from [primary]/[agglomerate] as `admix
// agglomerate` does. Results: the impact table (/impacts, pipeline/io/impact_table.hpp), the
// agglomerate (/agglomerate), particle snapshots of the first impacts (/particles/impact_<k>,
// H5MD) and provenance. JSON: n_impacts, capture_ratio_mean, largest_fragment_mean,
// damage_ratio_mean, particle_steps_per_s (plus max_overlap_m, output).
#include "pipeline/commands/dem_keys.hpp"
#include "pipeline/commands/registry.hpp"

#include "dem_micro/scenes/impact.hpp"
#include "pipeline/commands/progress.hpp"
#include "pipeline/io/agglomerate_io.hpp"
#include "pipeline/io/impact_table.hpp"
#include "pipeline/io/particle_snapshots.hpp"
#include "pipeline/io/provenance.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <chrono>

namespace admix::pipeline {
namespace {

using config::Key;
using config::Schema;
using config::Type;

Schema impact_schema() {
  Schema s("impact");
  s.add(Key{.path = "agglomerate.file", .type = Type::String, .optional = true,
            .doc = "stored agglomerate (HDF5 from `admix agglomerate`); absent: build one from [primary]/[agglomerate]"});
  add_agglomerate_keys(s);
  add_species_keys(s, "carrier", 50e-6, "target carrier sphere (frozen)");
  s.add(Key{.path = "carrier.name", .type = Type::String, .default_value = std::string("sphere"),
            .doc = "carrier name in the impact table"});
  const dem::ImpactDef d;
  s.add(Key{.path = "impact.speeds", .type = Type::RealList, .unit = "m/s", .default_value = std::vector<double>{1.0},
            .min = 0.0, .min_exclusive = true, .doc = "impact speeds V"});
  s.add(Key{.path = "impact.n_directions", .type = Type::Integer, .default_value = std::int64_t{d.n_directions},
            .min = 1.0, .doc = "directions per speed, uniform on the sphere (seeded)"});
  s.add(Key{.path = "impact.direction", .type = Type::RealList, .optional = true,
            .doc = "fixed velocity direction [x, y, z] for every impact (benchmarks); absent: seeded uniform"});
  s.add(Key{.path = "impact.seed", .type = Type::Integer, .default_value = std::int64_t{1}, .min = 0.0,
            .doc = "master seed: direction k uses seed f(master, k)"});
  s.add(Key{.path = "impact.gap", .type = Type::Real, .unit = "m", .default_value = d.gap, .min = 0.0,
            .doc = "surface gap between agglomerate and carrier at the start"});
  s.add(Key{.path = "impact.gamma_carrier_drug", .type = Type::Real, .unit = "J/m^2", .optional = true, .min = 0.0,
            .doc = "carrier-primary work of adhesion Gamma_fc (default sqrt(Gamma_ff Gamma_cc))"});
  s.add(Key{.path = "impact.dt", .type = Type::Real, .unit = "s", .optional = true, .min = 0.0, .min_exclusive = true,
            .doc = "time step (default: dt_fraction of the Rayleigh time); above the Rayleigh time is an error"});
  s.add(Key{.path = "impact.dt_fraction", .type = Type::Real, .default_value = d.dt_fraction, .min = 0.0, .max = 1.0,
            .min_exclusive = true, .doc = "time step as a fraction of the Rayleigh time"});
  s.add(Key{.path = "impact.skin", .type = Type::Real, .unit = "m", .optional = true, .min = 0.0,
            .min_exclusive = true, .doc = "Verlet skin (default: the engine's, above delta_C)"});
  s.add(Key{.path = "impact.fixed_steps", .type = Type::Integer, .default_value = std::int64_t{0}, .min = 0.0,
            .doc = "run exactly this many steps per impact (benchmarks); 0: until the contact state is steady"});
  s.add(Key{.path = "impact.check_interval", .type = Type::Integer, .default_value = d.check_interval, .min = 1.0,
            .doc = "steps between end-of-impact checks"});
  s.add(Key{.path = "impact.stable_checks", .type = Type::Integer, .default_value = std::int64_t{d.stable_checks},
            .min = 1.0, .doc = "unchanged checks (contacts, captured, fragments) that end an impact"});
  s.add(Key{.path = "impact.max_steps", .type = Type::Integer, .default_value = d.max_steps, .min = 1.0,
            .doc = "cap of steps per impact"});
  s.add(Key{.path = "impact.max_initial_overlap_fraction", .type = Type::Real,
            .default_value = d.max_initial_overlap_fraction, .min = 0.0,
            .doc = "refuse an agglomerate whose primaries overlap by more than this fraction of the radius"});
  s.add(Key{.path = "impact.dbscan_min_points", .type = Type::Integer, .default_value = std::int64_t{d.dbscan_min_points},
            .min = 1.0, .doc = "DBSCAN MinPts (eps = one primary diameter)"});
  s.add(Key{.path = "snapshots.interval", .type = Type::Integer, .default_value = std::int64_t{0}, .min = 0.0,
            .doc = "steps between particle snapshots; 0: none"});
  s.add(Key{.path = "snapshots.impacts", .type = Type::Integer, .default_value = std::int64_t{1}, .min = 0.0,
            .doc = "snapshots of the first this many impacts"});
  s.add(Key{.path = "output.file", .type = Type::String, .default_value = std::string("impact.h5"),
            .doc = "result file (HDF5)"});
  return s;
}

dem::ImpactDef read_impact_def(const config::Config& c) {
  dem::ImpactDef d;
  d.target = read_species(c, "carrier");
  d.carrier_name = c.string("carrier.name");
  if (c.has("impact.gamma_carrier_drug")) d.gamma_carrier_drug = c.real("impact.gamma_carrier_drug");
  d.speeds = c.reals("impact.speeds");
  if (d.speeds.empty()) throw config::InputError({c.error("impact.speeds", "at least one impact speed is needed")});
  d.n_directions = static_cast<int>(c.integer("impact.n_directions"));
  d.master_seed = static_cast<std::uint64_t>(c.integer("impact.seed"));
  if (c.has("impact.direction")) {
    const auto& v = c.reals("impact.direction");
    if (v.size() != 3 || !(Eigen::Vector3d(v[0], v[1], v[2]).norm() > 0.0))
      throw config::InputError({c.error("impact.direction", "needs three numbers, not all zero")});
    d.fixed_direction = Eigen::Vector3d(v[0], v[1], v[2]);
  }
  d.gap = c.real("impact.gap");
  if (c.has("impact.dt")) d.dt = c.real("impact.dt");
  d.dt_fraction = c.real("impact.dt_fraction");
  if (c.has("impact.skin")) d.skin = c.real("impact.skin");
  d.fixed_steps = c.integer("impact.fixed_steps");
  d.check_interval = c.integer("impact.check_interval");
  d.stable_checks = static_cast<int>(c.integer("impact.stable_checks"));
  d.max_steps = c.integer("impact.max_steps");
  d.max_initial_overlap_fraction = c.real("impact.max_initial_overlap_fraction");
  d.dbscan_min_points = static_cast<int>(c.integer("impact.dbscan_min_points"));
  d.snapshot_interval = c.integer("snapshots.interval");
  d.snapshot_impacts = static_cast<int>(c.integer("snapshots.impacts"));
  return d;
}

double mean_of(const std::vector<dem::ImpactOutcome>& v, double records::ImpactRecord::*field) {
  double s = 0.0;
  for (const auto& o : v) s += o.record.*field;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

void write_snapshots(io::H5Writer& w, const dem::ImpactOutcome& o, int impact, const dem::Agglomerate& agg,
                     double carrier_radius) {
  const std::string group = fmt::format("impact_{:04d}", impact);
  const std::size_t n = agg.positions.size();
  for (const auto& s : o.snapshots) {
    io::ParticleFrame f;
    f.step = s.step;
    f.time = s.time;
    for (std::size_t k = 0; k < s.position.size(); ++k) {
      f.position.insert(f.position.end(), {s.position[k][0], s.position[k][1], s.position[k][2]});
      f.velocity.insert(f.velocity.end(), {s.velocity[k][0], s.velocity[k][1], s.velocity[k][2]});
    }
    f.radius = agg.radii;
    f.radius.push_back(carrier_radius);
    f.species.assign(n, 0);
    f.species.push_back(1);
    for (std::size_t k = 0; k <= n; ++k) f.id.push_back(static_cast<std::int64_t>(k));
    io::append_particle_frame(w, group, f);
  }
}

int run_impact_command(const config::Config& cfg, const CommonOptions& opts) {
  const auto t0 = std::chrono::steady_clock::now();
  dem::ImpactDef def = read_impact_def(cfg);
  def.threads = opts.threads > 0 ? opts.threads : omp_get_max_threads();
  const auto out_path = output_path(opts, cfg.string("output.file"));

  dem::Agglomerate agg;
  if (cfg.has("agglomerate.file")) {
    agg = io::read_agglomerate(cfg.string("agglomerate.file"));
  } else {
    agg = build_agglomerate_with_progress(read_agglomerate_def(cfg), opts);
  }
  dem::validate_impact(agg, def);  // before anything is written

  io::H5Writer w(out_path);
  const int total = static_cast<int>(def.speeds.size()) * def.n_directions;
  Progress progress("impacts", total, opts.quiet);
  const dem::ImpactSweep sweep = dem::run_impact_sweep(agg, def, [&](int done, int) { progress.update(done); });
  progress.finish();

  std::vector<records::ImpactRecord> records;
  std::vector<std::uint64_t> seeds{def.master_seed};
  double max_overlap = 0.0;
  for (const auto& o : sweep.impacts) {
    records.push_back(o.record);
    max_overlap = std::max(max_overlap, o.record.max_overlap_m);
  }
  io::write_impact_table(w, records);
  io::write_agglomerate(w, agg);
  for (std::size_t k = 0; k < sweep.impacts.size(); ++k)
    if (!sweep.impacts[k].snapshots.empty())
      write_snapshots(w, sweep.impacts[k], static_cast<int>(k), agg, def.target.radius);
  const std::string g = "/observables/impact_sweep";
  w.write(g + "/particle_steps", sweep.particle_steps);
  w.write(g + "/engine_seconds", sweep.compute_seconds);
  w.write(g + "/particle_steps_per_s", sweep.particle_steps_per_s());
  w.write(g + "/engine_cpu_seconds", sweep.cpu_seconds);
  w.attribute(g + "/particle_steps_per_s", "meaning",
              std::string("primaries x steps over engine time, summed over impacts (one thread each)"));
  std::vector<std::int64_t> c0;
  for (const auto& o : sweep.impacts) c0.push_back(o.initial_contacts);
  w.write(g + "/initial_contacts", c0);

  io::RunInfo info;
  info.seeds = seeds;
  info.threads = def.threads;
  info.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  io::write_provenance(w, &cfg, opts, info);
  w.commit();

  const double capture = mean_of(sweep.impacts, &records::ImpactRecord::capture_ratio);
  const double largest = mean_of(sweep.impacts, &records::ImpactRecord::largest_fragment_fraction);
  const double damage = mean_of(sweep.impacts, &records::ImpactRecord::damage_ratio);
  JsonLine json;
  json.add("n_impacts", total)
      .add("capture_ratio_mean", capture)
      .add("largest_fragment_mean", largest)
      .add("damage_ratio_mean", damage)
      .add("particle_steps_per_s", sweep.particle_steps_per_s())
      .add("particle_steps_per_cpu_s", sweep.particle_steps_per_cpu_s())
      .add("max_overlap_m", max_overlap)
      .add("n_primaries", agg.n_particles)
      .add("output", out_path.string());

  std::string summary = fmt::format("{} impacts of a {}-primary agglomerate on a {:.4g} m {} carrier ({} directions, seed {})\n",
                                    total, agg.n_particles, def.target.radius, def.carrier_name, def.n_directions,
                                    def.master_seed);
  summary += "  speed m/s   Delta       capture   largest   damage    fragments\n";
  for (std::size_t s = 0; s < def.speeds.size(); ++s) {
    std::vector<dem::ImpactOutcome> at(sweep.impacts.begin() + static_cast<std::ptrdiff_t>(s * def.n_directions),
                                       sweep.impacts.begin() + static_cast<std::ptrdiff_t>((s + 1) * def.n_directions));
    double frags = 0.0;
    for (const auto& o : at) frags += o.record.n_fragments;
    summary += fmt::format("  {:<10.4g}  {:<10.4g}  {:<8.4f}  {:<8.4f}  {:<8.4f}  {:.1f}\n", def.speeds[s],
                           at.front().record.collision_number, mean_of(at, &records::ImpactRecord::capture_ratio),
                           mean_of(at, &records::ImpactRecord::largest_fragment_fraction),
                           mean_of(at, &records::ImpactRecord::damage_ratio), frags / static_cast<double>(at.size()));
  }
  summary += fmt::format("  mean: capture {:.4f}, largest fragment {:.4f}, damage {:.4f}; max overlap {:.4g} m; "
                         "{:.4g} particle-steps/s per thread\nwrote {}",
                         capture, largest, damage, max_overlap, sweep.particle_steps_per_s(), out_path.string());
  emit(opts, json, summary);
  return 0;
}

}  // namespace

Command make_impact_command() {
  Command c;
  c.name = "impact";
  c.help = "agglomerate impacts on a frozen spherical carrier from seeded directions at a list of speeds";
  c.schema = impact_schema;
  c.run = run_impact_command;
  return c;
}

}  // namespace admix::pipeline

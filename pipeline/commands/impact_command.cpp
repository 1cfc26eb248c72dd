// SPDX-License-Identifier: MIT
// `admix impact CONFIG`: impacts of an agglomerate on a frozen carrier from N seeded directions
// at a list of speeds (dem_micro/scenes/impact.hpp). The carrier is the sphere
// of [carrier] or, with carrier.set, each named multisphere carrier of a stored set (HDF5 from
// `admix carriers`, or a carriers config built on the fly into <output stem>_carriers.h5). The
// agglomerate is read from agglomerate.file or built from [primary]/[agglomerate] as `admix
// agglomerate` does. Results: the impact table (/impacts, pipeline/io/impact_table.hpp), the
// agglomerate (/agglomerate), particle snapshots of the first impacts (/particles/impact_<k>,
// H5MD, with /particles/impact_<k>/carrier naming the carrier), the posed carrier meshes
// (/carriers/<name>/{vertices,triangles}, body frame = world frame, for `admix export-vtk`), the
// per-carrier, per-speed distributions (/observables/impact_sweep/by_carrier) and provenance.
// JSON: n_impacts, capture_ratio_mean, largest_fragment_mean (free or attached),
// largest_free_fragment_mean, largest_free_fragment_by_carrier_mean, damage_ratio_mean,
// particle_steps_per_s (plus max_overlap_m, steps_mean, steps_max, impacts_at_max_steps, output) and, one entry per (carrier, speed) row in
// carrier-major order, by_carrier_id, by_carrier_speed_m_s, capture_ratio_by_carrier_{mean, sd,
// q25, median, q75}, largest_fragment_by_carrier_{...}, peak_size_by_carrier_{mean, median};
// carrier_names lists the carriers (comma-separated, in the order of the rows) and
// carrier_sub_spheres their sphere counts.
// Each finished impact is journalled at once (<result>.ckpt; --resume runs only the rest);
// --shard i/N writes a shard for `admix merge`; under mpirun the ranks share the impacts
// (pipeline/commands/sweep.hpp).
#include "pipeline/commands/dem_keys.hpp"
#include "pipeline/commands/registry.hpp"
#include "pipeline/commands/validation.hpp"

#include "dem_micro/scenes/impact.hpp"
#include "pipeline/commands/progress.hpp"
#include "pipeline/commands/sweep.hpp"
#include "dem_micro/scenes/metrics.hpp"
#include "pipeline/io/agglomerate_io.hpp"
#include "pipeline/io/carrier_io.hpp"
#include "pipeline/io/impact_outcome_bytes.hpp"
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
  add_species_keys(s, "carrier", 50e-6,
                   "target carrier (frozen): a sphere of this radius, or with carrier.set the material of the bodies");
  s.add(Key{.path = "carrier.name", .type = Type::String, .default_value = std::string("sphere"),
            .doc = "carrier name in the impact table (sphere target)"});
  add_carrier_set_keys(s, "impact targets");
  const dem::ImpactDef d;
  s.add(Key{.path = "impact.speeds", .type = Type::RealList, .unit = "m/s", .default_value = std::vector<double>{1.0},
            .min = 0.0, .min_exclusive = true, .doc = "impact speeds V", .min_items = 1});
  s.add(Key{.path = "impact.n_directions", .type = Type::Integer, .default_value = std::int64_t{d.n_directions},
            .min = 1.0, .doc = "directions per speed, uniform on the sphere (seeded)"});
  s.add(Key{.path = "impact.direction", .type = Type::RealList, .optional = true,
            .doc = "fixed velocity direction [x, y, z] for every impact (benchmarks); absent: seeded uniform"});
  s.add(Key{.path = "impact.directions", .type = Type::RealList, .optional = true,
            .doc = "listed velocity directions [x1, y1, z1, x2, ...] (carrier frame): impact k of a speed moves along "
                   "the k-th; n_directions takes the first that many; absent: seeded uniform",
            .min_items = 3, .item_group = 3});
  s.add(Key{.path = "impact.seed", .type = Type::Integer, .default_value = std::int64_t{1}, .min = 0.0,
            .doc = "master seed: direction k uses seed f(master, k)"});
  s.add(Key{.path = "impact.gap", .type = Type::Real, .unit = "m", .default_value = d.gap, .min = 0.0,
            .doc = "surface gap between agglomerate and carrier at the start"});
  s.add(Key{.path = "impact.gamma_carrier_drug", .type = Type::Real, .unit = "J/m^2", .optional = true, .min = 0.0,
            .doc = "carrier-primary work of adhesion Gamma_fc (default sqrt(Gamma_ff Gamma_cc))"});
  add_time_step_keys(s, "impact", d.dt_fraction);
  add_speed_bound_keys(s, "impact");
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
  s.add(Key{.path = "impact.peak_interval", .type = Type::Integer, .default_value = d.peak_interval, .min = 1.0,
            .doc = "steps between samples of the deepest carrier contact (normalised peak size, multisphere carriers)"});
  s.add(Key{.path = "snapshots.interval", .type = Type::Integer, .default_value = std::int64_t{0}, .min = 0.0,
            .doc = "steps between particle snapshots; 0: none"});
  s.add(Key{.path = "snapshots.impacts", .type = Type::Integer, .default_value = std::int64_t{1}, .min = 0.0,
            .doc = "snapshots of the first this many impacts"});
  s.add(Key{.path = "output.file", .type = Type::String, .default_value = std::string("impact.h5"),
            .doc = "result file (HDF5)"});
  return s;
}

dem::ImpactDef read_impact_def(const config::Config& c, Checks& checks) {
  dem::ImpactDef d;
  d.target = read_species(c, "carrier");
  d.carrier_name = c.string("carrier.name");
  if (c.has("impact.gamma_carrier_drug")) d.gamma_carrier_drug = c.real("impact.gamma_carrier_drug");
  d.speeds = c.reals("impact.speeds");
  if (d.speeds.empty()) checks.fail("impact.speeds", "at least one impact speed is needed");
  d.n_directions = static_cast<int>(c.integer("impact.n_directions"));
  d.master_seed = static_cast<std::uint64_t>(c.integer("impact.seed"));
  if (c.has("impact.directions")) {
    const auto& v = c.reals("impact.directions");
    if (v.empty() || v.size() % 3 != 0)
      checks.fail("impact.directions", "needs x, y, z for each direction (a multiple of 3 numbers)");
    for (std::size_t k = 0; k + 2 < v.size(); k += 3) {
      d.directions.emplace_back(v[k], v[k + 1], v[k + 2]);
      if (!(d.directions.back().norm() > 0.0))
        checks.fail("impact.directions", fmt::format("direction {} is zero: every direction needs a length", k / 3 + 1));
    }
    if (static_cast<std::size_t>(d.n_directions) > d.directions.size())
      checks.fail("impact.n_directions",
                  "exceeds the " + std::to_string(d.directions.size()) + " directions listed in impact.directions");
  }
  if (c.has("impact.direction")) {
    const auto& v = c.reals("impact.direction");
    if (v.size() != 3 || !(Eigen::Vector3d(v[0], v[1], v[2]).norm() > 0.0))
      checks.fail("impact.direction", "needs three numbers, not all zero");
    else
      d.fixed_direction = Eigen::Vector3d(v[0], v[1], v[2]);
    if (c.has("impact.directions"))
      checks.fail("impact.direction", "conflicts with impact.directions: give one fixed direction or a list, not both");
  }
  d.gap = c.real("impact.gap");
  // The carrier, and the primary when it is built from this config (a stored agglomerate's
  // primary is checked once the file is read, before the carriers are built).
  std::vector<dem::Species> species{d.target};
  if (!c.has("agglomerate.file")) species.push_back(read_species(c, "primary"));
  checks.guard("impact.dt", [&] { read_time_step(c, "impact", d, species); });
  d.fixed_steps = c.integer("impact.fixed_steps");
  d.check_interval = c.integer("impact.check_interval");
  d.stable_checks = static_cast<int>(c.integer("impact.stable_checks"));
  d.max_steps = c.integer("impact.max_steps");
  d.max_initial_overlap_fraction = c.real("impact.max_initial_overlap_fraction");
  d.dbscan_min_points = static_cast<int>(c.integer("impact.dbscan_min_points"));
  d.peak_interval = c.integer("impact.peak_interval");
  d.snapshot_interval = c.integer("snapshots.interval");
  d.snapshot_impacts = static_cast<int>(c.integer("snapshots.impacts"));
  return d;
}

dem::ImpactDef read_impact_def(const config::Config& c) {
  Checks checks(c);
  dem::ImpactDef d = read_impact_def(c, checks);
  checks.raise();
  return d;
}

// Everything the run checks before its work, collected: the impact keys, the agglomerate (the
// stored file: readable, an admix agglomerate, steady, its primary bounding a given dt; or the
// build keys), the carrier set and a carrier name that a set would ignore.
std::vector<config::Diagnostic> validate_impact_config(const config::Config& cfg) {
  Checks checks(cfg);
  const dem::ImpactDef def = read_impact_def(cfg, checks);
  if (cfg.has("agglomerate.file")) {
    if (const auto agg = check_agglomerate_file(cfg, checks, true)) {
      checks.guard("agglomerate.file", [&] { dem::validate_agglomerate(*agg, def.max_initial_overlap_fraction); });
      checks.guard("impact.dt", [&] { check_time_step(cfg, "impact", def.dt, {def.target, agg->primary}); });
    }
  } else {
    read_agglomerate_def(cfg, checks);
  }
  if (cfg.in_file("carrier.set"))
    for (const char* key : {"carrier.radius", "carrier.name"})
      if (cfg.given(key))
        checks.fail(key, "conflicts with carrier.set: the set's carriers have their own sizes and names; remove one of them");
  check_carrier_set(cfg, checks);
  return checks.diagnostics();
}

double mean_of(const std::vector<dem::ImpactOutcome>& v, double records::ImpactRecord::*field) {
  double s = 0.0;
  for (const auto& o : v) s += o.record.*field;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

void write_snapshots(io::H5Writer& w, const dem::ImpactOutcome& o, int impact, const dem::Agglomerate& agg,
                     const dem::ImpactDef& def) {
  const std::string group = fmt::format("impact_{:04d}", impact);
  const std::size_t n = agg.positions.size();
  std::vector<double> carrier_radii{def.target.radius};
  if (!def.carriers.empty()) carrier_radii = def.carriers[static_cast<std::size_t>(o.carrier_index)].radii;
  for (const auto& s : o.snapshots) {
    io::ParticleFrame f = io::motion_frame(s);
    f.radius = agg.radii;
    f.radius.insert(f.radius.end(), carrier_radii.begin(), carrier_radii.end());
    f.species.assign(n, 0);
    f.species.resize(f.radius.size(), 1);
    for (std::size_t k = 0; k < f.radius.size(); ++k) f.id.push_back(static_cast<std::int64_t>(k));
    io::append_particle_frame(w, group, f);
  }
  w.write("/particles/" + group + "/carrier", o.record.carrier_name);
}

// Posed carrier meshes and sub-spheres, where `admix export-vtk` finds them.
void write_carrier_meshes(io::H5Writer& w, const std::vector<dem::CarrierTarget>& carriers) {
  for (const auto& c : carriers) {
    const std::string g = "/carriers/" + c.name;
    std::vector<double> v;
    for (const auto& x : c.mesh.vertices) v.insert(v.end(), {x[0], x[1], x[2]});
    std::vector<std::int64_t> t;
    for (const auto& f : c.mesh.faces) t.insert(t.end(), {f[0], f[1], f[2]});
    w.write(g + "/vertices", v, {c.mesh.vertices.size(), 3});
    w.write(g + "/triangles", t, {c.mesh.faces.size(), 3});
    std::vector<double> o;
    for (const auto& x : c.offsets) o.insert(o.end(), {x[0], x[1], x[2]});
    w.write(g + "/sub_spheres/offsets_m", o, {c.offsets.size(), 3});
    w.write(g + "/sub_spheres/radii_m", c.radii);
    w.attribute(g + "/vertices", "frame", std::string("body frame = world frame: centre of mass at the origin, principal axes along x, y, z"));
    w.attribute(g + "/vertices", "unit", std::string("m"));
    w.write(g + "/id", static_cast<std::int64_t>(c.id));
  }
}

// Per (carrier, speed) distributions of the per-impact outcomes.
struct GroupSummary {
  int carrier_id = 0;
  std::string carrier;
  double speed = 0.0;
  dem::Distribution capture, largest, largest_free, peak;
};

std::vector<GroupSummary> summarise_groups(const dem::ImpactSweep& sweep, const dem::ImpactDef& def) {
  std::vector<GroupSummary> out;
  const std::size_t nd = static_cast<std::size_t>(def.n_directions);
  for (std::size_t start = 0; start < sweep.impacts.size(); start += nd) {
    std::vector<double> cap, lf, lff, pk;
    for (std::size_t k = start; k < start + nd; ++k) {
      cap.push_back(sweep.impacts[k].record.capture_ratio);
      lf.push_back(sweep.impacts[k].record.largest_fragment_fraction);
      lff.push_back(sweep.impacts[k].record.largest_free_fragment_fraction);
      pk.push_back(sweep.impacts[k].record.normalised_peak_size);
    }
    const auto& r0 = sweep.impacts[start].record;
    out.push_back({r0.carrier_id, r0.carrier_name, r0.speed_m_s, dem::summarise(cap), dem::summarise(lf), dem::summarise(lff),
                   dem::summarise(pk)});
  }
  return out;
}

void write_group_summaries(io::H5Writer& w, const std::string& g, const std::vector<GroupSummary>& groups) {
  std::vector<std::string> names;
  std::vector<std::int64_t> ids;
  std::vector<double> speeds;
  for (const auto& s : groups) {
    names.push_back(s.carrier);
    ids.push_back(s.carrier_id);
    speeds.push_back(s.speed);
  }
  w.write(g + "/carrier_name", names);
  w.write(g + "/carrier_id", ids);
  w.write(g + "/speed_m_s", speeds);
  w.attribute(g + "/speed_m_s", "meaning",
              std::string("one row per (carrier, speed), carrier-major; per quantity: count, mean, sd (n-1), min, "
                          "q25, median, q75, max over the directions (quantiles: linear, Hyndman-Fan type 7); NaN "
                          "peak sizes (no carrier contact) left out"));
  auto column = [&](const std::string& q, dem::Distribution GroupSummary::*field) {
    std::vector<double> mean, sd, mn, q25, med, q75, mx;
    std::vector<std::int64_t> count;
    for (const auto& s : groups) {
      const dem::Distribution& d = s.*field;
      count.push_back(d.count);
      mean.push_back(d.mean);
      sd.push_back(d.sd);
      mn.push_back(d.min);
      q25.push_back(d.q25);
      med.push_back(d.median);
      q75.push_back(d.q75);
      mx.push_back(d.max);
    }
    w.write(g + "/" + q + "/count", count);
    w.write(g + "/" + q + "/mean", mean);
    w.write(g + "/" + q + "/sd", sd);
    w.write(g + "/" + q + "/min", mn);
    w.write(g + "/" + q + "/q25", q25);
    w.write(g + "/" + q + "/median", med);
    w.write(g + "/" + q + "/q75", q75);
    w.write(g + "/" + q + "/max", mx);
  };
  column("capture_ratio", &GroupSummary::capture);
  column("largest_fragment_fraction", &GroupSummary::largest);
  column("largest_free_fragment_fraction", &GroupSummary::largest_free);
  column("normalised_peak_size", &GroupSummary::peak);
}

// A shard of the sweep: its outcomes for `admix merge`, and its rows of the impact table to look at.
int write_impact_shard(const config::Config& cfg, const CommonOptions& opts, SweepPlan& plan, const Outcomes& outcomes,
                       const std::vector<dem::ImpactOutcome>& impacts, const std::filesystem::path& out_path,
                       const dem::ImpactDef& def, std::chrono::steady_clock::time_point t0) {
  io::H5Writer w(out_path);
  plan.write_shard(w, outcomes);
  std::vector<records::ImpactRecord> records;
  for (const auto& o : impacts) records.push_back(o.record);
  io::write_impact_table(w, records);
  io::RunInfo info;
  info.seeds = {def.master_seed};
  info.threads = def.threads;
  info.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  io::write_provenance(w, &cfg, opts, info);
  w.commit();
  plan.done();
  JsonLine json;
  json.add("shard", opts.shard)
      .add("n_impacts", static_cast<int>(impacts.size()))
      .add("sweep_impacts", dem::impact_count(def))
      .add("output", out_path.string());
  emit(opts, json,
       fmt::format("shard {} of the sweep: {} of its {} impacts (merge the shards with `admix merge OUT SHARDS...`)\nwrote {}",
                   opts.shard, impacts.size(), dem::impact_count(def), out_path.string()));
  return 0;
}

int run_impact_command(const config::Config& cfg, const CommonOptions& opts) {
  const auto t0 = std::chrono::steady_clock::now();
  dem::ImpactDef def = read_impact_def(cfg);
  def.threads = opts.threads > 0 ? opts.threads : omp_get_max_threads();
  const auto out_path = output_path(opts, cfg.string("output.file"));

  // A stored agglomerate is read first (cheap), so its primary bounds a given dt before any
  // work; then the carriers, so that a wrong name fails before an agglomerate is built.
  dem::Agglomerate agg;
  if (cfg.has("agglomerate.file")) {
    agg = io::read_agglomerate(cfg.string("agglomerate.file"));
    check_time_step(cfg, "impact", def.dt, {def.target, agg.primary});
  }
  if (cfg.has("carrier.set")) {
    const std::filesystem::path set = carrier_set_file(cfg, out_path);
    for (const auto& c : read_carrier_set(cfg, set)) def.carriers.push_back(io::impact_target(c));
  }
  if (!cfg.has("agglomerate.file")) agg = build_agglomerate_with_progress(read_agglomerate_def(cfg), opts);
  dem::validate_impact(agg, def);  // before anything is written

  // The impacts this process runs (all, or those a journal, shard or rank leaves it), each
  // journalled as it finishes (sweep.hpp).
  const int total = dem::impact_count(def);
  SweepPlan plan(cfg, opts, "impact", total, out_path);
  // Impacts at different speeds cost differently: the ETA prices each by its speed's own rate.
  std::vector<int> speed_class;
  for (const int k : plan.pending()) speed_class.push_back((k / def.n_directions) % static_cast<int>(def.speeds.size()));
  Progress progress("impacts", {}, speed_class, opts.quiet || !plan.writes());
  dem::run_impacts(agg, def, plan.pending(), [&](int done, int) { progress.update(done); },
                   [&](int k, const dem::ImpactOutcome& o) { plan.finished(k, io::encode_impact_outcome(o)); });
  progress.finish();
  const Outcomes outcomes = plan.collect();
  if (!plan.writes()) return 0;  // an MPI rank other than 0: rank 0 writes
  std::vector<dem::ImpactOutcome> impacts;
  for (const auto& [k, bytes] : outcomes) impacts.push_back(io::decode_impact_outcome(bytes));
  if (plan.shard()) return write_impact_shard(cfg, opts, plan, outcomes, impacts, out_path, def, t0);
  const dem::ImpactSweep sweep = dem::sweep_of(std::move(impacts));

  io::H5Writer w(out_path);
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
      write_snapshots(w, sweep.impacts[k], static_cast<int>(k), agg, def);
  write_carrier_meshes(w, def.carriers);
  const std::string g = "/observables/impact_sweep";
  const std::vector<GroupSummary> groups = summarise_groups(sweep, def);
  write_group_summaries(w, g + "/by_carrier", groups);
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
  plan.done();

  const double capture = mean_of(sweep.impacts, &records::ImpactRecord::capture_ratio);
  const double largest = mean_of(sweep.impacts, &records::ImpactRecord::largest_fragment_fraction);
  const double largest_free = mean_of(sweep.impacts, &records::ImpactRecord::largest_free_fragment_fraction);
  const double damage = mean_of(sweep.impacts, &records::ImpactRecord::damage_ratio);
  double broken_initial = 0.0;
  for (const auto& o : sweep.impacts) broken_initial += o.broken_initial_fraction / static_cast<double>(sweep.impacts.size());
  // Steps per impact, and how many impacts ended at the cap rather than with a steady contact state.
  double steps_mean = 0.0, steps_max = 0.0;
  int at_cap = 0;
  for (const auto& o : sweep.impacts) {
    steps_mean += static_cast<double>(o.record.steps) / static_cast<double>(sweep.impacts.size());
    steps_max = std::max(steps_max, static_cast<double>(o.record.steps));
    if (o.at_max_steps) ++at_cap;
  }
  // The time step per speed (the engine's bounds depend on it) and energy created with no drive.
  std::vector<double> dt_by_speed;
  std::string bound_by_speed, dt_text;
  for (std::size_t si = 0; si < def.speeds.size(); ++si) {
    const dem::ImpactOutcome& o = sweep.impacts[si * static_cast<std::size_t>(def.n_directions)];
    dt_by_speed.push_back(o.dt);
    bound_by_speed += (si ? "," : "") + std::string(dem::dt_bound_name(o.dt_bound));
    dt_text += fmt::format("{}{:.4g} m/s: {}", si ? "; " : "", def.speeds[si], time_step_line(o.dt, o.dt_bound));
  }
  int energy_impacts = 0;
  const dem::ImpactOutcome* first_energy = nullptr;
  for (const auto& o : sweep.impacts) {
    if (o.energy.checks == 0) continue;
    if (!first_energy) first_energy = &o;
    ++energy_impacts;
  }
  if (first_energy)
    fmt::print(stderr, "warning: {} of {} impacts gained energy with no drive (first: {} at {:.4g} m/s, direction {}, "
                       "step {}: +{:.3g} % of its energy scale); lower impact.stroke_fraction, or set "
                       "impact.strict_energy = true to stop at such a step\n",
               energy_impacts, total, first_energy->record.carrier_name, first_energy->record.speed_m_s,
               first_energy->direction_index, first_energy->energy.step, 100.0 * first_energy->energy.relative_rise());
  JsonLine json;
  json.add("n_impacts", total)
      .add("dt_s_by_speed", dt_by_speed)
      .add("dt_bound_by_speed", bound_by_speed)
      .add("energy_created_impacts", energy_impacts)
      .add("capture_ratio_mean", capture)
      .add("largest_fragment_mean", largest)
      .add("largest_free_fragment_mean", largest_free)
      .add("damage_ratio_mean", damage)
      .add("broken_initial_fraction_mean", broken_initial)
      .add("particle_steps_per_s", sweep.particle_steps_per_s())
      .add("particle_steps_per_cpu_s", sweep.particle_steps_per_cpu_s())
      .add("max_overlap_m", max_overlap)
      .add("steps_mean", steps_mean)
      .add("steps_max", steps_max)
      .add("impacts_at_max_steps", at_cap)
      .add("n_primaries", agg.n_particles)
      .add("output", out_path.string());
  {
    std::string names, last;
    std::vector<double> ids, speeds;
    std::vector<double> cm, cs, c25, c50, c75, lm, ls, l25, l50, l75, fm, pm, p50;
    for (const auto& gs : groups) {
      if (ids.empty() || gs.carrier != last) names += (ids.empty() ? "" : ",") + gs.carrier;
      last = gs.carrier;
      ids.push_back(gs.carrier_id);
      speeds.push_back(gs.speed);
      cm.push_back(gs.capture.mean);
      cs.push_back(gs.capture.sd);
      c25.push_back(gs.capture.q25);
      c50.push_back(gs.capture.median);
      c75.push_back(gs.capture.q75);
      lm.push_back(gs.largest.mean);
      ls.push_back(gs.largest.sd);
      l25.push_back(gs.largest.q25);
      l50.push_back(gs.largest.median);
      l75.push_back(gs.largest.q75);
      fm.push_back(gs.largest_free.mean);
      pm.push_back(gs.peak.mean);
      p50.push_back(gs.peak.median);
    }
    std::vector<double> sub_spheres;
    for (const auto& c : def.carriers) sub_spheres.push_back(static_cast<double>(c.radii.size()));
    if (def.carriers.empty()) sub_spheres.push_back(1.0);
    json.add("carrier_names", names)
        .add("carrier_sub_spheres", sub_spheres)
        .add("by_carrier_id", ids)
        .add("by_carrier_speed_m_s", speeds)
        .add("capture_ratio_by_carrier_mean", cm)
        .add("capture_ratio_by_carrier_sd", cs)
        .add("capture_ratio_by_carrier_q25", c25)
        .add("capture_ratio_by_carrier_median", c50)
        .add("capture_ratio_by_carrier_q75", c75)
        .add("largest_fragment_by_carrier_mean", lm)
        .add("largest_fragment_by_carrier_sd", ls)
        .add("largest_fragment_by_carrier_q25", l25)
        .add("largest_fragment_by_carrier_median", l50)
        .add("largest_fragment_by_carrier_q75", l75)
        .add("largest_free_fragment_by_carrier_mean", fm)
        .add("peak_size_by_carrier_mean", pm)
        .add("peak_size_by_carrier_median", p50);
  }

  const std::string target =
      def.carriers.empty() ? fmt::format("a {:.4g} um {} carrier", def.target.radius * 1e6, def.carrier_name)
                           : fmt::format("{} multisphere carrier{}", def.carriers.size(), def.carriers.size() == 1 ? "" : "s");
  std::string summary = fmt::format("{} impacts of a {}-primary agglomerate on {} ({} directions, seed {})\n", total,
                                    agg.n_particles, target, def.n_directions, def.master_seed);
  summary += "  carrier               speed m/s   Delta       capture (sd)       largest (sd)       free largest  damage    fragments  peak\n";
  const std::size_t nd = static_cast<std::size_t>(def.n_directions);
  for (std::size_t gi = 0; gi < groups.size(); ++gi) {
    std::vector<dem::ImpactOutcome> at(sweep.impacts.begin() + static_cast<std::ptrdiff_t>(gi * nd),
                                       sweep.impacts.begin() + static_cast<std::ptrdiff_t>((gi + 1) * nd));
    double frags = 0.0;
    for (const auto& o : at) frags += o.record.n_fragments;
    const GroupSummary& gs = groups[gi];
    summary += fmt::format("  {:<20}  {:<10.4g}  {:<10.4g}  {:<7.4f} ({:<6.4f})  {:<7.4f} ({:<6.4f})  {:<12.4f}  {:<8.4f}  {:<9.1f}  {:.3f}\n",
                           gs.carrier, gs.speed, at.front().record.collision_number, gs.capture.mean, gs.capture.sd,
                           gs.largest.mean, gs.largest.sd, gs.largest_free.mean, mean_of(at, &records::ImpactRecord::damage_ratio),
                           frags / static_cast<double>(at.size()), gs.peak.mean);
  }
  summary += "  time step: " + dt_text + "\n";
  summary += fmt::format("  mean: capture {:.4f}, largest fragment {:.4f} (free or attached), largest free fragment {:.4f}, "
                         "damage {:.4f} (broken initial contacts {:.4f}); max overlap {:.4g} m; {:.4g} particle-steps/s per thread\nwrote {}",
                         capture, largest, largest_free, damage, broken_initial, max_overlap, sweep.particle_steps_per_s(), out_path.string());
  emit(opts, json, summary);
  return 0;
}

}  // namespace

Command make_impact_command() {
  Command c;
  c.name = "impact";
  c.help = "agglomerate impacts on a frozen sphere or multisphere carriers from seeded directions at a list of speeds";
  c.schema = impact_schema;
  c.run = run_impact_command;
  c.validate = validate_impact_config;
  c.resumable = true;
  c.sweep = true;
  c.shardable = true;
  return c;
}

}  // namespace admix::pipeline

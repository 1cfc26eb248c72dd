// SPDX-License-Identifier: MIT
// `admix dispersion CONFIG`: the wall-collision dispersion test (dem_micro/scenes/dispersion.hpp;
// docs/methods/scenes_and_metrics.md#dispersion-test, Paper IV of the thesis). Builds one adhesive unit per carrier
// (the sphere of [carrier], or with carrier.set each named multisphere carrier of a stored set:
// HDF5 from `admix carriers`, or a carriers config built on the fly into
// <output stem>_carriers.h5) and shoots it normally at a plane wall at every speed.
// HDF5, per carrier under G = /dispersion (sphere) or /dispersion/carriers/<name> (set):
// G/unit (built unit: drug positions, metrics before, adhesion energy, site-energy check) and
// G/<speed> per run (dispersion_ratio, energy_ratio, momentum, metrics before and after: contact
// points, layers, spherical histograms, F_C distributions per contact and per drug); particle
// snapshots /particles/[<name>_]v_<speed> (before = the built unit, after);
// /dispersion/summary (carrier x speed tables); provenance. JSON: n_carriers, carrier_names
// (comma-separated), speeds_m_s, and carrier-major lists (one entry per carrier and speed)
// dispersion_ratio, energy_ratio; per carrier adhesion_energy_J, build_steps, contact_force_median_N,
// contact_force_gsd, drug_force_median_N, drug_force_gsd, build_s, impacts_s.
// With dispersion.units_from = MIX.h5 (dem_micro/scenes/dispersion_units.hpp, Paper V of the
// thesis) the units are not built but cut from a mixer result's blend, and every drawn unit is
// shot at every speed. HDF5: /dispersion/fpf (per speed: pooled fpf, bootstrap fpf_low and
// fpf_high, fpf_unit_mean, fines_detached_fraction), /dispersion/units (per unit and [unit,
// speed] tables), /dispersion/source (the blend: frame, counts, free drug and fines, bridges),
// /dispersion/summary as above with one row per unit (unit_<carrier>), particle snapshots
// /particles/unit_<carrier>_v_<speed>. JSON: units_from, frame, n_units, units_with_drug,
// speeds_m_s, fpf, fpf_low, fpf_high, fpf_unit_mean, fines_detached_fraction, confidence, n_drug,
// n_fines, blend_free_drug_fraction, runs_not_settled, dt_s, impacts_s, wall_s, output.
// Built units are a sweep over the runs, carrier-major (pipeline/commands/sweep.hpp): each run
// is journalled as it finishes (--resume builds the units again and shoots only the speeds
// left), --shard i/N runs the runs k with k mod N = i for `admix merge`, and under mpirun the
// ranks share the runs.
#include "pipeline/commands/dem_keys.hpp"
#include "pipeline/commands/dispersion_output.hpp"
#include "pipeline/commands/registry.hpp"
#include "pipeline/commands/validation.hpp"

#include "dem_micro/scenes/dispersion.hpp"
#include "dem_micro/scenes/dispersion_units.hpp"
#include "pipeline/commands/mpi_ranks.hpp"
#include "pipeline/commands/progress.hpp"
#include "pipeline/commands/sweep.hpp"
#include "pipeline/io/carrier_io.hpp"
#include "pipeline/io/dispersion_outcome_bytes.hpp"
#include "pipeline/io/mix_units.hpp"
#include "pipeline/io/particle_snapshots.hpp"
#include "pipeline/io/provenance.hpp"

#include <fmt/format.h>

#include <chrono>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace admix::pipeline {
namespace {

using config::Key;
using config::Schema;
using config::Type;

Schema dispersion_schema() {
  Schema s("dispersion");
  add_species_keys(s, "carrier", 50e-6, "carrier sphere, or with carrier.set the material of the bodies");
  add_species_keys(s, "drug", 1.5e-6, "drug particle");
  s.add(Key{.path = "carrier.name", .type = Type::String, .default_value = std::string("sphere"),
            .doc = "carrier name in the summary (sphere carrier)"});
  add_carrier_set_keys(s, "carriers");
  const dem::DispersionDef d;
  auto real = [&](const std::string& path, const std::string& unit, double def, std::optional<double> min,
                  bool min_ex, const std::string& doc) {
    s.add(Key{.path = path, .type = Type::Real, .unit = unit, .default_value = def, .min = min, .min_exclusive = min_ex,
              .doc = doc});
  };
  auto integer = [&](const std::string& path, std::int64_t def, double min, const std::string& doc) {
    s.add(Key{.path = path, .type = Type::Integer, .default_value = def, .min = min, .doc = doc});
  };
  s.add(Key{.path = "dispersion.gamma_carrier_drug", .type = Type::Real, .unit = "J/m^2", .optional = true,
            .min = 0.0, .doc = "carrier-drug work of adhesion Gamma_cd (default sqrt(Gamma_dd Gamma_cc))"});
  s.add(Key{.path = "dispersion.n_drug", .type = Type::Integer, .default_value = std::int64_t{d.n_drug}, .min = 1.0,
            .doc = "drug particles on the carrier"});
  s.add(Key{.path = "dispersion.speeds", .type = Type::RealList, .unit = "m/s", .default_value = d.speeds, .min = 0.0,
            .min_exclusive = true, .doc = "impact speeds V (normal incidence)", .min_items = 1});
  integer("dispersion.seed", 1, 0.0, "seed of the drug placement");
  real("dispersion.shell_gap", "m", d.shell_gap, 0.0, false,
       "placement shell: smallest gap to the carrier's bounding sphere");
  real("dispersion.shell_thickness", "m", d.shell_thickness, 0.0, true, "placement shell thickness");
  real("dispersion.pull_fraction", "", d.pull_fraction, 0.0, true,
       "pull on an unattached drug towards the carrier centre, fraction of the reference carrier-drug F_C");
  real("dispersion.ke_tolerance", "", d.ke_tolerance, 0.0, true,
       "built when the kinetic energy is below this x n_drug x F_C delta_C (reference carrier-drug contact)");
  integer("dispersion.build_check_interval", d.build_check_interval, 1.0, "steps between build checks");
  integer("dispersion.build_max_steps", d.build_max_steps, 1.0, "cap of the build (error when reached)");
  real("dispersion.wall_gap", "m", d.wall_gap, 0.0, false, "gap between the wall and the lowest possible drug");
  real("dispersion.crush_fraction", "", d.crush_fraction, 0.0, true,
       "a drug whose wall overlap exceeds this x r_drug, or a contact overlap this x R*, is taken out as crushed "
       "(< 0.5)");
  integer("dispersion.impact_check_interval", d.impact_check_interval, 1.0, "steps between end-of-run checks");
  integer("dispersion.stable_checks", d.stable_checks, 1.0,
          "checks after the rebound with the same attached drug that end a run");
  integer("dispersion.impact_max_steps", d.impact_max_steps, 1.0, "cap of steps per run");
  integer("dispersion.polar_bins", d.polar_bins, 1.0,
          "spherical histograms: polar bins (angle from the impact direction, carrier frame)");
  integer("dispersion.azimuth_bins", d.azimuth_bins, 1.0, "spherical histograms: azimuth bins");
  integer("dispersion.force_bins", d.force_bins, 1.0, "bins of the F_C distributions (equal in ln F)");
  add_time_step_keys(s, "dispersion", d.dt_fraction);
  // Units of a mixed blend (dispersion_units.hpp) instead of a built unit.
  const dem::UnitDispersionDef u;
  s.add(Key{.path = "dispersion.units_from", .type = Type::String, .optional = true,
            .doc = "mixer result (HDF5 of `admix mix`) whose carriers, with the drug and fines joined to them, are "
                   "fired at the wall; the materials are the run's, so [carrier], [drug] and the build keys are not "
                   "used"});
  s.add(Key{.path = "dispersion.units_frame", .type = Type::Integer, .default_value = std::int64_t{-1},
            .doc = "frame of /particles/mix the units are cut from (0-based; -1: the last, the end of the drive)"});
  integer("dispersion.n_units", u.n_units, 0.0,
          "units drawn (seeded, without replacement) from the carriers that carry drug; 0: all of them");
  s.add(Key{.path = "dispersion.random_orientation", .type = Type::Boolean, .default_value = u.random_orientation,
            .doc = "turn each unit by a seeded uniform rotation before the impact (false: as it lay in the mixer)"});
  integer("dispersion.bootstrap_samples", u.bootstrap_samples, 1.0,
          "resamples of the units for the interval of the pooled FPF");
  s.add(Key{.path = "dispersion.confidence", .type = Type::Real, .default_value = u.confidence, .min = 0.0, .max = 1.0,
            .min_exclusive = true, .max_exclusive = true, .doc = "level of the bootstrap interval"});
  real("wall.youngs_modulus", "Pa", 2e11, 0.0, true, "wall: Young modulus E");
  s.add(Key{.path = "wall.poisson_ratio", .type = Type::Real, .default_value = 0.3, .min = -1.0, .max = 0.5,
            .min_exclusive = true, .max_exclusive = true, .doc = "wall: Poisson ratio"});
  s.add(Key{.path = "wall.restitution", .type = Type::Real, .default_value = 0.5, .min = 0.0, .max = 1.0,
            .min_exclusive = true, .doc = "wall: restitution coefficient"});
  real("wall.sliding_friction", "", 0.5, 0.0, false, "wall: sliding friction");
  real("wall.work_of_adhesion", "J/m^2", 0.0, 0.0, false, "wall: Gamma with itself (pairs sqrt(Gamma_p Gamma_w))");
  s.add(Key{.path = "output.file", .type = Type::String, .default_value = std::string("dispersion.h5"),
            .doc = "result file (HDF5)"});
  return s;
}

dem::DispersionDef read_def(const config::Config& c, Checks& checks) {
  dem::DispersionDef d;
  d.carrier = read_species(c, "carrier");
  d.drug = read_species(c, "drug");
  if (c.has("dispersion.gamma_carrier_drug")) d.gamma_carrier_drug = c.real("dispersion.gamma_carrier_drug");
  d.n_drug = static_cast<int>(c.integer("dispersion.n_drug"));
  d.speeds = c.reals("dispersion.speeds");
  if (d.speeds.empty()) checks.fail("dispersion.speeds", "at least one impact speed is needed");
  d.seed = static_cast<std::uint64_t>(c.integer("dispersion.seed"));
  d.shell_gap = c.real("dispersion.shell_gap");
  d.shell_thickness = c.real("dispersion.shell_thickness");
  d.pull_fraction = c.real("dispersion.pull_fraction");
  d.ke_tolerance = c.real("dispersion.ke_tolerance");
  d.build_check_interval = c.integer("dispersion.build_check_interval");
  d.build_max_steps = c.integer("dispersion.build_max_steps");
  d.wall_gap = c.real("dispersion.wall_gap");
  d.crush_fraction = c.real("dispersion.crush_fraction");
  d.impact_check_interval = c.integer("dispersion.impact_check_interval");
  d.stable_checks = static_cast<int>(c.integer("dispersion.stable_checks"));
  d.impact_max_steps = c.integer("dispersion.impact_max_steps");
  d.polar_bins = static_cast<int>(c.integer("dispersion.polar_bins"));
  d.azimuth_bins = static_cast<int>(c.integer("dispersion.azimuth_bins"));
  d.force_bins = static_cast<int>(c.integer("dispersion.force_bins"));
  checks.guard("dispersion.dt", [&] { read_time_step(c, "dispersion", d, {d.drug}); });
  d.wall_material.youngs_modulus = c.real("wall.youngs_modulus");
  d.wall_material.poisson_ratio = c.real("wall.poisson_ratio");
  d.wall_material.restitution = c.real("wall.restitution");
  d.wall_material.sliding_friction = c.real("wall.sliding_friction");
  d.wall_work_of_adhesion = c.real("wall.work_of_adhesion");
  if (!(d.crush_fraction < 0.5))
    checks.fail("dispersion.crush_fraction", "must be below 0.5 (the engine's runaway-overlap limit)");
  const double gamma_cd = d.gamma_carrier_drug ? *d.gamma_carrier_drug
                                               : std::sqrt(d.carrier.work_of_adhesion * d.drug.work_of_adhesion);
  if (!(gamma_cd > 0.0) && !c.has("dispersion.units_from"))
    checks.fail(d.gamma_carrier_drug ? "dispersion.gamma_carrier_drug" : "drug.work_of_adhesion",
                "the carrier-drug work of adhesion must be > 0: without it no drug sticks");
  // A load that cannot fit its placement shell is refused now, not after minutes of placing.
  if (!c.has("dispersion.units_from") && d.drug.radius > 0.0 && d.n_drug > dem::shell_capacity(d))
    checks.fail("dispersion.n_drug",
                fmt::format("{} drug particles do not fit the placement shell of a {:.4g} um carrier: it holds at most "
                            "about {} (random sequential addition saturates at packing 0.384); lower n_drug or widen "
                            "dispersion.shell_thickness",
                            d.n_drug, d.carrier.radius * 1e6, dem::shell_capacity(d)));
  return d;
}

dem::DispersionDef read_def(const config::Config& c) {
  Checks checks(c);
  dem::DispersionDef d = read_def(c, checks);
  checks.raise();
  return d;
}

// The set's carriers as dispersion carriers (selection and errors: read_carrier_set).
std::vector<dem::DispersionCarrier> read_carriers(const config::Config& cfg, const std::filesystem::path& file) {
  std::vector<dem::DispersionCarrier> out;
  for (const io::StoredCarrier& sc : read_carrier_set(cfg, file)) out.push_back(io::carrier_body(sc));
  return out;
}

struct CarrierOutcome {
  std::string name;
  dem::DispersionResult result;
  std::size_t carrier = 0;  // index into the carriers
};

// ---- units of a mixed blend (dispersion.units_from) ----

// Keys of a built unit that have no meaning for units cut from a blend: set in the config, they
// are an input error (the blend's materials would silently replace them).
void refuse_build_keys(const config::Config& cfg, Checks& checks) {
  for (const std::string& table : cfg.tables(""))
    if (table == "carrier" || table == "drug")
      checks.fail(table, "with dispersion.units_from the " + table +
                             " and its material come from the mixer result; remove [" + table + "]");
  for (const char* key : {"dispersion.n_drug", "dispersion.gamma_carrier_drug", "dispersion.shell_gap",
                          "dispersion.shell_thickness", "dispersion.pull_fraction", "dispersion.build_max_steps"})
    if (cfg.given(key))
      checks.fail(key, "builds a unit: not used with dispersion.units_from (the units are the blend's)");
}

void refuse_build_keys(const config::Config& cfg) {
  Checks checks(cfg);
  refuse_build_keys(cfg, checks);
  checks.raise();
}


int run_units_command(const config::Config& cfg, const CommonOptions& opts, const dem::DispersionDef& impact) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!opts.shard.empty() || !opts.resume.empty() || !opts.merge_inputs.empty() || mpi::active())
    throw std::invalid_argument("dispersion.units_from: units cut from a blend run as one sweep (no --shard, --resume, "
                                "merge or mpirun); the built units of [carrier] or carrier.set do");
  refuse_build_keys(cfg);
  dem::UnitDispersionDef def;
  def.impact = impact;
  def.n_units = static_cast<int>(cfg.integer("dispersion.n_units"));
  def.random_orientation = cfg.boolean("dispersion.random_orientation");
  def.bootstrap_samples = static_cast<int>(cfg.integer("dispersion.bootstrap_samples"));
  def.confidence = cfg.real("dispersion.confidence");
  const std::string source = cfg.string("dispersion.units_from");
  const auto frame = static_cast<int>(cfg.integer("dispersion.units_frame"));
  // Everything that can be wrong with the input is found before the result file is opened.
  io::MixBlend mix;
  dem::UnitExtraction units;
  try {
    mix = io::read_mix_blend(source, frame);
    units = dem::extract_units(mix.blend);
    dem::validate_unit_dispersion(def, mix.blend.materials);
  } catch (const std::invalid_argument& e) {
    throw config::InputError({cfg.error("dispersion.units_from", e.what())});
  }
  std::vector<int> drawn;
  try {
    drawn = dem::draw_units(units.units, def.n_units, def.impact.seed);
  } catch (const std::invalid_argument& e) {
    throw config::InputError({cfg.error("dispersion.n_units", std::string(e.what()) + " in " + source)});
  }
  if (drawn.empty())
    throw config::InputError({cfg.error("dispersion.units_from", source + ": no carrier of the blend carries drug at frame " +
                                                                     std::to_string(mix.frame))});
  const auto out_path = output_path(opts, cfg.string("output.file"));
  io::H5Writer w(out_path);

  const std::size_t ns = def.impact.speeds.size();
  const std::int64_t per_task = def.impact.impact_max_steps;
  Progress progress("dispersion", static_cast<std::int64_t>(drawn.size() * ns) * per_task, opts.quiet);
  std::vector<std::int64_t> done(drawn.size() * ns, 0);
  std::int64_t total = 0;
  const dem::UnitDispersionResult r =
      dem::run_unit_dispersion(def, mix.blend, units, [&](std::size_t task, std::int64_t step) {
        total += step - done[task];
        done[task] = step;
        progress.update(total);
      });
  progress.finish();
  dispersion_output::write_units(w, r, def);
  const std::string sg = "/dispersion/source";
  w.write(sg + "/units_from", source);
  w.write(sg + "/frame", static_cast<std::int64_t>(mix.frame));
  w.write(sg + "/frame_time_s", mix.time_s);
  w.write(sg + "/drive_time_s", mix.time_s - mix.drive_start_s);
  w.attribute(sg + "/drive_time_s", "meaning", std::string("time of the frame since the drive started"));
  w.write(sg + "/mixer_kind", mix.mixer_kind);
  w.write(sg + "/n_carriers", static_cast<std::int64_t>(mix.blend.n_carriers));
  w.write(sg + "/units_with_drug", static_cast<std::int64_t>(r.eligible_units));
  w.write(sg + "/n_drug", static_cast<std::int64_t>(units.n_drug));
  w.write(sg + "/n_fines", static_cast<std::int64_t>(units.n_fines));
  w.write(sg + "/free_drug", static_cast<std::int64_t>(units.free_drug));
  w.write(sg + "/free_fines", static_cast<std::int64_t>(units.free_fines));
  w.write(sg + "/bridges", static_cast<std::int64_t>(units.bridges));
  w.write(sg + "/contacts", units.contacts);
  w.attribute(sg + "/contacts", "meaning",
              std::string("attached pairs of the blend taken from positions: gap below the pair's JKR pull-off "
                          "stretch delta_C (carrier-carrier pairs left out)"));
  w.write("/dispersion/dt_s", r.dt);

  io::RunInfo info;
  info.seeds = {def.impact.seed};
#ifdef _OPENMP
  info.threads = def.impact.threads > 0 ? def.impact.threads : omp_get_max_threads();
#else
  info.threads = 1;
#endif
  info.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  io::write_provenance(w, &cfg, opts, info);
  w.commit();

  int unit_drug = 0, unit_fines = 0, unsettled = 0;
  double impacts_s = 0.0;
  for (const dem::UnitOutcome& u : r.units) {
    unit_drug += u.n_drug;
    unit_fines += u.n_fines;
    for (const dem::UnitRun& run : u.runs) {
      unsettled += run.settled ? 0 : 1;
      impacts_s += run.wall_s;
    }
  }
  const dem::FpfSummary& f = r.summary;
  JsonLine json;
  json.add("units_from", source)
      .add("frame", mix.frame)
      .add("n_units", static_cast<int>(r.units.size()))
      .add("units_with_drug", r.eligible_units)
      .add("speeds_m_s", def.impact.speeds)
      .add("fpf", f.fpf)
      .add("fpf_low", f.fpf_low)
      .add("fpf_high", f.fpf_high)
      .add("fpf_unit_mean", f.fpf_unit_mean)
      .add("fines_detached_fraction", f.fines_detached)
      .add("confidence", def.confidence)
      .add("n_drug", unit_drug)
      .add("n_fines", unit_fines)
      .add("blend_free_drug_fraction", units.n_drug > 0 ? static_cast<double>(units.free_drug) / units.n_drug : 0.0)
      .add("runs_not_settled", unsettled)
      .add("dt_s", r.dt)
      .add("impacts_s", impacts_s)
      .add("wall_s", info.wall_s)
      .add("output", out_path.string());
  std::string text = fmt::format(
      "blend {} (frame {}, {:.4g} ms into the drive): {} carriers, {} drug ({} free), {} fines ({} free), {} bridges\n"
      "  {} units drawn of {} with drug: {} drug, {} fines; dt {:.3g} s\n"
      "  speed m/s  FPF      {:.0f} % interval      unit mean  fines detached\n",
      source, mix.frame, 1e3 * (mix.time_s - mix.drive_start_s), mix.blend.n_carriers, units.n_drug, units.free_drug,
      units.n_fines, units.free_fines, units.bridges, r.units.size(), r.eligible_units, unit_drug, unit_fines, r.dt,
      100.0 * def.confidence);
  for (std::size_t s = 0; s < ns; ++s)
    text += fmt::format("  {:<9.4g}  {:<7.4f}  [{:.4f}, {:.4f}]    {:<9.4f}  {:.4f}\n", def.impact.speeds[s], f.fpf[s],
                        f.fpf_low[s], f.fpf_high[s], f.fpf_unit_mean[s], f.fines_detached[s]);
  if (unsettled > 0)
    text += fmt::format("  {} runs NOT settled (impact_max_steps reached)\n", unsettled);
  emit(opts, json, text + "wrote " + out_path.string());
  return 0;
}

int run_dispersion_command(const config::Config& cfg, const CommonOptions& opts) {
  const auto t0 = std::chrono::steady_clock::now();
  dem::DispersionDef def = read_def(cfg);
  def.threads = opts.threads;
  if (cfg.has("dispersion.units_from")) return run_units_command(cfg, opts, def);
  dem::validate_dispersion(def);  // before anything is written
  const auto out_path = output_path(opts, cfg.string("output.file"));
  std::vector<dem::DispersionCarrier> bodies;
  if (cfg.has("carrier.set")) bodies = read_carriers(cfg, carrier_set_file(cfg, out_path));
  for (const auto& b : bodies) {
    dem::DispersionDef d = def;
    d.body = b;
    dem::validate_dispersion(d);
  }
  // The sweep's tasks are its runs, carrier-major: task c * n_speeds + s shoots carrier c's unit
  // at speed s. Those this process runs are journalled as they finish (sweep.hpp); a carrier with
  // any of them has its unit built (the same unit whichever runs follow).
  const auto n_speeds = static_cast<std::int64_t>(def.speeds.size());
  const std::size_t n_carriers = bodies.empty() ? 1 : bodies.size();
  SweepPlan plan(cfg, opts, "dispersion", static_cast<std::int64_t>(n_carriers) * n_speeds, out_path);
  std::vector<std::vector<std::size_t>> speeds_of(n_carriers);
  for (const int k : plan.pending())
    speeds_of[static_cast<std::size_t>(k / n_speeds)].push_back(static_cast<std::size_t>(k % n_speeds));
  std::int64_t work = 0;
  for (const auto& v : speeds_of)
    if (!v.empty()) work += def.build_max_steps + static_cast<std::int64_t>(v.size()) * def.impact_max_steps;
  Progress progress("dispersion", work, opts.quiet || !plan.writes());
  std::int64_t base = 0;
  for (std::size_t c = 0; c < n_carriers; ++c) {
    if (speeds_of[c].empty()) continue;
    dem::DispersionDef d = def;
    if (!bodies.empty()) d.body = bodies[c];
    dem::DispersionRuns runs;
    runs.speeds = speeds_of[c];
    runs.finished = [&](std::size_t s, const dem::DispersionResult& partial) {
      dem::DispersionResult one;  // the unit and this run alone: the others may be in flight
      one.unit = partial.unit;
      one.dt = partial.dt;
      one.wall_z_m = partial.wall_z_m;
      one.runs = {partial.runs[s]};
      plan.finished(static_cast<std::int64_t>(c) * n_speeds + static_cast<std::int64_t>(s), io::encode_dispersion_result(one));
    };
    // Progress of a carrier's runs in the order they were asked for.
    std::vector<std::int64_t> slot(def.speeds.size(), 0);
    for (std::size_t j = 0; j < speeds_of[c].size(); ++j) slot[speeds_of[c][j]] = static_cast<std::int64_t>(j);
    dem::run_dispersion(d, [&](int stage, std::int64_t step) {
      progress.update(base + (stage == 0 ? step : def.build_max_steps + slot[static_cast<std::size_t>(stage - 1)] * def.impact_max_steps + step));
    }, runs);
    base += def.build_max_steps + static_cast<std::int64_t>(speeds_of[c].size()) * def.impact_max_steps;
  }
  progress.finish();
  const Outcomes done = plan.collect();
  if (!plan.writes()) return 0;  // an MPI rank other than 0: rank 0 writes
  // Each carrier's result from its runs: the unit from the first (every copy is the same unit).
  std::vector<CarrierOutcome> outcomes;
  for (const auto& [k, bytes] : done) {
    const auto c = static_cast<std::size_t>(k / n_speeds);
    dem::DispersionResult r = io::decode_dispersion_result(bytes);
    if (outcomes.empty() || outcomes.back().carrier != c) {
      outcomes.push_back(CarrierOutcome{bodies.empty() ? cfg.string("carrier.name") : bodies[c].name, r, c});
      outcomes.back().result.runs.clear();
    }
    outcomes.back().result.runs.push_back(std::move(r.runs.front()));
  }
  if (plan.shard()) {
    io::H5Writer w(out_path);
    plan.write_shard(w, done);
    io::RunInfo info;
    info.seeds = {def.seed};
    info.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    io::write_provenance(w, &cfg, opts, info);
    w.commit();
    plan.done();
    JsonLine json;
    json.add("shard", opts.shard).add("n_runs", static_cast<int>(done.size())).add("output", out_path.string());
    emit(opts, json,
         fmt::format("shard {} of the dispersion sweep: {} of its {} runs (carrier x speed); merge the shards with "
                     "`admix merge OUT SHARDS...`\nwrote {}",
                     opts.shard, done.size(), n_carriers * def.speeds.size(), out_path.string()));
    return 0;
  }
  io::H5Writer w(out_path);

  std::vector<std::string> names;
  std::vector<double> ratios, etas, adhesion, build_steps, fc_median, fc_gsd, fd_median, fd_gsd, build_s, impacts_s;
  std::string text;
  for (std::size_t c = 0; c < outcomes.size(); ++c) {
    const auto& o = outcomes[c];
    dem::DispersionDef d = def;
    if (!bodies.empty()) d.body = bodies[c];
    const std::string g = bodies.empty() ? "/dispersion" : "/dispersion/carriers/" + o.name;
    const std::string frames = bodies.empty() ? "" : o.name + "_";
    text += fmt::format("carrier {}:\n", o.name) + dispersion_output::write_carrier(w, g, frames, o.result, d);
    names.push_back(o.name);
    double run_s = 0.0;
    for (const auto& run : o.result.runs) {
      ratios.push_back(run.dispersion_ratio);
      etas.push_back(run.energy_ratio);
      run_s += run.wall_s;
    }
    const auto& m = o.result.unit.metrics;
    adhesion.push_back(o.result.unit.adhesion.total_J);
    build_steps.push_back(static_cast<double>(o.result.unit.steps));
    fc_median.push_back(m.contact_force.median);
    fc_gsd.push_back(m.contact_force.geometric_sd);
    fd_median.push_back(m.drug_force.median);
    fd_gsd.push_back(m.drug_force.geometric_sd);
    build_s.push_back(o.result.unit.build_wall_s);
    impacts_s.push_back(run_s);
  }
  const std::string sg = "/dispersion/summary";
  const std::vector<std::size_t> table_dims{outcomes.size(), def.speeds.size()};
  w.write(sg + "/carrier_names", names);
  w.write(sg + "/speeds_m_s", def.speeds);
  w.write(sg + "/dispersion_ratio", ratios, table_dims);
  w.write(sg + "/energy_ratio", etas, table_dims);
  w.attribute(sg + "/dispersion_ratio", "layout", std::string("[carrier, speed]"));
  w.write(sg + "/adhesion_energy_J", adhesion);
  w.write(sg + "/contact_force_median_N", fc_median);
  w.write(sg + "/contact_force_geometric_sd", fc_gsd);
  w.write(sg + "/drug_force_median_N", fd_median);
  w.write(sg + "/drug_force_geometric_sd", fd_gsd);
  w.write(sg + "/build_s", build_s);
  w.write(sg + "/impacts_s", impacts_s);

  io::RunInfo info;
  info.seeds = {def.seed};
#ifdef _OPENMP
  info.threads = def.threads > 0 ? def.threads : omp_get_max_threads();
#else
  info.threads = 1;
#endif
  info.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  io::write_provenance(w, &cfg, opts, info);
  w.commit();
  plan.done();

  std::string joined;
  for (const auto& n : names) joined += (joined.empty() ? "" : ",") + n;
  JsonLine json;
  json.add("n_carriers", static_cast<int>(outcomes.size()))
      .add("carrier_names", joined)
      .add("speeds_m_s", def.speeds)
      .add("n_runs", static_cast<int>(ratios.size()))
      .add("dispersion_ratio", ratios)
      .add("energy_ratio", etas)
      .add("n_drug", def.n_drug)
      .add("adhesion_energy_J", adhesion)
      .add("build_steps", build_steps)
      .add("contact_force_median_N", fc_median)
      .add("contact_force_gsd", fc_gsd)
      .add("drug_force_median_N", fd_median)
      .add("drug_force_gsd", fd_gsd)
      .add("build_s", build_s)
      .add("impacts_s", impacts_s)
      .add("wall_s", info.wall_s)
      .add("output", out_path.string());
  emit(opts, json, text + "wrote " + out_path.string());
  return 0;
}

// Everything the run checks before its work, collected: the keys, the mixer result of
// units_from (readable, a blend with drug) or the built unit (the scene's own checks, the shell's
// capacity), and the carrier set with each stored body.
std::vector<config::Diagnostic> validate_dispersion_config(const config::Config& cfg) {
  Checks checks(cfg);
  const dem::DispersionDef def = read_def(cfg, checks);
  if (cfg.has("dispersion.units_from")) {
    refuse_build_keys(cfg, checks);
    const std::string source = cfg.string("dispersion.units_from");
    checks.guard("dispersion.units_from", [&] {
      const io::MixBlend mix = io::read_mix_blend(source, static_cast<int>(cfg.integer("dispersion.units_frame")));
      dem::UnitDispersionDef u;
      u.impact = def;
      u.n_units = static_cast<int>(cfg.integer("dispersion.n_units"));
      u.bootstrap_samples = static_cast<int>(cfg.integer("dispersion.bootstrap_samples"));
      u.confidence = cfg.real("dispersion.confidence");
      dem::validate_unit_dispersion(u, mix.blend.materials);
      const dem::UnitExtraction units = dem::extract_units(mix.blend);
      std::vector<int> drawn;
      if (!checks.guard("dispersion.n_units", [&] { drawn = dem::draw_units(units.units, u.n_units, def.seed); })) return;
      if (drawn.empty())
        throw std::invalid_argument(source + ": no carrier of the blend carries drug at frame " + std::to_string(mix.frame));
    });
    return checks.diagnostics();
  }
  if (checks.ok()) checks.guard("dispersion", [&] { dem::validate_dispersion(def); });
  if (cfg.in_file("carrier.set"))
    for (const char* key : {"carrier.radius", "carrier.name"})
      if (cfg.given(key))
        checks.fail(key, "conflicts with carrier.set: the set's carriers have their own sizes and names; remove one of them");
  check_carrier_set(cfg, checks);
  if (checks.ok() && cfg.has("carrier.set") && std::filesystem::path(cfg.string("carrier.set")).extension() != ".toml")
    checks.guard("carrier.set", [&] {
      for (const auto& b : read_carriers(cfg, cfg.string("carrier.set"))) {
        dem::DispersionDef d = def;
        d.body = b;
        dem::validate_dispersion(d);
      }
    });
  return checks.diagnostics();
}

}  // namespace

Command make_dispersion_command() {
  Command c;
  c.name = "dispersion";
  c.help = "wall-collision dispersion test: build an adhesive unit per carrier and shoot it at a wall at a list of speeds";
  c.schema = dispersion_schema;
  c.run = run_dispersion_command;
  c.validate = validate_dispersion_config;
  c.resumable = true;
  c.sweep = true;
  c.shardable = true;
  return c;
}

}  // namespace admix::pipeline

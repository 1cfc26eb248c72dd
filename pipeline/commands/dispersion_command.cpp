// SPDX-License-Identifier: MIT
// `admix dispersion CONFIG`: the wall-collision dispersion test (dem_micro/scenes/dispersion.hpp;
// DESIGN.md §5 "Dispersion test", Paper IV of the thesis). Builds one adhesive unit (carrier
// sphere + drug) and shoots it normally at a plane wall at every speed.
// HDF5: /dispersion/unit (built unit: drug positions, histograms, adhesion energy) and
// /dispersion/<speed> per run (dispersion_ratio, energy_ratio, contact-point and spherical
// histograms before and after), particle snapshots /particles/unit and /particles/v_<speed>
// (before, after), provenance. JSON: n_runs, dispersion_ratio (list), energy_ratio (list).
#include "pipeline/commands/dem_keys.hpp"
#include "pipeline/commands/registry.hpp"

#include "dem_micro/scenes/dispersion.hpp"
#include "pipeline/commands/progress.hpp"
#include "pipeline/io/particle_snapshots.hpp"
#include "pipeline/io/provenance.hpp"

#include <fmt/format.h>

#include <chrono>

namespace admix::pipeline {
namespace {

using config::Key;
using config::Schema;
using config::Type;

Schema dispersion_schema() {
  Schema s("dispersion");
  add_species_keys(s, "carrier", 50e-6, "carrier sphere");
  add_species_keys(s, "drug", 1.5e-6, "drug particle");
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
            .min_exclusive = true, .doc = "impact speeds V (normal incidence)"});
  integer("dispersion.seed", 1, 0.0, "seed of the drug placement");
  real("dispersion.shell_gap", "m", d.shell_gap, 0.0, false, "placement shell: smallest surface gap to the carrier");
  real("dispersion.shell_thickness", "m", d.shell_thickness, 0.0, true, "placement shell thickness");
  real("dispersion.pull_fraction", "", d.pull_fraction, 0.0, true,
       "pull on an unattached drug towards the carrier centre, fraction of the carrier-drug F_C");
  real("dispersion.ke_tolerance", "", d.ke_tolerance, 0.0, true,
       "built when the kinetic energy is below this x n_drug x F_C delta_C (carrier-drug contact)");
  integer("dispersion.build_check_interval", d.build_check_interval, 1.0, "steps between build checks");
  integer("dispersion.build_max_steps", d.build_max_steps, 1.0, "cap of the build (error when reached)");
  real("dispersion.wall_gap", "m", d.wall_gap, 0.0, false, "gap between the wall and the lowest possible drug");
  real("dispersion.crush_fraction", "", d.crush_fraction, 0.0, true,
       "a drug whose wall overlap exceeds this x r_drug is taken out as crushed (< 0.5)");
  integer("dispersion.impact_check_interval", d.impact_check_interval, 1.0, "steps between end-of-run checks");
  integer("dispersion.stable_checks", d.stable_checks, 1.0,
          "checks after the rebound with the same attached drug that end a run");
  integer("dispersion.impact_max_steps", d.impact_max_steps, 1.0, "cap of steps per run");
  integer("dispersion.polar_bins", d.polar_bins, 1.0,
          "spherical histograms: polar bins (angle from the impact direction)");
  integer("dispersion.azimuth_bins", d.azimuth_bins, 1.0, "spherical histograms: azimuth bins");
  s.add(Key{.path = "dispersion.dt", .type = Type::Real, .unit = "s", .optional = true, .min = 0.0,
            .min_exclusive = true, .doc = "time step (default: dt_fraction of the Rayleigh time)"});
  s.add(Key{.path = "dispersion.dt_fraction", .type = Type::Real, .default_value = d.dt_fraction, .min = 0.0,
            .max = 1.0, .min_exclusive = true, .doc = "time step as a fraction of the Rayleigh time"});
  s.add(Key{.path = "dispersion.skin", .type = Type::Real, .unit = "m", .optional = true, .min = 0.0,
            .min_exclusive = true, .doc = "Verlet skin (default: the engine's)"});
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

dem::DispersionDef read_def(const config::Config& c) {
  dem::DispersionDef d;
  d.carrier = read_species(c, "carrier");
  d.drug = read_species(c, "drug");
  if (c.has("dispersion.gamma_carrier_drug")) d.gamma_carrier_drug = c.real("dispersion.gamma_carrier_drug");
  d.n_drug = static_cast<int>(c.integer("dispersion.n_drug"));
  d.speeds = c.reals("dispersion.speeds");
  if (d.speeds.empty()) throw config::InputError({c.error("dispersion.speeds", "at least one impact speed is needed")});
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
  if (c.has("dispersion.dt")) d.dt = c.real("dispersion.dt");
  d.dt_fraction = c.real("dispersion.dt_fraction");
  if (c.has("dispersion.skin")) d.skin = c.real("dispersion.skin");
  d.wall_material.youngs_modulus = c.real("wall.youngs_modulus");
  d.wall_material.poisson_ratio = c.real("wall.poisson_ratio");
  d.wall_material.restitution = c.real("wall.restitution");
  d.wall_material.sliding_friction = c.real("wall.sliding_friction");
  d.wall_work_of_adhesion = c.real("wall.work_of_adhesion");
  if (!(d.crush_fraction < 0.5))
    throw config::InputError(
        {c.error("dispersion.crush_fraction", "must be below 0.5 (the engine's runaway-overlap limit)")});
  const double gamma_cd = d.gamma_carrier_drug ? *d.gamma_carrier_drug
                                               : std::sqrt(d.carrier.work_of_adhesion * d.drug.work_of_adhesion);
  if (!(gamma_cd > 0.0))
    throw config::InputError({c.error(d.gamma_carrier_drug ? "dispersion.gamma_carrier_drug" : "drug.work_of_adhesion",
                                      "the carrier-drug work of adhesion must be > 0: without it no drug sticks")});
  return d;
}

void write_metrics(io::H5Writer& w, const std::string& g, const dem::UnitMetrics& m, const dem::DispersionDef& d) {
  const auto pb = static_cast<std::size_t>(d.polar_bins);
  const auto ab = static_cast<std::size_t>(d.azimuth_bins);
  w.write(g + "/n_attached", static_cast<std::int64_t>(m.n_attached));
  w.write(g + "/n_detached", static_cast<std::int64_t>(m.n_detached));
  w.write(g + "/carrier_drug_contacts", m.carrier_drug_contacts);
  w.write(g + "/drug_drug_contacts", m.drug_drug_contacts);
  w.write(g + "/contact_points", std::vector<std::int64_t>(m.contact_points.begin(), m.contact_points.end()));
  w.attribute(g + "/contact_points", "meaning",
              std::string("attached drug with 0 (held through other drug), 1, 2, 3+ contacts with the carrier"));
  w.write(g + "/drug_histogram", m.drug_histogram, {pb, ab});
  w.attribute(g + "/drug_histogram", "meaning",
              std::string("attached drug per bin [polar, azimuth]; polar angle of the drug centre from the impact "
                          "direction (-z) uniform in [0, pi], azimuth from +x uniform in [0, 2 pi)"));
  w.write(g + "/force_histogram", m.force_histogram, {pb, ab});
  w.attribute(g + "/force_histogram", "meaning",
              std::string("sum of the carrier-contact pull-off forces 1.5 pi Gamma R* of the attached drug per bin"));
  w.attribute(g + "/force_histogram", "unit", std::string("N"));
}

void append_frame(io::H5Writer& w, const std::string& group, const dem::ParticleState& s, const dem::DispersionDef& d) {
  io::ParticleFrame f;
  f.step = s.step;
  f.time = s.time;
  for (std::size_t k = 0; k < s.position.size(); ++k) {
    f.position.insert(f.position.end(), {s.position[k][0], s.position[k][1], s.position[k][2]});
    f.velocity.insert(f.velocity.end(), {s.velocity[k][0], s.velocity[k][1], s.velocity[k][2]});
    const bool is_drug = static_cast<int>(k) < d.n_drug;
    f.radius.push_back(is_drug ? d.drug.radius : d.carrier.radius);
    f.species.push_back(is_drug ? 0 : 1);
    f.id.push_back(static_cast<std::int64_t>(k));
  }
  io::append_particle_frame(w, group, f);
}

int run_dispersion_command(const config::Config& cfg, const CommonOptions& opts) {
  const auto t0 = std::chrono::steady_clock::now();
  const dem::DispersionDef def = read_def(cfg);
  dem::validate_dispersion(def);  // before anything is written
  const auto out_path = output_path(opts, cfg.string("output.file"));
  io::H5Writer w(out_path);

  const auto n_speeds = static_cast<std::int64_t>(def.speeds.size());
  Progress progress("dispersion", def.build_max_steps + n_speeds * def.impact_max_steps, opts.quiet);
  const dem::DispersionResult r = dem::run_dispersion(def, [&](int stage, std::int64_t step) {
    progress.update(stage == 0 ? step : def.build_max_steps + (stage - 1) * def.impact_max_steps + step);
  });
  progress.finish();

  const std::string u = "/dispersion/unit";
  std::vector<double> xs;
  for (const auto& x : r.unit.drug_positions) xs.insert(xs.end(), {x[0], x[1], x[2]});
  w.write(u + "/drug_positions", xs, {r.unit.drug_positions.size(), 3});
  w.write(u + "/build_steps", r.unit.steps);
  w.write(u + "/kinetic_energy_J", r.unit.kinetic_energy_J);
  w.write(u + "/ke_limit_J", r.unit.ke_limit_J);
  w.write(u + "/adhesion_energy_J", r.unit.adhesion.total_J);
  w.write(u + "/adhesion_energy_carrier_drug_J", r.unit.adhesion.carrier_drug_J);
  w.write(u + "/adhesion_energy_drug_drug_J", r.unit.adhesion.drug_drug_J);
  w.attribute(u + "/adhesion_energy_J", "meaning",
              std::string("sum over touching carrier-drug and drug-drug contacts of the JKR work of separation from "
                          "the zero-load point to pull-off, each with its own R*: -jkr_energy(delta(a0))"));
  w.write(u + "/carrier_mass_kg", r.unit.carrier_mass_kg);
  w.write(u + "/drug_mass_kg", r.unit.drug_mass_kg);
  w.write(u + "/dt_s", r.dt);
  w.write(u + "/wall_z_m", r.wall_z_m);
  write_metrics(w, u + "/before", r.unit.metrics, def);

  std::vector<double> ratios, etas;
  std::string table =
      "  speed m/s  eta         dispersion  attached  crushed  contacts 0/1/2/3+  steps   rebound m/s\n";
  for (std::size_t k = 0; k < r.runs.size(); ++k) {
    const dem::DispersionRun& run = r.runs[k];
    const std::string name = fmt::format("{:.6g}", run.speed_m_s);
    const std::string g = "/dispersion/" + name;
    w.write(g + "/speed_m_s", run.speed_m_s);
    w.write(g + "/impact_energy_J", run.impact_energy_J);
    w.write(g + "/dispersion_ratio", run.dispersion_ratio);
    w.write(g + "/energy_ratio", run.energy_ratio);
    w.write(g + "/n_crushed", static_cast<std::int64_t>(run.n_crushed));
    w.write(g + "/rebounded", static_cast<std::int64_t>(run.rebounded ? 1 : 0));
    w.write(g + "/settled", static_cast<std::int64_t>(run.settled ? 1 : 0));
    w.write(g + "/carrier_rebound_velocity_m_s", run.carrier_rebound_velocity_m_s);
    w.write(g + "/max_overlap_m", run.max_overlap_m);
    w.write(g + "/steps", run.steps);
    write_metrics(w, g + "/before", r.unit.metrics, def);
    write_metrics(w, g + "/after", run.after, def);
    const std::string frames = "v_" + name;
    append_frame(w, frames, run.state_before, def);
    append_frame(w, frames, run.state_after, def);
    ratios.push_back(run.dispersion_ratio);
    etas.push_back(run.energy_ratio);
    const auto& cp = run.after.contact_points;
    table += fmt::format("  {:<9.4g}  {:<10.4g}  {:<10.4f}  {:<8d}  {:<7d}  {}/{}/{}/{}{:>10}  {:<7d} {:.3g}{}\n",
                         run.speed_m_s, run.energy_ratio, run.dispersion_ratio, run.after.n_attached, run.n_crushed,
                         cp[0], cp[1], cp[2], cp[3], "", run.steps, run.carrier_rebound_velocity_m_s,
                         run.settled ? "" : " (NOT settled: impact_max_steps reached)");
  }

  io::RunInfo info;
  info.seeds = {def.seed};
  info.threads = 1;
  info.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  io::write_provenance(w, &cfg, opts, info);
  w.commit();

  JsonLine json;
  json.add("n_runs", static_cast<int>(r.runs.size()))
      .add("dispersion_ratio", ratios)
      .add("energy_ratio", etas)
      .add("n_drug", def.n_drug)
      .add("adhesion_energy_J", r.unit.adhesion.total_J)
      .add("build_steps", r.unit.steps)
      .add("wall_s", info.wall_s)
      .add("output", out_path.string());
  const auto& cp = r.unit.metrics.contact_points;
  const std::string summary = fmt::format(
      "adhesive unit: {} drug on a {:.4g} m carrier, built in {} steps (kinetic energy {:.3g} J < {:.3g} J), "
      "contacts carrier-drug {} drug-drug {}, contact points 0/1/2/3+ {}/{}/{}/{}, adhesion energy {:.4g} J\n"
      "{}wrote {}",
      def.n_drug, def.carrier.radius, r.unit.steps, r.unit.kinetic_energy_J, r.unit.ke_limit_J,
      r.unit.metrics.carrier_drug_contacts, r.unit.metrics.drug_drug_contacts, cp[0], cp[1], cp[2], cp[3],
      r.unit.adhesion.total_J, table, out_path.string());
  emit(opts, json, summary);
  return 0;
}

}  // namespace

Command make_dispersion_command() {
  Command c;
  c.name = "dispersion";
  c.help = "wall-collision dispersion test: build an adhesive unit and shoot it at a wall at a list of speeds";
  c.schema = dispersion_schema;
  c.run = run_dispersion_command;
  return c;
}

}  // namespace admix::pipeline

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

void write_distribution(io::H5Writer& w, const std::string& g, const dem::ForceDistribution& f, const std::string& what) {
  w.write(g + "/values_N", f.values);
  w.attribute(g + "/values_N", "meaning", what);
  w.write(g + "/median_N", f.median);
  w.write(g + "/geometric_mean_N", f.geometric_mean);
  w.write(g + "/geometric_sd", f.geometric_sd);
  w.attribute(g + "/geometric_sd", "definition", std::string("exp(sample sd of ln F)"));
  w.write(g + "/min_N", f.min);
  w.write(g + "/max_N", f.max);
  w.write(g + "/bin_edges_N", f.bin_edges);
  w.write(g + "/counts", f.counts);
  w.attribute(g + "/counts", "meaning", std::string("values per bin; bins equal in ln F between min and max"));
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
              std::string("attached drug with 0 (held through other drug), 1, 2, 3+ contacts with the carrier (a drug "
                          "touching two sub-spheres of a body has 2)"));
  w.write(g + "/drug_histogram", m.drug_histogram, {pb, ab});
  w.attribute(g + "/drug_histogram", "meaning",
              std::string("attached drug per bin [polar, azimuth] in the carrier frame (body frame of a multisphere "
                          "carrier, aligned with the world at impact; world axes for a sphere); polar angle of the drug "
                          "centre from the frame's -z (the impact direction) uniform in [0, pi], azimuth from +x "
                          "uniform in [0, 2 pi)"));
  w.write(g + "/force_histogram", m.force_histogram, {pb, ab});
  w.attribute(g + "/force_histogram", "meaning",
              std::string("sum of the carrier-contact pull-off forces 1.5 pi Gamma R* of the attached drug per bin"));
  w.attribute(g + "/force_histogram", "unit", std::string("N"));
  w.write(g + "/layers", m.layers);
  w.attribute(g + "/layers", "meaning",
              std::string("attached drug per layer 1, 2, ...: layer i holds a drug whose centre is within (2i - 1) "
                          "r_drug of the carrier surface (distance to the sphere union for a body)"));
  w.write(g + "/coated", static_cast<std::int64_t>(m.coated ? 1 : 0));
  write_distribution(w, g + "/contact_force", m.contact_force,
                     "F_C = 1.5 pi Gamma R* of every carrier contact of an attached drug, own R* and site Gamma");
  write_distribution(w, g + "/drug_force", m.drug_force,
                     "per attached drug with carrier contacts: the sum of F_C over its carrier contacts");
  w.write(g + "/contact_force/r_star_m", m.contact_r_star);
  w.write(g + "/contact_force/gamma_J_m2", m.contact_gamma);
  w.write(g + "/contact_force/site", m.contact_site);
  w.attribute(g + "/contact_force/site", "meaning", std::string("carrier sub-sphere of the contact (0-based)"));
}

void append_frame(io::H5Writer& w, const std::string& group, const dem::ParticleState& s, const dem::DispersionDef& d) {
  io::ParticleFrame f;
  f.step = s.step;
  f.time = s.time;
  for (std::size_t k = 0; k < s.position.size(); ++k) {
    f.position.insert(f.position.end(), {s.position[k][0], s.position[k][1], s.position[k][2]});
    f.velocity.insert(f.velocity.end(), {s.velocity[k][0], s.velocity[k][1], s.velocity[k][2]});
    const int id = static_cast<int>(k);
    const bool is_drug = id < d.n_drug;
    f.radius.push_back(is_drug ? d.drug.radius : (d.body ? d.body->radii[k - static_cast<std::size_t>(d.n_drug)]
                                                         : d.carrier.radius));
    f.species.push_back(is_drug ? 0 : 1);
    f.id.push_back(static_cast<std::int64_t>(k));
  }
  io::append_particle_frame(w, group, f);
}

std::vector<double> xyz(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

void write_site_check(io::H5Writer& w, const std::string& g, const dem::SiteEnergyCheck& c) {
  w.write(g + "/input_median_J_m2", c.input_median);
  w.write(g + "/input_geometric_sd", c.input_geometric_sd);
  w.write(g + "/sites_median_J_m2", c.sites.median);
  w.write(g + "/sites_geometric_sd", c.sites.geometric_sd);
  w.write(g + "/contacted_sites_median_J_m2", c.contacted.median);
  w.write(g + "/contacted_sites_geometric_sd", c.contacted.geometric_sd);
  w.write(g + "/distinct_sites_touched", static_cast<std::int64_t>(c.distinct_sites));
  w.write(g + "/r_star_median_m", c.r_star.median);
  w.write(g + "/r_star_geometric_sd", c.r_star.geometric_sd);
  w.write(g + "/predicted_force_median_N", c.predicted_median_N);
  w.write(g + "/predicted_force_geometric_sd", c.predicted_geometric_sd);
  w.write(g + "/measured_force_median_N", c.measured_median_N);
  w.write(g + "/measured_force_geometric_sd", c.measured_geometric_sd);
  w.attribute(g + "/predicted_force_geometric_sd", "definition",
              std::string("exp(sqrt(ln^2(input gsd) / 4 + var ln R*)): F_C = 1.5 pi Gamma_cd sqrt(Gamma_site / "
                          "Gamma_cc) R*, site and R* independent"));
}

struct CarrierOutcome {
  std::string name;
  dem::DispersionResult result;
  std::size_t carrier = 0;  // index into the carriers
};

// Writes one carrier's unit and runs under g; returns its text table.
std::string write_carrier(io::H5Writer& w, const std::string& g, const std::string& frames_prefix,
                          const dem::DispersionResult& r, const dem::DispersionDef& def) {
  const std::string u = g + "/unit";
  std::vector<double> xs;
  for (const auto& x : r.unit.drug_positions) xs.insert(xs.end(), {x[0], x[1], x[2]});
  w.write(u + "/drug_positions", xs, {r.unit.drug_positions.size(), 3});
  w.write(u + "/build_steps", r.unit.steps);
  w.write(u + "/build_s", r.unit.build_wall_s);
  w.write(u + "/kinetic_energy_J", r.unit.kinetic_energy_J);
  w.write(u + "/ke_limit_J", r.unit.ke_limit_J);
  w.write(u + "/adhesion_energy_J", r.unit.adhesion.total_J);
  w.write(u + "/adhesion_energy_carrier_drug_J", r.unit.adhesion.carrier_drug_J);
  w.write(u + "/adhesion_energy_drug_drug_J", r.unit.adhesion.drug_drug_J);
  w.attribute(u + "/adhesion_energy_J", "meaning",
              std::string("sum over touching carrier-drug and drug-drug contacts of the JKR work of separation from "
                          "the zero-load point to pull-off, each with its own R* (and site Gamma): "
                          "-jkr_energy(delta(a0))"));
  w.write(u + "/carrier_mass_kg", r.unit.carrier_mass_kg);
  w.write(u + "/drug_mass_kg", r.unit.drug_mass_kg);
  w.write(u + "/bounding_radius_m", r.unit.bounding_radius_m);
  w.write(u + "/dt_s", r.dt);
  w.write(u + "/wall_z_m", r.wall_z_m);
  write_metrics(w, u + "/before", r.unit.metrics, def);
  if (r.unit.site_energy) write_site_check(w, u + "/site_energy", *r.unit.site_energy);
  if (def.body) {
    w.write(u + "/sub_sphere_count", static_cast<std::int64_t>(def.body->radii.size()));
    if (!def.body->site_work_of_adhesion.empty())
      w.write(u + "/site_work_of_adhesion_J_m2", def.body->site_work_of_adhesion);
  }

  std::string table =
      "  speed m/s  eta         dispersion  attached  crushed  contacts 0/1/2/3+  steps   rebound m/s  spin rad/s  wall s\n";
  for (const dem::DispersionRun& run : r.runs) {
    const std::string name = fmt::format("{:.6g}", run.speed_m_s);
    const std::string rg = g + "/" + name;
    w.write(rg + "/speed_m_s", run.speed_m_s);
    w.write(rg + "/impact_energy_J", run.impact_energy_J);
    w.write(rg + "/dispersion_ratio", run.dispersion_ratio);
    w.write(rg + "/energy_ratio", run.energy_ratio);
    w.write(rg + "/n_crushed", static_cast<std::int64_t>(run.n_crushed));
    w.write(rg + "/rebounded", static_cast<std::int64_t>(run.rebounded ? 1 : 0));
    w.write(rg + "/settled", static_cast<std::int64_t>(run.settled ? 1 : 0));
    w.write(rg + "/carrier_rebound_velocity_m_s", run.carrier_rebound_velocity_m_s);
    w.write(rg + "/carrier_omega_after_rad_s", xyz(run.carrier_omega_after));
    w.write(rg + "/momentum_before_kg_m_s", xyz(run.momentum_before));
    const Eigen::Quaterniond& q = run.state_after.carrier_orientation;
    w.write(rg + "/carrier_orientation_after_wxyz", std::vector<double>{q.w(), q.x(), q.y(), q.z()});
    w.attribute(rg + "/carrier_orientation_after_wxyz", "meaning",
                std::string("body -> world rotation of the carrier at the end (identity at impact; sphere: not tracked)"));
    w.write(rg + "/carrier_position_after_m", xyz(run.state_after.carrier_position));
    w.write(rg + "/max_overlap_m", run.max_overlap_m);
    w.write(rg + "/steps", run.steps);
    w.write(rg + "/wall_s", run.wall_s);
    write_metrics(w, rg + "/before", r.unit.metrics, def);
    write_metrics(w, rg + "/after", run.after, def);
    const std::string frames = frames_prefix + "v_" + name;
    append_frame(w, frames, run.state_before, def);
    append_frame(w, frames, run.state_after, def);
    const auto& cp = run.after.contact_points;
    table += fmt::format("  {:<9.4g}  {:<10.4g}  {:<10.4f}  {:<8d}  {:<7d}  {:<18}  {:<7d} {:<12.3g} {:<11.3g} {:.1f}{}\n",
                         run.speed_m_s, run.energy_ratio, run.dispersion_ratio, run.after.n_attached, run.n_crushed,
                         fmt::format("{}/{}/{}/{}", cp[0], cp[1], cp[2], cp[3]), run.steps,
                         run.carrier_rebound_velocity_m_s, run.carrier_omega_after.norm(), run.wall_s,
                         run.settled ? "" : " (NOT settled: impact_max_steps reached)");
  }
  const auto& cp = r.unit.metrics.contact_points;
  const auto& m = r.unit.metrics;
  std::string head = fmt::format(
      "  unit: {} drug, bounding radius {:.4g} um, built in {} steps ({:.1f} s; kinetic energy {:.3g} J < {:.3g} J), "
      "contacts carrier-drug {} drug-drug {}, contact points 0/1/2/3+ {}/{}/{}/{}, layers {}, adhesion energy {:.4g} J\n"
      "  F_C per contact: median {:.4g} N, gsd {:.4g}; per drug: median {:.4g} N, gsd {:.4g}\n",
      def.n_drug, r.unit.bounding_radius_m * 1e6, r.unit.steps, r.unit.build_wall_s, r.unit.kinetic_energy_J,
      r.unit.ke_limit_J, m.carrier_drug_contacts, m.drug_drug_contacts, cp[0], cp[1], cp[2], cp[3], m.layers.size(),
      r.unit.adhesion.total_J, m.contact_force.median, m.contact_force.geometric_sd, m.drug_force.median,
      m.drug_force.geometric_sd);
  if (r.unit.site_energy) {
    const auto& c = *r.unit.site_energy;
    head += fmt::format(
        "  site Gamma: input median {:.4g} J/m^2 gsd {:.4g}; drawn gsd {:.4g}; at contacts gsd {:.4g} ({} sites); "
        "R* gsd {:.4g}; F_C predicted median {:.4g} N gsd {:.4g}, measured {:.4g} N gsd {:.4g}\n",
        c.input_median, c.input_geometric_sd, c.sites.geometric_sd, c.contacted.geometric_sd, c.distinct_sites,
        c.r_star.geometric_sd, c.predicted_median_N, c.predicted_geometric_sd, c.measured_median_N,
        c.measured_geometric_sd);
  }
  return head + table;
}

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

void write_units(io::H5Writer& w, const dem::UnitDispersionResult& r, const dem::UnitDispersionDef& def) {
  const std::string g = "/dispersion/units";
  const std::size_t nu = r.units.size(), ns = def.impact.speeds.size();
  const std::vector<std::size_t> dims{nu, ns};
  std::vector<std::int64_t> carrier, n_drug, n_fines, direct, contacts, cut;
  std::vector<double> m_c, m_d, m_f, adhesion, wall_z, rotation;
  std::vector<double> fpf, eta, rebound, overlap, wall_s;
  std::vector<std::int64_t> det_d, det_f, crushed, settled, rebounded, steps;
  for (const dem::UnitOutcome& u : r.units) {
    carrier.push_back(u.carrier);
    n_drug.push_back(u.n_drug);
    n_fines.push_back(u.n_fines);
    direct.push_back(u.direct_drug);
    contacts.push_back(u.n_contacts);
    cut.push_back(u.cut_contacts);
    m_c.push_back(u.carrier_mass_kg);
    m_d.push_back(u.drug_mass_kg);
    m_f.push_back(u.fines_mass_kg);
    adhesion.push_back(u.adhesion_energy_J);
    wall_z.push_back(u.wall_z_m);
    rotation.insert(rotation.end(), {u.rotation.w(), u.rotation.x(), u.rotation.y(), u.rotation.z()});
    for (const dem::UnitRun& run : u.runs) {
      fpf.push_back(run.fpf);
      eta.push_back(run.energy_ratio);
      det_d.push_back(run.drug_detached);
      det_f.push_back(run.fines_detached);
      crushed.push_back(run.n_crushed);
      settled.push_back(run.settled ? 1 : 0);
      rebounded.push_back(run.rebounded ? 1 : 0);
      steps.push_back(run.steps);
      rebound.push_back(run.carrier_rebound_velocity_m_s);
      overlap.push_back(run.max_overlap_m);
      wall_s.push_back(run.wall_s);
    }
  }
  w.write(g + "/speeds_m_s", def.impact.speeds);
  w.write(g + "/carrier", carrier);
  w.attribute(g + "/carrier", "meaning", std::string("carrier index in the mixer result of each unit (row)"));
  w.write(g + "/n_drug", n_drug);
  w.write(g + "/n_fines", n_fines);
  w.write(g + "/direct_drug", direct);
  w.attribute(g + "/direct_drug", "meaning", std::string("drug of the unit touching its carrier (the rest is held "
                                                         "through other drug or fines)"));
  w.write(g + "/n_contacts", contacts);
  w.write(g + "/cut_contacts", cut);
  w.attribute(g + "/cut_contacts", "meaning",
              std::string("contacts of the unit's drug and fines with other carriers in the blend, cut (bridges)"));
  w.write(g + "/carrier_mass_kg", m_c);
  w.write(g + "/drug_mass_kg", m_d);
  w.write(g + "/fines_mass_kg", m_f);
  w.write(g + "/adhesion_energy_J", adhesion);
  w.write(g + "/wall_z_m", wall_z);
  w.write(g + "/rotation_wxyz", rotation, {nu, 4});
  w.attribute(g + "/rotation_wxyz", "meaning",
              std::string("rotation applied to the unit as it lay in the blend, about its carrier centre"));
  w.write(g + "/fpf", fpf, dims);
  w.attribute(g + "/fpf", "meaning", std::string("[unit, speed]: detached drug mass / drug mass of the unit"));
  w.write(g + "/energy_ratio", eta, dims);
  w.write(g + "/drug_detached", det_d, dims);
  w.write(g + "/fines_detached", det_f, dims);
  w.write(g + "/n_crushed", crushed, dims);
  w.write(g + "/settled", settled, dims);
  w.write(g + "/rebounded", rebounded, dims);
  w.write(g + "/steps", steps, dims);
  w.write(g + "/carrier_rebound_velocity_m_s", rebound, dims);
  w.write(g + "/max_overlap_m", overlap, dims);
  w.write(g + "/wall_s", wall_s, dims);
  const dem::FpfSummary& f = r.summary;
  const std::string fg = "/dispersion/fpf";
  w.write(fg + "/speeds_m_s", def.impact.speeds);
  w.write(fg + "/fpf", f.fpf);
  w.attribute(fg + "/fpf", "meaning",
              std::string("per speed: detached drug mass over all units / drug mass over all units"));
  w.write(fg + "/fpf_low", f.fpf_low);
  w.write(fg + "/fpf_high", f.fpf_high);
  w.attribute(fg + "/fpf_low", "meaning",
              std::string("percentile bootstrap interval of the pooled FPF, units resampled with replacement"));
  w.write(fg + "/confidence", def.confidence);
  w.write(fg + "/bootstrap_samples", static_cast<std::int64_t>(def.bootstrap_samples));
  w.write(fg + "/fpf_unit_mean", f.fpf_unit_mean);
  w.write(fg + "/fines_detached_fraction", f.fines_detached);
  w.attribute(fg + "/fines_detached_fraction", "meaning",
              std::string("per speed: detached fines mass over all units / fines mass over all units"));
  w.write(fg + "/n_units", static_cast<std::int64_t>(nu));
  // The [carrier, speed] tables `admix plot dispersion` reads, one row per unit.
  std::vector<std::string> names;
  for (const dem::UnitOutcome& u : r.units) names.push_back("unit_" + std::to_string(u.carrier));
  w.write("/dispersion/summary/carrier_names", names);
  w.write("/dispersion/summary/speeds_m_s", def.impact.speeds);
  w.write("/dispersion/summary/dispersion_ratio", fpf, dims);
  w.write("/dispersion/summary/energy_ratio", eta, dims);
  w.attribute("/dispersion/summary/dispersion_ratio", "layout", std::string("[unit, speed]"));
  for (std::size_t k = 0; k < nu; ++k) {
    const dem::UnitOutcome& u = r.units[k];
    for (const dem::UnitRun& run : u.runs) {
      const std::string frames = fmt::format("{}_v_{:.6g}", names[k], run.speed_m_s);
      for (const dem::ParticleState* st : {&run.state_before, &run.state_after}) {
        io::ParticleFrame pf;
        pf.step = st->step;
        pf.time = st->time;
        for (std::size_t p = 0; p < st->position.size(); ++p) {
          pf.position.insert(pf.position.end(), {st->position[p].x(), st->position[p].y(), st->position[p].z()});
          pf.velocity.insert(pf.velocity.end(), {st->velocity[p].x(), st->velocity[p].y(), st->velocity[p].z()});
          pf.radius.push_back(u.radius[p]);
          pf.species.push_back(u.role[p]);
          pf.id.push_back(static_cast<std::int64_t>(p));
        }
        io::append_particle_frame(w, frames, pf);
      }
    }
  }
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
  write_units(w, r, def);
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
    text += fmt::format("carrier {}:\n", o.name) + write_carrier(w, g, frames, o.result, d);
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

// SPDX-License-Identifier: MIT
// `admix agglomerate CONFIG`: builds an agglomerate (dem_micro/scenes/agglomerate.hpp; DESIGN.md
// §5) and stores it for reuse (pipeline/io/agglomerate_io.hpp). JSON: n_particles,
// radius_of_gyration_m, packing_fraction, coordination_number (plus converged, steps, output).
// The [primary] and [agglomerate] keys are shared with `admix impact`, which builds one the same
// way when it is not given a stored file.
#include "pipeline/commands/registry.hpp"

#include "dem_micro/scenes/agglomerate.hpp"
#include "pipeline/commands/progress.hpp"
#include "pipeline/io/agglomerate_io.hpp"
#include "pipeline/io/provenance.hpp"

#include <fmt/format.h>

#include <chrono>

namespace admix::pipeline {

using config::Key;
using config::Schema;
using config::Type;

// Material and size keys of a sphere species under `prefix` (shared with impact_command.cpp).
void add_species_keys(Schema& s, const std::string& prefix, double radius, const std::string& what) {
  auto real = [&](const std::string& name, const std::string& unit, double def, std::optional<double> min,
                  std::optional<double> max, bool min_ex, bool max_ex, const std::string& doc) {
    s.add(Key{.path = prefix + "." + name, .type = Type::Real, .unit = unit, .default_value = def, .min = min,
              .max = max, .min_exclusive = min_ex, .max_exclusive = max_ex, .doc = what + ": " + doc});
  };
  real("radius", "m", radius, 0.0, std::nullopt, true, false, "sphere radius");
  real("density", "kg/m^3", 1500.0, 0.0, std::nullopt, true, false, "density");
  real("youngs_modulus", "Pa", 1e8, 0.0, std::nullopt, true, false, "Young modulus E");
  real("poisson_ratio", "", 0.3, -1.0, 0.5, true, true, "Poisson ratio nu, in (-1, 0.5)");
  real("restitution", "", 0.5, 0.0, 1.0, true, false, "restitution coefficient e, in (0, 1]");
  real("sliding_friction", "", 0.5, 0.0, std::nullopt, false, false, "sliding friction mu_s");
  real("rolling_friction", "", 0.0, 0.0, std::nullopt, false, false, "rolling friction mu_r (times R*)");
  real("work_of_adhesion", "J/m^2", 0.02, 0.0, std::nullopt, false, false,
       "surface energy Gamma with itself (JKR work of adhesion; LAMMPS gamma = Gamma/2)");
}

dem::Species read_species(const config::Config& c, const std::string& prefix) {
  dem::Species s;
  s.name = prefix;
  s.radius = c.real(prefix + ".radius");
  s.density = c.real(prefix + ".density");
  s.material.youngs_modulus = c.real(prefix + ".youngs_modulus");
  s.material.poisson_ratio = c.real(prefix + ".poisson_ratio");
  s.material.restitution = c.real(prefix + ".restitution");
  s.material.sliding_friction = c.real(prefix + ".sliding_friction");
  s.material.rolling_friction = c.real(prefix + ".rolling_friction");
  s.work_of_adhesion = c.real(prefix + ".work_of_adhesion");
  return s;
}

// The builder's keys: [primary] and [agglomerate] (shared with impact_command.cpp).
void add_agglomerate_keys(Schema& s) {
  add_species_keys(s, "primary", 2.5e-6, "primary particle");
  const dem::AgglomerateDef d;
  s.add(Key{.path = "agglomerate.placement", .type = Type::String, .default_value = std::string("random_sphere"),
            .choices = {"random_sphere", "random_cube", "lattice_sphere"},
            .doc = "random non-overlapping in a ball or a cube, or a simple-cubic lattice in a ball"});
  s.add(Key{.path = "agglomerate.n_primaries", .type = Type::Integer, .default_value = std::int64_t{d.n_primaries},
            .min = 1.0, .doc = "primaries (random placements)"});
  s.add(Key{.path = "agglomerate.initial_packing_fraction", .type = Type::Real, .default_value = d.initial_packing_fraction,
            .min = 0.0, .max = 0.3, .min_exclusive = true, .doc = "random placements: primaries fill this fraction of the region"});
  s.add(Key{.path = "agglomerate.lattice_radius", .type = Type::Real, .unit = "m", .default_value = d.lattice_radius,
            .min = 0.0, .min_exclusive = true, .doc = "lattice: radius of the ball holding the lattice points"});
  s.add(Key{.path = "agglomerate.lattice_overlap", .type = Type::Real, .unit = "m", .default_value = d.lattice_overlap,
            .min = 0.0, .doc = "lattice: spacing is the primary diameter minus this overlap"});
  s.add(Key{.path = "agglomerate.seed", .type = Type::Integer, .default_value = std::int64_t{1}, .min = 0.0,
            .doc = "seed of the random placement"});
  s.add(Key{.path = "agglomerate.pull_fraction", .type = Type::Real, .default_value = d.pull_fraction, .min = 0.0,
            .max = 1.0, .max_exclusive = true,
            .doc = "centripetal pull per primary as a fraction of the pull-off force 1.5 pi Gamma R*; 0: none"});
  s.add(Key{.path = "agglomerate.dt", .type = Type::Real, .unit = "s", .optional = true, .min = 0.0,
            .min_exclusive = true, .doc = "time step (default: dt_fraction of the Rayleigh time)"});
  s.add(Key{.path = "agglomerate.dt_fraction", .type = Type::Real, .default_value = d.dt_fraction, .min = 0.0,
            .max = 1.0, .min_exclusive = true, .doc = "time step as a fraction of the Rayleigh time"});
  s.add(Key{.path = "agglomerate.skin", .type = Type::Real, .unit = "m", .optional = true, .min = 0.0,
            .min_exclusive = true, .doc = "Verlet skin (default: the engine's, above delta_C)"});
  s.add(Key{.path = "agglomerate.check_interval", .type = Type::Integer, .default_value = d.check_interval,
            .min = 1.0, .doc = "steps between steadiness checks"});
  s.add(Key{.path = "agglomerate.steady_tolerance", .type = Type::Real, .default_value = d.steady_tolerance,
            .min = 0.0, .min_exclusive = true, .doc = "relative change of R_g, packing and coordination per check"});
  s.add(Key{.path = "agglomerate.ke_tolerance", .type = Type::Real, .default_value = d.ke_tolerance, .min = 0.0,
            .min_exclusive = true, .doc = "kinetic energy per primary at rest, in units of F_C delta_C"});
  s.add(Key{.path = "agglomerate.max_steps", .type = Type::Integer, .default_value = d.max_steps, .min = 0.0,
            .doc = "cap of the pull phase and of the settling"});
  s.add(Key{.path = "agglomerate.relax_steps", .type = Type::Integer, .default_value = d.relax_steps, .min = 0.0,
            .doc = "steps without pull after the pull phase"});
  s.add(Key{.path = "agglomerate.settle", .type = Type::Boolean, .default_value = true,
            .doc = "go on relaxing until the kinetic energy has dissipated (false: exactly relax_steps)"});
}

dem::AgglomerateDef read_agglomerate_def(const config::Config& c) {
  dem::AgglomerateDef d;
  d.primary = read_species(c, "primary");
  const std::string p = c.string("agglomerate.placement");
  d.placement = p == "random_cube"      ? dem::AgglomeratePlacement::RandomCube
                : p == "lattice_sphere" ? dem::AgglomeratePlacement::LatticeSphere
                                        : dem::AgglomeratePlacement::RandomSphere;
  d.n_primaries = static_cast<int>(c.integer("agglomerate.n_primaries"));
  d.initial_packing_fraction = c.real("agglomerate.initial_packing_fraction");
  d.lattice_radius = c.real("agglomerate.lattice_radius");
  d.lattice_overlap = c.real("agglomerate.lattice_overlap");
  d.seed = static_cast<std::uint64_t>(c.integer("agglomerate.seed"));
  d.pull_fraction = c.real("agglomerate.pull_fraction");
  if (c.has("agglomerate.dt")) d.dt = c.real("agglomerate.dt");
  d.dt_fraction = c.real("agglomerate.dt_fraction");
  if (c.has("agglomerate.skin")) d.skin = c.real("agglomerate.skin");
  d.check_interval = c.integer("agglomerate.check_interval");
  d.steady_tolerance = c.real("agglomerate.steady_tolerance");
  d.ke_tolerance = c.real("agglomerate.ke_tolerance");
  d.max_steps = c.integer("agglomerate.max_steps");
  d.relax_steps = c.integer("agglomerate.relax_steps");
  d.settle = c.boolean("agglomerate.settle");
  if (d.pull_fraction > 0.0 && !(d.primary.work_of_adhesion > 0.0))
    throw config::InputError({c.error("agglomerate.pull_fraction",
                                      "a centripetal pull scales with the pull-off force: it needs "
                                      "primary.work_of_adhesion > 0 (or set pull_fraction = 0)")});
  return d;
}

// Builds with a progress line on the step count.
dem::Agglomerate build_agglomerate_with_progress(const dem::AgglomerateDef& d, const CommonOptions& opts) {
  Progress progress("agglomerate", d.max_steps + d.relax_steps, opts.quiet);
  const dem::Agglomerate a = dem::build_agglomerate(
      d, [&](std::int64_t step, std::int64_t, const dem::Agglomerate&) { progress.update(step); });
  progress.finish();
  return a;
}

namespace {

Schema agglomerate_schema() {
  Schema s("agglomerate");
  add_agglomerate_keys(s);
  s.add(Key{.path = "output.file", .type = Type::String, .default_value = std::string("agglomerate.h5"),
            .doc = "result file (HDF5), reusable by `admix impact` as agglomerate.file"});
  return s;
}

int run_agglomerate(const config::Config& cfg, const CommonOptions& opts) {
  const auto t0 = std::chrono::steady_clock::now();
  const dem::AgglomerateDef def = read_agglomerate_def(cfg);
  const auto out_path = output_path(opts, cfg.string("output.file"));
  io::H5Writer w(out_path);
  const dem::Agglomerate a = build_agglomerate_with_progress(def, opts);
  io::write_agglomerate(w, a);
  io::RunInfo info;
  info.seeds = {def.seed};
  info.threads = 1;
  info.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  io::write_provenance(w, &cfg, opts, info);
  w.commit();
  JsonLine json;
  json.add("n_particles", a.n_particles)
      .add("radius_of_gyration_m", a.radius_of_gyration_m)
      .add("packing_fraction", a.packing_fraction)
      .add("coordination_number", a.coordination_number)
      .add("converged", a.converged)
      .add("steps", a.steps)
      .add("output", out_path.string());
  const std::string summary = fmt::format(
      "agglomerate ({}): {} primaries, radius of gyration {:.4g} m, packing fraction {:.4f}, coordination "
      "number {:.3f}, outer radius {:.4g} m, {} steps{}\nwrote {}",
      a.placement, a.n_particles, a.radius_of_gyration_m, a.packing_fraction, a.coordination_number,
      a.outer_radius_m, a.steps, a.converged ? "" : " (NOT steady: max_steps reached)", out_path.string());
  emit(opts, json, summary);
  return 0;
}

}  // namespace

Command make_agglomerate_command() {
  Command c;
  c.name = "agglomerate";
  c.help = "build an agglomerate of adhesive primaries (pulled together and relaxed) and store it for reuse";
  c.schema = agglomerate_schema;
  c.run = run_agglomerate;
  return c;
}

}  // namespace admix::pipeline

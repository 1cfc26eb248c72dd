// SPDX-License-Identifier: MIT
// `admix collide CONFIG`: the collide scene (dem_micro/scenes/collide.hpp) from a
// TOML config. Modes:
//   impact        one head-on impact at `speed`; JSON restitution, stuck, max_overlap_m,
//                 contact_time_s, min_force_N, separation_overlap_m
//   quasi_static  displacement-controlled drive together and apart; the force-overlap curve
//                 goes to /observables/force_overlap; JSON pull_off_force_N, pull_off_overlap_m
//   sweep         bisection on the speed; the runs go to /observables/sweep; JSON
//                 sticking_velocity_m_s (and the no-damping energy-balance reference)
// Every mode also reports dt_s, steps and wall_time_s (engine time), for speed-against-error
// tables. Results: HDF5 with provenance (pipeline/io/provenance.hpp).
#include "pipeline/commands/dem_keys.hpp"
#include "pipeline/commands/registry.hpp"
#include "pipeline/commands/validation.hpp"

#include "dem_micro/scenes/collide.hpp"
#include "pipeline/io/h5.hpp"
#include "pipeline/io/provenance.hpp"

#include <fmt/format.h>

#include <chrono>
#include <string>
#include <vector>

namespace admix::pipeline {
namespace {

using config::Key;
using config::Schema;
using config::Type;

// The keys of one material table (sphere or wall) under `prefix`. `optional`: absent keys fall
// back to the projectile's values (target sphere, wall).
void add_material_keys(Schema& s, const std::string& prefix, bool optional) {
  auto real = [&](const std::string& name, const std::string& unit, double def, std::optional<double> min,
                  std::optional<double> max, bool min_ex, bool max_ex, const std::string& doc) {
    Key k{.path = prefix + "." + name, .type = Type::Real, .unit = unit, .doc = doc};
    if (optional) k.optional = true;
    else k.default_value = def;
    k.min = min;
    k.max = max;
    k.min_exclusive = min_ex;
    k.max_exclusive = max_ex;
    s.add(k);
  };
  const std::string fallback = optional ? " (default: the projectile's)" : "";
  real("youngs_modulus", "Pa", 1e8, 0.0, std::nullopt, true, false, "Young modulus E" + fallback);
  real("poisson_ratio", "", 0.3, -1.0, 0.5, true, true, "Poisson ratio nu, in (-1, 0.5)" + fallback);
  real("restitution", "", 0.5, 0.0, 1.0, true, false, "restitution coefficient e, in (0, 1]" + fallback);
  real("sliding_friction", "", 0.5, 0.0, std::nullopt, false, false, "sliding friction mu_s" + fallback);
  real("rolling_friction", "", 0.0, 0.0, std::nullopt, false, false, "rolling friction mu_r (times R*)" + fallback);
  real("work_of_adhesion", "J/m^2", 0.0, 0.0, std::nullopt, false, false,
       "surface energy Gamma with itself (JKR work of adhesion; LAMMPS gamma = Gamma/2)" + fallback);
}

void add_sphere_keys(Schema& s, const std::string& prefix, bool optional) {
  const std::string fallback = optional ? " (default: the projectile's)" : "";
  Key r{.path = prefix + ".radius", .type = Type::Real, .unit = "m", .min = 0.0, .min_exclusive = true,
        .doc = "sphere radius" + fallback};
  Key rho{.path = prefix + ".density", .type = Type::Real, .unit = "kg/m^3", .min = 0.0, .min_exclusive = true,
          .doc = "density" + fallback};
  if (optional) {
    r.optional = rho.optional = true;
  } else {
    r.default_value = 2.5e-6;
    rho.default_value = 1500.0;
  }
  s.add(r).add(rho);
  add_material_keys(s, prefix, optional);
}

Schema collide_schema() {
  Schema s("collide");
  s.add(Key{.path = "mode", .type = Type::String, .default_value = std::string("impact"),
            .choices = {"impact", "quasi_static", "sweep"},
            .doc = "impact at `speed`, quasi-static pull-off curve, or sticking-velocity bisection"});
  s.add(Key{.path = "target", .type = Type::String, .default_value = std::string("sphere"),
            .choices = {"sphere", "wall"}, .doc = "the projectile meets a second sphere or a plane wall"});
  s.add(Key{.path = "speed", .type = Type::Real, .unit = "m/s", .default_value = 0.1, .min = 0.0,
            .min_exclusive = true, .doc = "impact mode: relative approach speed along the line of centres"});
  s.add(Key{.path = "dt_fraction", .type = Type::Real, .default_value = 0.2, .min = 0.0, .max = 1.0,
            .min_exclusive = true, .max_exclusive = true,
            .doc = "Rayleigh bound of the time step: this fraction of the Rayleigh time, in (0, 1) (ignored when dt "
                   "is set)"});
  s.add(Key{.path = "dt", .type = Type::Real, .unit = "s", .optional = true, .min = 0.0, .min_exclusive = true,
            .doc = "time step (default: the smallest of the engine's bounds at the impact speed); at or above the "
                   "Rayleigh time is an error"});
  add_speed_bound_keys(s, "");
  s.add(Key{.path = "max_time", .type = Type::Real, .unit = "s", .optional = true, .min = 0.0,
            .min_exclusive = true, .doc = "per impact; default: the approach plus 200 Hertz contact times"});
  s.add(Key{.path = "output.file", .type = Type::String, .default_value = std::string("collide.h5"),
            .doc = "result file (HDF5)"});
  add_sphere_keys(s, "projectile", false);
  add_sphere_keys(s, "target_sphere", true);
  add_material_keys(s, "wall", true);
  s.add(Key{.path = "pair.work_of_adhesion", .type = Type::Real, .unit = "J/m^2", .optional = true, .min = 0.0,
            .doc = "sphere-sphere Gamma_ij (default sqrt(Gamma_i Gamma_j)); a wall pair always uses the mean"});
  s.add(Key{.path = "quasi_static.max_overlap", .type = Type::Real, .unit = "m", .default_value = 0.0, .min = 0.0,
            .doc = "deepest compression; 0: 3 delta_C (JKR) or 1e-3 R* (Hertz)"});
  s.add(Key{.path = "quasi_static.steps_per_stroke", .type = Type::Integer, .default_value = std::int64_t{20000},
            .min = 10.0, .doc = "steps from touch depth to max_overlap (sets the drive speed)"});
  s.add(Key{.path = "quasi_static.record_every", .type = Type::Integer, .default_value = std::int64_t{10},
            .min = 1.0, .doc = "store every n-th step of the force-overlap curve"});
  s.add(Key{.path = "sweep.v_min", .type = Type::Real, .unit = "m/s", .default_value = 1e-3, .min = 0.0,
            .min_exclusive = true, .doc = "lower end of the bisection (must stick)"});
  s.add(Key{.path = "sweep.v_max", .type = Type::Real, .unit = "m/s", .default_value = 10.0, .min = 0.0,
            .min_exclusive = true, .doc = "upper end of the bisection (must rebound)"});
  s.add(Key{.path = "sweep.rel_tol", .type = Type::Real, .default_value = 1e-3, .min = 0.0, .max = 1.0,
            .min_exclusive = true, .max_exclusive = true, .doc = "bisection stops at (hi - lo) <= rel_tol hi"});
  return s;
}

// A material table; `base` supplies values for absent optional keys.
dem::Material read_material(const config::Config& c, const std::string& prefix, const dem::Material& base) {
  auto get = [&](const std::string& name, double fallback) {
    const std::string path = prefix + "." + name;
    return c.has(path) ? c.real(path) : fallback;
  };
  dem::Material m;
  m.youngs_modulus = get("youngs_modulus", base.youngs_modulus);
  m.poisson_ratio = get("poisson_ratio", base.poisson_ratio);
  m.restitution = get("restitution", base.restitution);
  m.sliding_friction = get("sliding_friction", base.sliding_friction);
  m.rolling_friction = get("rolling_friction", base.rolling_friction);
  return m;
}

dem::Species read_sphere(const config::Config& c, const std::string& prefix, const dem::Species& base) {
  dem::Species s;
  s.name = prefix;
  s.radius = c.has(prefix + ".radius") ? c.real(prefix + ".radius") : base.radius;
  s.density = c.has(prefix + ".density") ? c.real(prefix + ".density") : base.density;
  s.material = read_material(c, prefix, base.material);
  s.work_of_adhesion =
      c.has(prefix + ".work_of_adhesion") ? c.real(prefix + ".work_of_adhesion") : base.work_of_adhesion;
  return s;
}

dem::CollideDef read_def(const config::Config& c, Checks& checks) {
  dem::CollideDef d;
  d.projectile = read_sphere(c, "projectile", dem::Species{});
  d.target = c.string("target") == "wall" ? dem::CollideTarget::Wall : dem::CollideTarget::Sphere;
  d.target_sphere = read_sphere(c, "target_sphere", d.projectile);
  d.wall_material = read_material(c, "wall", d.projectile.material);
  d.wall_work_of_adhesion =
      c.has("wall.work_of_adhesion") ? c.real("wall.work_of_adhesion") : d.projectile.work_of_adhesion;
  if (c.has("pair.work_of_adhesion")) d.pair_work_of_adhesion = c.real("pair.work_of_adhesion");
  d.dt_fraction = c.real("dt_fraction");
  if (c.has("dt")) d.dt = c.real("dt");
  read_speed_bounds(c, "", d);
  std::vector<dem::Species> species{d.projectile};
  if (d.target == dem::CollideTarget::Sphere) species.push_back(d.target_sphere);
  checks.guard("dt", [&] { check_time_step(c, "", d.dt, species); });
  if (c.has("max_time")) d.max_time = c.real("max_time");
  // The bisection needs a bracket (dem::find_sticking_velocity).
  if (c.string("mode") == "sweep" && !(c.real("sweep.v_max") > c.real("sweep.v_min")))
    checks.fail(c.given("sweep.v_max") ? "sweep.v_max" : "sweep.v_min",
                fmt::format("the sweep needs v_min < v_max (got v_min = {:g} m/s, v_max = {:g} m/s)", c.real("sweep.v_min"),
                            c.real("sweep.v_max")));
  return d;
}

dem::CollideDef read_def(const config::Config& c) {
  Checks checks(c);
  dem::CollideDef d = read_def(c, checks);
  checks.raise();
  return d;
}

void write_outcome(io::H5Writer& w, const std::string& g, const dem::CollisionOutcome& r) {
  w.write(g + "/speed_m_s", r.speed_m_s);
  w.write(g + "/restitution", r.restitution);
  w.write(g + "/stuck", std::int64_t{r.stuck ? 1 : 0});
  w.write(g + "/max_overlap_m", r.max_overlap_m);
  w.write(g + "/contact_time_s", r.contact_time_s);
  w.write(g + "/min_force_N", r.min_force_N);
  w.write(g + "/separation_overlap_m", r.separation_overlap_m);
  w.write(g + "/dt_s", r.dt_s);
  w.write(g + "/steps", r.steps);
}

int run_collide(const config::Config& cfg, const CommonOptions& opts) {
  const auto t0 = std::chrono::steady_clock::now();
  const dem::CollideDef def = read_def(cfg);
  const std::string mode = cfg.string("mode");
  const auto out_path = output_path(opts, cfg.string("output.file"));
  io::H5Writer w(out_path);
  JsonLine json;
  json.add("mode", mode);
  std::string summary;

  if (mode == "impact") {
    const dem::CollisionOutcome r = dem::collide(def, cfg.real("speed"));
    write_outcome(w, "/observables/collide", r);
    json.add("restitution", r.restitution)
        .add("stuck", r.stuck)
        .add("max_overlap_m", r.max_overlap_m)
        .add("contact_time_s", r.contact_time_s)
        .add("min_force_N", r.min_force_N)
        .add("separation_overlap_m", r.separation_overlap_m)
        .add("dt_s", r.dt_s)
        .add("dt_bound", dem::dt_bound_name(r.dt_bound))
        .add("energy_created", r.energy_created)
        .add("steps", r.steps)
        .add("wall_time_s", r.wall_seconds);
    if (r.energy_created)
      fmt::print(stderr, "warning: the pair gained energy with no drive (restitution {:.6g}, first seen at step {}); "
                         "lower stroke_fraction or dt, or set strict_energy = true to fail\n",
                 r.restitution, r.energy_step);
    summary = fmt::format("collide at {:.6g} m/s: {}, restitution {:.6g}, max overlap {:.6g} m, contact time {:.6g} s, "
                          "most tensile force {:.6g} N, let go at overlap {:.6g} m ({} steps, {})",
                          r.speed_m_s, r.stuck ? "stuck" : "rebounded", r.restitution, r.max_overlap_m,
                          r.contact_time_s, r.min_force_N, r.separation_overlap_m, r.steps,
                          time_step_line(r.dt_s, r.dt_bound));
  } else if (mode == "quasi_static") {
    dem::QuasiStaticDef q;
    q.max_overlap = cfg.real("quasi_static.max_overlap");
    q.steps_per_stroke = static_cast<int>(cfg.integer("quasi_static.steps_per_stroke"));
    q.record_every = static_cast<int>(cfg.integer("quasi_static.record_every"));
    const auto wall0 = std::chrono::steady_clock::now();
    const dem::ForceOverlapCurve c = dem::collide_quasi_static(def, q);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    const std::string g = "/observables/force_overlap";
    w.write(g + "/overlap_m", c.overlap_m);
    w.write(g + "/force_N", c.force_N);
    w.write(g + "/phase", c.phase);
    w.attribute(g + "/force_N", "convention", std::string("on the projectile along the line of centres, repulsive > 0"));
    w.attribute(g + "/phase", "meaning", std::string("+1 loading, -1 unloading"));
    w.write(g + "/pull_off_force_N", c.pull_off_force_N);
    w.write(g + "/pull_off_overlap_m", c.pull_off_overlap_m);
    w.write(g + "/F_C_N", c.F_C_N);
    w.write(g + "/delta_C_m", c.delta_C_m);
    w.write(g + "/drive_speed_m_s", c.drive_speed_m_s);
    json.add("pull_off_force_N", c.pull_off_force_N)
        .add("pull_off_overlap_m", c.pull_off_overlap_m)
        .add("F_C_N", c.F_C_N)
        .add("delta_C_m", c.delta_C_m)
        .add("steps", c.steps)
        .add("wall_time_s", secs);
    summary = fmt::format("quasi-static pull-off: force {:.6g} N (1.5 pi Gamma R* = {:.6g} N), separated at overlap "
                          "{:.6g} m (-delta_C = {:.6g} m); {} curve points",
                          c.pull_off_force_N, c.F_C_N, c.pull_off_overlap_m, -c.delta_C_m, c.overlap_m.size());
  } else {
    dem::StickingSweepDef sd;
    sd.v_min = cfg.real("sweep.v_min");
    sd.v_max = cfg.real("sweep.v_max");
    sd.rel_tol = cfg.real("sweep.rel_tol");
    const dem::StickingSweep s = dem::find_sticking_velocity(def, sd);
    std::vector<double> speed, restitution;
    std::vector<std::int64_t> stuck, steps;
    double secs = 0.0;
    std::int64_t total_steps = 0;
    for (const auto& r : s.runs) {
      speed.push_back(r.speed_m_s);
      restitution.push_back(r.restitution);
      stuck.push_back(r.stuck ? 1 : 0);
      steps.push_back(r.steps);
      secs += r.wall_seconds;
      total_steps += r.steps;
    }
    const std::string g = "/observables/sweep";
    w.write(g + "/speed_m_s", speed);
    w.write(g + "/restitution", restitution);
    w.write(g + "/stuck", stuck);
    w.write(g + "/steps", steps);
    w.write(g + "/sticking_velocity_m_s", s.sticking_velocity_m_s);
    w.write(g + "/energy_balance_velocity_m_s", s.energy_balance_velocity_m_s);
    const double dt = s.runs.front().dt_s;
    int created = 0;
    for (const auto& r : s.runs) created += r.energy_created ? 1 : 0;
    if (created > 0)
      fmt::print(stderr, "warning: {} of {} runs of the bisection gained energy with no drive (restitution > 1)\n",
                 created, s.runs.size());
    json.add("sticking_velocity_m_s", s.sticking_velocity_m_s)
        .add("energy_created_runs", created)
        .add("energy_balance_velocity_m_s", s.energy_balance_velocity_m_s)
        .add("runs", static_cast<std::int64_t>(s.runs.size()))
        .add("dt_s", dt)
        .add("steps", total_steps)
        .add("wall_time_s", secs);
    summary = fmt::format("sticking velocity {:.6g} m/s (bracket {:.6g}-{:.6g} m/s after {} runs); energy balance "
                          "without damping {:.6g} m/s",
                          s.sticking_velocity_m_s, s.lower_m_s, s.upper_m_s, s.runs.size(),
                          s.energy_balance_velocity_m_s);
  }

  io::RunInfo info;
  info.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  info.threads = 1;
  io::write_provenance(w, &cfg, opts, info);
  w.commit();
  json.add("output", out_path.string());
  emit(opts, json, summary + "\nwrote " + out_path.string());
  return 0;
}

}  // namespace

Command make_collide_command() {
  Command c;
  c.name = "collide";
  c.help = "two bodies meeting head-on: restitution, quasi-static pull-off curve, or sticking-velocity bisection";
  c.schema = collide_schema;
  c.run = run_collide;
  c.validate = [](const config::Config& cfg) {
    Checks checks(cfg);
    read_def(cfg, checks);
    return checks.diagnostics();
  };
  return c;
}

}  // namespace admix::pipeline

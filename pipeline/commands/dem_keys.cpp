// SPDX-License-Identifier: MIT
// Config keys shared by the DEM subcommands (see dem_keys.hpp).
#include "pipeline/commands/dem_keys.hpp"

#include "pipeline/commands/progress.hpp"
#include "pipeline/commands/registry.hpp"
#include "pipeline/commands/validation.hpp"
#include "pipeline/io/agglomerate_io.hpp"
#include "pipeline/io/temp_files.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>

namespace admix::pipeline {

using config::Key;
using config::Schema;
using config::Type;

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
  s.add(Key{.path = prefix + ".contact_law", .type = Type::String, .default_value = std::string("jkr"),
            .choices = dem::contact_law_names(),
            .doc = what + ": normal contact law of its pairs (docs/methods/contact.md#contact-laws); a pair of two "
                          "laws takes the one listed first, walls the particle's"});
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
  s.contact_law = dem::contact_law_from_name(c.string(prefix + ".contact_law"));
  return s;
}

void add_agglomerate_keys(Schema& s) {
  add_species_keys(s, "primary", 2.5e-6, "primary particle");
  const dem::AgglomerateDef d;
  s.add(Key{.path = "agglomerate.placement", .type = Type::String, .default_value = std::string("random_sphere"),
            .choices = {"random_sphere", "random_cube", "lattice_sphere", "ballistic"},
            .doc = "random non-overlapping in a ball or a cube, a simple-cubic lattice in a ball, or ballistic "
                   "particle-cluster aggregation (a connected tree, packing 0.15-0.25: the start for loose targets)"});
  s.add(Key{.path = "agglomerate.n_primaries", .type = Type::Integer, .default_value = std::int64_t{d.n_primaries},
            .min = 1.0, .doc = "primaries (random placements)"});
  s.add(Key{.path = "agglomerate.initial_packing_fraction", .type = Type::Real, .default_value = d.initial_packing_fraction,
            .min = 0.0, .max = 0.3, .min_exclusive = true,
            .doc = "random_sphere, random_cube: primaries fill this fraction of the region (unused by ballistic)"});
  s.add(Key{.path = "agglomerate.lattice_radius", .type = Type::Real, .unit = "m", .default_value = d.lattice_radius,
            .min = 0.0, .min_exclusive = true, .doc = "lattice: radius of the ball holding the lattice points"});
  s.add(Key{.path = "agglomerate.lattice_overlap", .type = Type::Real, .unit = "m", .default_value = d.lattice_overlap,
            .min = 0.0, .doc = "lattice: spacing is the primary diameter minus this overlap"});
  s.add(Key{.path = "agglomerate.seed", .type = Type::Integer, .default_value = std::int64_t{1}, .min = 0.0,
            .doc = "seed of the random placement"});
  s.add(Key{.path = "agglomerate.pull_fraction", .type = Type::Real, .default_value = d.pull_fraction, .min = 0.0,
            .max = 1.0, .max_exclusive = true,
            .doc = "centripetal pull per primary as a fraction of the pull-off force 1.5 pi Gamma R*; 0: none"});
  add_time_step_keys(s, "agglomerate", d.dt_fraction);
  add_speed_bound_keys(s, "agglomerate");
  s.add(Key{.path = "agglomerate.check_interval", .type = Type::Integer, .default_value = d.check_interval,
            .min = 1.0, .doc = "steps between steadiness checks"});
  s.add(Key{.path = "agglomerate.steady_tolerance", .type = Type::Real, .default_value = d.steady_tolerance,
            .min = 0.0, .min_exclusive = true, .doc = "relative change of R_g, packing and coordination per check"});
  s.add(Key{.path = "agglomerate.ke_tolerance", .type = Type::Real, .default_value = d.ke_tolerance, .min = 0.0,
            .min_exclusive = true, .doc = "kinetic energy per primary at rest, in units of F_C delta_C"});
  s.add(Key{.path = "agglomerate.max_steps", .type = Type::Integer, .default_value = d.max_steps, .min = 0.0,
            .doc = "cap of the pull phase (capped: less compacted, reported as compaction_capped) and of the "
                   "settling (capped: the build fails)"});
  s.add(Key{.path = "agglomerate.relax_steps", .type = Type::Integer, .default_value = d.relax_steps, .min = 0.0,
            .doc = "steps without pull after the pull phase"});
  s.add(Key{.path = "agglomerate.settle", .type = Type::Boolean, .default_value = true,
            .doc = "go on relaxing until the kinetic energy has dissipated (false: exactly relax_steps)"});
  s.add(Key{.path = "agglomerate.target_packing_fraction", .type = Type::Real, .default_value = d.target_packing_fraction,
            .min = 0.0, .max = 0.64,
            .doc = "stop the compaction when one connected body reaches this packing fraction (R_g-based), then "
                   "quench and relax; 0: off, else in [0.2, 0.64]; below about 0.4 start from placement = "
                   "\"ballistic\""});
  s.add(Key{.path = "agglomerate.target_coordination", .type = Type::Real, .default_value = d.target_coordination,
            .min = 0.0, .max = 10.0,
            .doc = "stop the compaction when one connected body reaches this coordination number (2 C / N); 0: off, "
                   "else in [2, 10]; with both targets the first reached stops it and both must be met"});
  s.add(Key{.path = "agglomerate.target_tolerance", .type = Type::Real, .default_value = d.target_tolerance, .min = 0.0,
            .max = 1.0, .min_exclusive = true, .max_exclusive = true,
            .doc = "relative tolerance on each target after the relaxation; missed: the build fails (exit 1)"});
  s.add(Key{.path = "agglomerate.pull_interval", .type = Type::Integer,
            .default_value = d.pull_interval, .min = 1.0,
            .doc = "steps between re-aims of the centripetal pull at the centroid and between target checks"});
  s.add(Key{.path = "agglomerate.require_steady", .type = Type::Boolean, .default_value = d.require_steady,
            .doc = "fail (exit 1) when the relaxation does not come to rest within its max_steps, a target is "
                   "missed or the result is not one body; false: store it marked converged = false (impacts "
                   "refuse it)"});
}

dem::AgglomerateDef read_agglomerate_def(const config::Config& c) {
  Checks checks(c);
  dem::AgglomerateDef d = read_agglomerate_def(c, checks);
  checks.raise();
  return d;
}

dem::AgglomerateDef read_agglomerate_def(const config::Config& c, Checks& checks) {
  dem::AgglomerateDef d;
  d.primary = read_species(c, "primary");
  const std::string p = c.string("agglomerate.placement");
  d.placement = p == "random_cube"      ? dem::AgglomeratePlacement::RandomCube
                : p == "lattice_sphere" ? dem::AgglomeratePlacement::LatticeSphere
                : p == "ballistic"      ? dem::AgglomeratePlacement::Ballistic
                                        : dem::AgglomeratePlacement::RandomSphere;
  d.n_primaries = static_cast<int>(c.integer("agglomerate.n_primaries"));
  d.initial_packing_fraction = c.real("agglomerate.initial_packing_fraction");
  d.lattice_radius = c.real("agglomerate.lattice_radius");
  d.lattice_overlap = c.real("agglomerate.lattice_overlap");
  d.seed = static_cast<std::uint64_t>(c.integer("agglomerate.seed"));
  d.pull_fraction = c.real("agglomerate.pull_fraction");
  checks.guard("agglomerate.dt", [&] { read_time_step(c, "agglomerate", d, {d.primary}); });
  d.check_interval = c.integer("agglomerate.check_interval");
  d.steady_tolerance = c.real("agglomerate.steady_tolerance");
  d.ke_tolerance = c.real("agglomerate.ke_tolerance");
  d.max_steps = c.integer("agglomerate.max_steps");
  d.relax_steps = c.integer("agglomerate.relax_steps");
  d.settle = c.boolean("agglomerate.settle");
  d.target_packing_fraction = c.real("agglomerate.target_packing_fraction");
  d.target_coordination = c.real("agglomerate.target_coordination");
  d.target_tolerance = c.real("agglomerate.target_tolerance");
  d.pull_interval = c.integer("agglomerate.pull_interval");
  d.require_steady = c.boolean("agglomerate.require_steady");
  if (d.target_packing_fraction != 0.0 && d.target_packing_fraction < 0.2)
    checks.fail("agglomerate.target_packing_fraction", "must be 0 (off) or in [0.2, 0.64]");
  if (d.target_coordination != 0.0 && d.target_coordination < 2.0)
    checks.fail("agglomerate.target_coordination", "must be 0 (off) or in [2, 10]");
  if (d.target_packing_fraction > 0.0 && d.placement != dem::AgglomeratePlacement::Ballistic &&
      !(d.initial_packing_fraction < d.target_packing_fraction))
    checks.fail("agglomerate.initial_packing_fraction", "must be below target_packing_fraction (the pull only compacts)");
  if ((d.target_packing_fraction > 0.0 || d.target_coordination > 0.0) && d.placement == dem::AgglomeratePlacement::LatticeSphere)
    checks.fail("agglomerate.placement", "structure targets need a random placement");
  if (d.pull_fraction > 0.0 && !(d.primary.work_of_adhesion > 0.0))
    checks.fail("agglomerate.pull_fraction",
                "a centripetal pull scales with the pull-off force: it needs primary.work_of_adhesion > 0 (or set "
                "pull_fraction = 0)");
  return d;
}

std::optional<dem::Agglomerate> check_agglomerate_file(const config::Config& c, Checks& checks, bool primary_too) {
  if (!c.has("agglomerate.file")) return std::nullopt;
  // Written beside agglomerate.file, a build key would be ignored: say so. A file given by --set
  // (a pipeline's link to its agglomerate stage) replaces the build the config describes.
  if (c.in_file("agglomerate.file")) {
    std::vector<std::string> ignored = c.given_below("agglomerate");
    if (primary_too) {
      const auto p = c.given_below("primary");
      ignored.insert(ignored.end(), p.begin(), p.end());
    }
    for (const std::string& key : ignored)
      if (key != "agglomerate.file")
        checks.fail(key, "conflicts with agglomerate.file, which gives the agglomerate" +
                             std::string(primary_too ? " and its primary" : "") + ": remove one of them");
  }
  std::optional<dem::Agglomerate> a;
  checks.guard("agglomerate.file", [&] { a = io::read_agglomerate(c.string("agglomerate.file")); });
  return a;
}

dem::Agglomerate build_agglomerate_with_progress(const dem::AgglomerateDef& d, const CommonOptions& opts) {
  // The caps: max_steps for the pull, relax_steps + max_steps for the relaxation.
  Progress progress("agglomerate", 2 * d.max_steps + d.relax_steps, opts.quiet);
  const dem::Agglomerate a = dem::build_agglomerate(
      d, [&](std::int64_t step, std::int64_t, const dem::Agglomerate&) { progress.update(step); });
  progress.finish();
  return a;
}

void add_time_step_keys(config::Schema& s, const std::string& prefix, double dt_fraction) {
  using config::Key;
  using config::Type;
  s.add(Key{.path = prefix + ".dt", .type = Type::Real, .unit = "s", .optional = true, .min = 0.0, .min_exclusive = true,
            .doc = "time step (default: the smallest of the engine's bounds: dt_fraction of the Rayleigh time, the "
                   "adhesive stroke and the Hertz contact time at the scene's speed); at or above the Rayleigh time "
                   "is an error"});
  s.add(Key{.path = prefix + ".dt_fraction", .type = Type::Real, .default_value = dt_fraction, .min = 0.0, .max = 1.0,
            .min_exclusive = true, .max_exclusive = true,
            .doc = "Rayleigh bound of the time step: this fraction of the Rayleigh time, in (0, 1)"});
  s.add(Key{.path = prefix + ".skin", .type = Type::Real, .unit = "m", .optional = true, .min = 0.0,
            .min_exclusive = true, .doc = "Verlet skin (default: the engine's, above delta_C)"});
  s.add(Key{.path = prefix + ".watch_shell", .type = Type::Real, .unit = "m", .optional = true, .min = 0.0,
            .doc = "pairs this far beyond the skin are watched, so the list lasts longer (default: 3 skins, at most the smallest radius less the skin; 0: none)"});
}

namespace {
// A key under `prefix` ("" for the top level).
std::string key_of(const std::string& prefix, const std::string& name) { return prefix.empty() ? name : prefix + "." + name; }
}  // namespace

void add_speed_bound_keys(config::Schema& s, const std::string& prefix) {
  const dem::WorldOptions o;
  s.add(Key{.path = key_of(prefix, "stroke_fraction"), .type = Type::Real, .default_value = o.stroke_fraction, .min = 0.0,
            .min_exclusive = true,
            .doc = "adhesive-stroke bound of the time step: v dt at most this fraction of the JKR break distance "
                   "delta_C (v: the scene's largest relative speed)"});
  s.add(Key{.path = key_of(prefix, "contact_fraction"), .type = Type::Real, .default_value = o.contact_fraction, .min = 0.0,
            .min_exclusive = true,
            .doc = "Hertz bound of the time step: at most this fraction of the Hertz contact time at v"});
  s.add(Key{.path = key_of(prefix, "strict_energy"), .type = Type::Boolean, .default_value = false,
            .doc = "a run that gains energy with no drive (e.g. an undamped adhesive rebound with e > 1) fails "
                   "(exit 1) at that step instead of warning"});
}

void check_time_step(const config::Config& c, const std::string& prefix, double dt,
                     const std::vector<dem::Species>& species) {
  if (!(dt > 0.0) || species.empty()) return;
  const dem::Species* smallest = &species.front();
  for (const dem::Species& s : species)
    if (dem::rayleigh_time(s) < dem::rayleigh_time(*smallest)) smallest = &s;
  const double t_r = dem::rayleigh_time(*smallest);
  if (dt >= t_r)
    throw config::InputError({c.error(key_of(prefix, "dt"), fmt::format("{:.6g} s is not below the Rayleigh time {:.6g} s of "
                                                                  "species '{}' (use less, or leave dt out)",
                                                                  dt, t_r, smallest->name))});
}

std::string time_step_line(double dt, dem::DtBound bound) {
  return fmt::format("dt {:.4g} s ({} bound)", dt, dem::dt_bound_name(bound));
}

void add_carrier_set_keys(config::Schema& s, const std::string& what) {
  using config::Key;
  using config::Type;
  s.add(Key{.path = "carrier.set", .type = Type::String, .optional = true,
            .doc = "multisphere " + what + ": a set from `admix carriers` (.h5), or a carriers config (.toml) built on "
                   "the fly into <output stem>_carriers.h5 (paths relative to the working directory); absent: the sphere"});
  s.add(Key{.path = "carrier.names", .type = Type::StringList, .optional = true,
            .doc = "carriers of the set (names, or ids = indices in the set), in this order; absent or [\"all\"]: every "
                   "carrier in id order"});
}

namespace {

// The carriers `carrier.names` selects from a set whose carriers are `in_set` (id order): names,
// or ids (indices in the set) unless a carrier is called so; absent or ["all"]: all of them.
// Unknown ones are errors at carrier.names, all reported together, naming `set`.
std::vector<std::string> selected_carriers(const config::Config& cfg, const std::vector<std::string>& in_set,
                                           const std::string& set) {
  const bool all = !cfg.has("carrier.names") || (cfg.strings("carrier.names").size() == 1 && cfg.strings("carrier.names")[0] == "all");
  std::vector<std::string> names = all ? in_set : cfg.strings("carrier.names");
  if (names.empty()) throw config::InputError({cfg.error("carrier.names", "at least one carrier name is needed")});
  std::vector<config::Diagnostic> errors;
  for (std::string& given : names) {
    if (std::find(in_set.begin(), in_set.end(), given) != in_set.end()) continue;
    const bool digits = !given.empty() && given.find_first_not_of("0123456789") == std::string::npos;
    if (digits && given.size() < 9 && std::stoul(given) < in_set.size()) {
      given = in_set[std::stoul(given)];
      continue;
    }
    std::string known;
    for (const auto& n : in_set) known += (known.empty() ? "" : ", ") + n;
    errors.push_back(cfg.error("carrier.names", set + ": unknown carrier '" + given + "' (the set has: " + known + ")"));
  }
  if (!errors.empty()) throw config::InputError(errors);
  return names;
}

}  // namespace

void check_carrier_set(const config::Config& cfg, Checks& checks) {
  if (!cfg.has("carrier.set")) return;
  const std::filesystem::path set = cfg.string("carrier.set");
  if (!std::filesystem::is_regular_file(set)) {
    checks.fail("carrier.set", set.string() + (std::filesystem::exists(set) ? ": not a file" : ": file not found"));
    return;
  }
  if (set.extension() == ".toml") {
    // A carriers config: its own validation, and the names against the carriers it builds.
    const Command carriers = make_carriers_command();
    checks.guard("carrier.set", [&] {
      const config::Config ccfg = load_validated(carriers, carriers.schema(), set, {"output.meshes=false"});
      selected_carriers(cfg, ccfg.tables("carriers"), set.string());
    });
    return;
  }
  checks.guard("carrier.set", [&] { read_carrier_set(cfg, set); });
}

std::filesystem::path carrier_set_file(const config::Config& cfg, const std::filesystem::path& out_path) {
  const std::filesystem::path set = cfg.string("carrier.set");
  if (!std::filesystem::exists(set)) throw config::InputError({cfg.error("carrier.set", set.string() + ": file not found")});
  if (set.extension() != ".toml") return set;
  const Command carriers = make_carriers_command();
  const config::Config ccfg = config::load_config(carriers.schema(), set, {"output.meshes=false"});
  // The names are checked before the set is built, so a bad one leaves no set file behind.
  selected_carriers(cfg, ccfg.tables("carriers"), set.string());
  CommonOptions copts;
  copts.config_file = set;
  copts.output = out_path.parent_path() / (out_path.stem().string() + "_carriers.h5");
  copts.quiet = true;
  copts.threads = 1;  // one carrier after another; the impacts are what the threads are for
  if (carriers.run(ccfg, copts) != 0) throw std::runtime_error("building the carrier set " + set.string() + " failed");
  io::register_byproduct(copts.output);  // a run that fails after this leaves no set behind
  return copts.output;
}

std::vector<io::StoredCarrier> read_carrier_set(const config::Config& cfg, const std::filesystem::path& file) {
  std::vector<std::string> in_file;
  try {
    in_file = io::carrier_names(file);
  } catch (const std::invalid_argument& e) {
    throw config::InputError({cfg.error("carrier.set", e.what())});
  }
  std::vector<io::StoredCarrier> out;
  std::vector<config::Diagnostic> errors;
  for (const auto& name : selected_carriers(cfg, in_file, file.string())) {
    try {
      out.push_back(io::read_carrier(file, name));
    } catch (const std::invalid_argument& e) {
      errors.push_back(cfg.error(cfg.has("carrier.names") ? "carrier.names" : "carrier.set", e.what()));
    }
  }
  if (!errors.empty()) throw config::InputError(errors);
  return out;
}

}  // namespace admix::pipeline

// SPDX-License-Identifier: MIT
// Config keys shared by the DEM subcommands (agglomerate, impact, dispersion): the material and
// size of a sphere species, the agglomerate builder of docs/methods/scenes_and_metrics.md, and the multisphere carrier
// set a scene takes its carriers from, with their readers.
#pragma once

#include "dem_micro/scenes/agglomerate.hpp"
#include "pipeline/commands/command.hpp"
#include "pipeline/io/carrier_io.hpp"

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace admix::pipeline {

// radius, density, youngs_modulus, poisson_ratio, restitution, sliding_friction,
// rolling_friction, work_of_adhesion under `prefix`; `what` starts each key's doc.
void add_species_keys(config::Schema& s, const std::string& prefix, double radius, const std::string& what);
dem::Species read_species(const config::Config& c, const std::string& prefix);

// <prefix>.dt, <prefix>.dt_fraction (default `dt_fraction`), <prefix>.skin and
// <prefix>.watch_shell of one scene's World, and their reader into any scene definition with
// fields dt, dt_fraction, skin (0: the engine's default for dt and skin), watch_shell (< 0: the
// engine's). A given dt at or above the Rayleigh time of the smallest of `species` (the species
// the scene's world certainly holds, at radii no smaller than theirs there) is a config error at
// <prefix>.dt, raised while the config is read, before any work; dt_fraction is below 1 by its
// schema.
void add_time_step_keys(config::Schema& s, const std::string& prefix, double dt_fraction);
// The engine's speed bounds and energy check (WorldOptions): <prefix>.stroke_fraction,
// <prefix>.contact_fraction and <prefix>.strict_energy, read by read_time_step into a definition
// with fields stroke_fraction, contact_fraction and energy_check.
void add_speed_bound_keys(config::Schema& s, const std::string& prefix);
void check_time_step(const config::Config& c, const std::string& prefix, double dt,
                     const std::vector<dem::Species>& species);
// The keys of add_speed_bound_keys, when the definition has the fields ("" prefix: top level).
template <class Def>
void read_speed_bounds(const config::Config& c, const std::string& prefix, Def& d) {
  if constexpr (requires { d.stroke_fraction; d.contact_fraction; d.energy_check; }) {
    const std::string p = prefix.empty() ? "" : prefix + ".";
    d.stroke_fraction = c.real(p + "stroke_fraction");
    d.contact_fraction = c.real(p + "contact_fraction");
    d.energy_check = c.boolean(p + "strict_energy") ? dem::EnergyCheck::Fail : dem::EnergyCheck::Warn;
  }
}
template <class Def>
void read_time_step(const config::Config& c, const std::string& prefix, Def& d, const std::vector<dem::Species>& species) {
  if (c.has(prefix + ".dt")) d.dt = c.real(prefix + ".dt");
  d.dt_fraction = c.real(prefix + ".dt_fraction");
  if (c.has(prefix + ".skin")) d.skin = c.real(prefix + ".skin");
  if (c.has(prefix + ".watch_shell")) d.watch_shell = c.real(prefix + ".watch_shell");
  read_speed_bounds(c, prefix, d);
  check_time_step(c, prefix, d.dt, species);
}
// One line for a summary: "dt 1.234e-09 s (adhesive_stroke bound)".
std::string time_step_line(double dt, dem::DtBound bound);

class Checks;  // validation.hpp

// [primary] and [agglomerate]. The reader with `checks` collects its problems there; the one
// without throws them all.
void add_agglomerate_keys(config::Schema& s);
dem::AgglomerateDef read_agglomerate_def(const config::Config& c, Checks& checks);
dem::AgglomerateDef read_agglomerate_def(const config::Config& c);
// The stored agglomerate of agglomerate.file (nullopt when absent or unreadable: the problem is in
// `checks`, at agglomerate.file). Where agglomerate.file is written in the config, a build key
// given as well ([agglomerate], and [primary] when `primary_too`) is a conflict.
std::optional<dem::Agglomerate> check_agglomerate_file(const config::Config& c, Checks& checks, bool primary_too);

// carrier.set (a stored set or a carriers config) and carrier.names (names or ids; absent or
// ["all"]: every carrier); `what` says what the carriers are for.
void add_carrier_set_keys(config::Schema& s, const std::string& what);
// The carrier set file: carrier.set itself, or for a carriers config the set it builds (the seeded
// `admix carriers`, no STL/OFF meshes) as <output stem>_carriers.h5 beside the result.
std::filesystem::path carrier_set_file(const config::Config& cfg, const std::filesystem::path& out_path);
// carrier.set before any work: the file exists; a stored set holds the named carriers; a carriers
// config passes that command's validation and builds the named carriers. Problems go to `checks`.
void check_carrier_set(const config::Config& cfg, Checks& checks);
// The named carriers of the set, in the order given. A carrier id (its index in the set) stands
// for its name unless a carrier is called so. Unknown names are config errors at carrier.names
// (or carrier.set) naming the file and the carriers it has, all reported together.
std::vector<io::StoredCarrier> read_carrier_set(const config::Config& cfg, const std::filesystem::path& file);

// Builds with a progress line on the step count.
dem::Agglomerate build_agglomerate_with_progress(const dem::AgglomerateDef& d, const CommonOptions& opts);

}  // namespace admix::pipeline

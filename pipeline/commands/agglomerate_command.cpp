// SPDX-License-Identifier: MIT
// `admix agglomerate CONFIG`: builds an agglomerate (dem_micro/scenes/agglomerate.hpp), with a
// chosen structure when agglomerate.target_packing_fraction or target_coordination is set, and
// stores it with its attached contacts for reuse (pipeline/io/agglomerate_io.hpp). JSON:
// n_particles, radius_of_gyration_m, packing_fraction, coordination_number, n_contacts,
// stretched_contacts, initial_radius_of_gyration_m (plus converged, compaction_capped, steps,
// output). A build that does not come to rest, misses its target or is not one body stops with
// exit 1 and writes nothing.
// The [primary] and [agglomerate] keys are shared with `admix impact`, which builds one the same
// way when it is not given a stored file.
#include "pipeline/commands/dem_keys.hpp"
#include "pipeline/commands/registry.hpp"
#include "pipeline/commands/validation.hpp"

#include "dem_micro/scenes/agglomerate.hpp"
#include "pipeline/io/agglomerate_io.hpp"
#include "pipeline/io/provenance.hpp"

#include <fmt/format.h>

#include <chrono>

namespace admix::pipeline {

using config::Key;
using config::Schema;
using config::Type;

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
  // Attached contacts with a gap: what a reload from positions alone would have lost.
  std::int64_t stretched = 0;
  for (const auto& c : a.contacts) {
    const auto i = static_cast<std::size_t>(c.i), j = static_cast<std::size_t>(c.j);
    stretched += (a.positions[i] - a.positions[j]).norm() > a.radii[i] + a.radii[j] ? 1 : 0;
  }
  JsonLine json;
  json.add("n_particles", a.n_particles)
      .add("radius_of_gyration_m", a.radius_of_gyration_m)
      .add("packing_fraction", a.packing_fraction)
      .add("coordination_number", a.coordination_number)
      .add("n_contacts", a.n_contacts)
      .add("stretched_contacts", stretched)
      .add("initial_radius_of_gyration_m", a.initial_radius_of_gyration_m)
      .add("converged", a.converged)
      .add("compaction_capped", a.compaction_capped)
      .add("steps", a.steps)
      .add("dt_s", a.dt)
      .add("dt_bound", dem::dt_bound_name(a.dt_bound))
      .add("energy_created_checks", a.energy.checks)
      .add("output", out_path.string());
  if (a.energy.checks > 0)
    fmt::print(stderr, "warning: the relaxing agglomerate gained energy with nothing pulling ({} checks, first at step "
                       "{}: +{:.3g} % of its energy scale); lower agglomerate.stroke_fraction or dt_fraction\n",
               a.energy.checks, a.energy.step, 100.0 * a.energy.relative_rise());
  const std::string summary = fmt::format(
      "agglomerate ({}): {} primaries, radius of gyration {:.4g} um (placed {:.4g} um), packing fraction {:.4f}, "
      "coordination number {:.3f} ({} contacts, {} stretched), outer radius {:.4g} um, {} steps, {}{}{}\nwrote {}",
      a.placement, a.n_particles, a.radius_of_gyration_m * 1e6, a.initial_radius_of_gyration_m * 1e6,
      a.packing_fraction, a.coordination_number, a.n_contacts, stretched, a.outer_radius_m * 1e6, a.steps,
      time_step_line(a.dt, a.dt_bound),
      a.compaction_capped ? " (compaction stopped by max_steps while still compacting)" : "",
      a.converged ? "" : " (NOT steady: max_steps reached; impacts refuse it)", out_path.string());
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
  c.validate = [](const config::Config& cfg) {
    Checks checks(cfg);
    read_agglomerate_def(cfg, checks);
    return checks.diagnostics();
  };
  return c;
}

}  // namespace admix::pipeline

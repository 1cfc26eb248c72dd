// SPDX-License-Identifier: MIT
// `admix mix CONFIG`: a small-batch DEM mixer (dem_micro/scenes/mixer.hpp; Papers I, II and V of
// the thesis): a Couette shear cell or a vibrating cell loaded with carriers (spheres with a
// log-normal size distribution, or multisphere carriers of a stored set), agglomerates (read
// from agglomerate.file or built from [primary]/[agglomerate]), free drug and fines.
// HDF5: /observables/mix/<name>/{step, time, value} time series (H5MD observables: mixing index,
// SAC, coated fraction, damage ratio, coordination ratio, free fraction, contact counts, layers,
// clusters, lumps, kinetic energies per species, wall work, St), /observables/mix/collision_stats
// (records::CollisionStats), /mix (summary, the cell's walls, the layout), /particles/mix frames
// (start and end of the drive, and every snapshot_interval), provenance. With
// mixer.checkpoint_every or mixer.checkpoint_wall_time it writes checkpoints of the drive;
// `admix mix CONFIG --resume FILE` continues one and ends in the same result as a run that was
// never interrupted.
#include "pipeline/commands/dem_keys.hpp"
#include "pipeline/commands/mix_output.hpp"
#include "pipeline/commands/registry.hpp"
#include "pipeline/commands/validation.hpp"

#include "dem_micro/scenes/mixer.hpp"
#include "pipeline/commands/progress.hpp"
#include "pipeline/io/agglomerate_io.hpp"
#include "pipeline/io/carrier_io.hpp"
#include "pipeline/io/collision_stats_io.hpp"
#include "pipeline/io/particle_snapshots.hpp"
#include "pipeline/io/provenance.hpp"
#include "pipeline/io/temp_files.hpp"

#include <fmt/format.h>

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <numbers>
#include <fstream>
#include <iterator>
#include <sstream>

namespace admix::pipeline {
namespace {

using config::Key;
using config::Schema;
using config::Type;

Schema mix_schema() {
  Schema s("mix");
  const dem::MixerDef d;
  auto real = [&](const std::string& path, const std::string& unit, double def, std::optional<double> min, bool min_ex,
                  const std::string& doc) {
    s.add(Key{.path = path, .type = Type::Real, .unit = unit, .default_value = def, .min = min, .min_exclusive = min_ex,
              .doc = doc});
  };
  auto integer = [&](const std::string& path, std::int64_t def, double min, const std::string& doc) {
    s.add(Key{.path = path, .type = Type::Integer, .default_value = def, .min = min, .doc = doc});
  };
  s.add(Key{.path = "mixer.kind", .type = Type::String, .default_value = std::string("couette"),
            .choices = {"couette", "vibrating"}, .doc = "Couette shear cell or vibrating cuboid cell"});
  integer("mixer.seed", 1, 0.0, "seed of the filling and the orientations");
  real("mixer.settle_time", "s", d.settle_time, 0.0, false, "settling under gravity with the walls at rest");
  real("mixer.mix_time", "s", d.mix_time, 0.0, true, "duration of the drive");
  real("mixer.sample_interval", "s", d.sample_interval, 0.0, true, "interval of the blend metrics");
  real("mixer.snapshot_interval", "s", d.snapshot_interval, 0.0, false,
       "interval of particle snapshots (0: start and end of the drive)");
  s.add(Key{.path = "mixer.gravity", .type = Type::RealList, .unit = "m/s^2",
            .default_value = std::vector<double>{d.gravity.x(), d.gravity.y(), d.gravity.z()}, .doc = "gravity vector"});
  integer("mixer.fill_attempts", d.fill_attempts, 1.0, "random placements tried per object before the load is refused");
  s.add(Key{.path = "mixer.carrier_only", .type = Type::Boolean, .default_value = false,
            .doc = "carriers and agglomerate stand-ins only (no drug primaries, no fines): collision statistics at "
                   "the carriers' time step"});
  s.add(Key{.path = "mixer.stand_in", .type = Type::String, .default_value = std::string("sphere"),
            .choices = {"sphere", "clump"},
            .doc = "carrier-only mode: an agglomerate is one equivalent sphere or a rigid clump of its primaries"});
  real("mixer.stand_in_packing_fraction", "", d.agglomerate_packing_fraction, 0.0, true,
       "carrier-only mode: packing fraction that sizes the equivalent sphere (R = r_p (N_0 / phi)^(1/3))");
  s.add(Key{.path = "mixer.speed_bins", .type = Type::RealList, .unit = "m/s", .default_value = d.speed_bin_edges,
            .min = 0.0, .doc = "bin edges of the impact-speed distributions f(V)"});
  s.add(Key{.path = "mixer.cluster_size_bins", .type = Type::IntegerList,
            .default_value = std::vector<std::int64_t>(d.cluster_size_edges.begin(), d.cluster_size_edges.end()),
            .min = 1.0, .doc = "bin edges (primary counts) of the cluster-carrier impact rates"});
  real("mixer.collision_gap", "", d.collision_gap_fraction, 0.0, false,
       "a touch is a new collision when the gap opened since the pair's previous touch exceeded this fraction of the "
       "smaller radius (else the same collision goes on)");
  add_time_step_keys(s, "mixer", d.dt_fraction);
  integer("mixer.checkpoint_every", 0, 0.0, "write a checkpoint after every N-th sample of the drive (0: not by count)");
  real("mixer.checkpoint_wall_time", "s", 0.0, 0.0, false,
       "write a checkpoint once this much wall time has passed since the last (0: not by time)");
  s.add(Key{.path = "mixer.checkpoint_file", .type = Type::String, .optional = true,
            .doc = "checkpoint file (default: the result file with .ckpt appended); removed when the run ends"});

  real("couette.inner_radius", "m", d.couette.inner_radius, 0.0, true, "radius of the inner cylinder");
  real("couette.outer_radius", "m", d.couette.outer_radius, 0.0, true, "radius of the outer cylinder");
  real("couette.height", "m", d.couette.height, 0.0, true, "height between bottom and top plates");
  real("couette.speed", "rad/s", d.couette.angular_velocity, 0.0, true, "angular velocity of the rotating cylinder");
  s.add(Key{.path = "couette.rotate", .type = Type::String, .default_value = std::string("inner"),
            .choices = {"inner", "outer"}, .doc = "which cylinder rotates"});
  real("couette.spin_up_time", "s", 0.0, 0.0, false, "linear spin-up of the rotation after settling");
  auto vec3 = [&](const std::string& path, const std::string& unit, const Eigen::Vector3d& v, const std::string& doc) {
    s.add(Key{.path = path, .type = Type::RealList, .unit = unit, .default_value = std::vector<double>{v.x(), v.y(), v.z()},
              .min = 0.0, .doc = doc});
  };
  vec3("vibrating.size", "m", d.vibrating.size, "cell size along x, y, z");
  vec3("vibrating.amplitude", "m", d.vibrating.amplitude, "vibration amplitude along x, y, z");
  vec3("vibrating.frequency", "Hz", d.vibrating.frequency, "vibration frequency along x, y, z");

  add_species_keys(s, "carrier", 50e-6, "carrier sphere (median radius), or with carrier.set the bodies' material");
  integer("carrier.count", d.n_carriers, 2.0, "number of carriers");
  real("carrier.radius_gsd", "", 1.0, 1.0, false, "geometric standard deviation of the log-normal carrier radius");
  integer("carrier.size_classes", 1, 1.0, "equal-probability size classes of the carrier spheres (one species each)");
  add_carrier_set_keys(s, "carriers of the mixer (cycled over carrier.count)");
  s.add(Key{.path = "agglomerate.file", .type = Type::String, .optional = true,
            .doc = "stored agglomerate (HDF5 from `admix agglomerate`); absent: build one from [primary]/[agglomerate]"});
  add_agglomerate_keys(s);
  integer("load.agglomerates", 0, 0.0, "agglomerates loaded (copies at random orientations)");
  integer("load.free_drug", 0, 0.0, "single drug primaries loaded");
  integer("load.fines", 0, 0.0, "fines loaded (ternary blends)");
  add_species_keys(s, "fines", 2.5e-6, "fine excipient particle");
  for (const char* pair : {"drug_carrier", "fines_carrier", "fines_drug"})
    s.add(Key{.path = std::string("work_of_adhesion.") + pair, .type = Type::Real, .unit = "J/m^2", .optional = true,
              .min = 0.0, .doc = std::string("Gamma of the ") + pair + " pair (default sqrt of the two species' Gamma)"});
  real("wall.youngs_modulus", "Pa", 2e11, 0.0, true, "wall: Young modulus E");
  s.add(Key{.path = "wall.poisson_ratio", .type = Type::Real, .default_value = 0.3, .min = -1.0, .max = 0.5,
            .min_exclusive = true, .max_exclusive = true, .doc = "wall: Poisson ratio"});
  s.add(Key{.path = "wall.restitution", .type = Type::Real, .default_value = 0.5, .min = 0.0, .max = 1.0,
            .min_exclusive = true, .doc = "wall: restitution coefficient"});
  real("wall.sliding_friction", "", 0.5, 0.0, false, "wall: sliding friction");
  real("wall.rolling_friction", "", 0.0, 0.0, false, "wall: rolling friction");
  real("wall.work_of_adhesion", "J/m^2", 0.0, 0.0, false, "wall: Gamma with itself (pairs sqrt(Gamma_p Gamma_w))");
  s.add(Key{.path = "output.file", .type = Type::String, .default_value = std::string("mix.h5"),
            .doc = "result file (HDF5)"});
  return s;
}

Eigen::Vector3d vec3_of(const config::Config& c, const std::string& key, std::vector<config::Diagnostic>& errors) {
  const auto v = c.reals(key);
  if (v.size() != 3) {
    errors.push_back(c.error(key, "needs three values (x, y, z), got " + std::to_string(v.size())));
    return Eigen::Vector3d::Zero();
  }
  return {v[0], v[1], v[2]};
}

dem::MixerDef read_def(const config::Config& c, Checks& checks) {
  std::vector<config::Diagnostic> errors;
  dem::MixerDef d;
  d.kind = c.string("mixer.kind") == "couette" ? dem::MixerKind::Couette : dem::MixerKind::Vibrating;
  d.seed = static_cast<std::uint64_t>(c.integer("mixer.seed"));
  d.settle_time = c.real("mixer.settle_time");
  d.mix_time = c.real("mixer.mix_time");
  d.sample_interval = c.real("mixer.sample_interval");
  if (d.sample_interval > d.mix_time) errors.push_back(c.error("mixer.sample_interval", "must not exceed mixer.mix_time"));
  d.snapshot_interval = c.real("mixer.snapshot_interval");
  d.gravity = vec3_of(c, "mixer.gravity", errors);
  d.fill_attempts = static_cast<int>(c.integer("mixer.fill_attempts"));
  d.carrier_only = c.boolean("mixer.carrier_only");
  d.stand_in = c.string("mixer.stand_in") == "clump" ? dem::AgglomerateStandIn::RigidClump
                                                     : dem::AgglomerateStandIn::EquivalentSphere;
  d.agglomerate_packing_fraction = c.real("mixer.stand_in_packing_fraction");
  if (!(d.agglomerate_packing_fraction < 0.75))
    errors.push_back(c.error("mixer.stand_in_packing_fraction", "must be below 0.75"));
  d.speed_bin_edges = c.reals("mixer.speed_bins");
  if (d.speed_bin_edges.size() < 2 || !std::is_sorted(d.speed_bin_edges.begin(), d.speed_bin_edges.end()))
    errors.push_back(c.error("mixer.speed_bins", "needs at least two ascending edges"));
  d.cluster_size_edges.clear();
  for (std::int64_t v : c.integers("mixer.cluster_size_bins")) d.cluster_size_edges.push_back(static_cast<int>(v));
  if (d.cluster_size_edges.size() < 2 || !std::is_sorted(d.cluster_size_edges.begin(), d.cluster_size_edges.end()))
    errors.push_back(c.error("mixer.cluster_size_bins", "needs at least two ascending edges"));
  d.collision_gap_fraction = c.real("mixer.collision_gap");
  checks.guard("mixer.dt", [&] { read_time_step(c, "mixer", d, {}); });  // the species bound a given dt below, once read
  d.couette.inner_radius = c.real("couette.inner_radius");
  d.couette.outer_radius = c.real("couette.outer_radius");
  d.couette.height = c.real("couette.height");
  d.couette.angular_velocity = c.real("couette.speed");
  d.couette.rotate_outer = c.string("couette.rotate") == "outer";
  d.couette.spin_up_time = c.real("couette.spin_up_time");
  if (d.kind == dem::MixerKind::Couette && !(d.couette.outer_radius > d.couette.inner_radius))
    errors.push_back(c.error("couette.outer_radius", "the walls intersect: must exceed couette.inner_radius"));
  d.vibrating.size = vec3_of(c, "vibrating.size", errors);
  d.vibrating.amplitude = vec3_of(c, "vibrating.amplitude", errors);
  d.vibrating.frequency = vec3_of(c, "vibrating.frequency", errors);
  if (d.kind == dem::MixerKind::Vibrating && d.vibrating.size.minCoeff() <= 0.0)
    errors.push_back(c.error("vibrating.size", "must be > 0 on every axis"));
  if (d.kind == dem::MixerKind::Vibrating &&
      (d.vibrating.amplitude.array() * d.vibrating.frequency.array()).maxCoeff() <= 0.0)
    errors.push_back(c.error("vibrating.frequency", "at least one axis needs an amplitude and a frequency > 0"));
  d.carrier = read_species(c, "carrier");
  d.n_carriers = static_cast<int>(c.integer("carrier.count"));
  d.carrier_radius_gsd = c.real("carrier.radius_gsd");
  d.carrier_size_classes = static_cast<int>(c.integer("carrier.size_classes"));
  d.drug = read_species(c, "primary");
  d.n_agglomerates = static_cast<int>(c.integer("load.agglomerates"));
  d.n_free_drug = static_cast<int>(c.integer("load.free_drug"));
  d.n_fines = static_cast<int>(c.integer("load.fines"));
  d.fines = read_species(c, "fines");
  {
    // A given dt against the Rayleigh time of the species the world surely holds, at radii no
    // smaller than there (the carrier spheres' median is above their smallest class).
    std::vector<dem::Species> held;
    if (!c.has("carrier.set")) held.push_back(d.carrier);
    if (!d.carrier_only && (d.n_agglomerates > 0 || d.n_free_drug > 0)) held.push_back(d.drug);
    if (d.n_fines > 0) held.push_back(d.fines);
    checks.guard("mixer.dt", [&] { check_time_step(c, "mixer", d.dt, held); });
  }
  if (c.has("work_of_adhesion.drug_carrier")) d.gamma_drug_carrier = c.real("work_of_adhesion.drug_carrier");
  if (c.has("work_of_adhesion.fines_carrier")) d.gamma_fines_carrier = c.real("work_of_adhesion.fines_carrier");
  if (c.has("work_of_adhesion.fines_drug")) d.gamma_fines_drug = c.real("work_of_adhesion.fines_drug");
  d.wall_material.youngs_modulus = c.real("wall.youngs_modulus");
  d.wall_material.poisson_ratio = c.real("wall.poisson_ratio");
  d.wall_material.restitution = c.real("wall.restitution");
  d.wall_material.sliding_friction = c.real("wall.sliding_friction");
  d.wall_material.rolling_friction = c.real("wall.rolling_friction");
  d.wall_work_of_adhesion = c.real("wall.work_of_adhesion");
  checks.add(errors);
  return d;
}

dem::MixerDef read_def(const config::Config& c) {
  Checks checks(c);
  dem::MixerDef d = read_def(c, checks);
  checks.raise();
  return d;
}

// Everything the run checks before its work, collected: the mixer keys, the carrier set, and the
// agglomerates of the load (agglomerate.file: readable, an admix agglomerate, no build key beside
// it; else the build keys).
std::vector<config::Diagnostic> validate_mix_config(const config::Config& cfg) {
  Checks checks(cfg);
  const dem::MixerDef def = read_def(cfg, checks);
  check_carrier_set(cfg, checks);
  if (def.n_agglomerates > 0) {
    if (cfg.has("agglomerate.file")) check_agglomerate_file(cfg, checks, true);
    else read_agglomerate_def(cfg, checks);
  }
  return checks.diagnostics();
}

// Checkpoint files: a header line, the hash of the resolved config (checkpoint keys left out, so a
// resumed run may change how often it checkpoints), then the scene's bytes. Written to a
// temporary file and renamed, so a run killed while writing leaves the previous checkpoint whole.
constexpr const char* kCheckpointHeader = "admix mix checkpoint 1\n";

std::uint64_t config_hash(const config::Config& cfg) {
  std::uint64_t h = fnv1a("");
  std::istringstream in(cfg.resolved_toml());
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("checkpoint_", 0) == 0) continue;
    h = fnv1a(line + "\n", h);
  }
  return h;
}

std::filesystem::path checkpoint_path(const config::Config& cfg, const std::filesystem::path& out) {
  return cfg.has("mixer.checkpoint_file") ? std::filesystem::path(cfg.string("mixer.checkpoint_file"))
                                          : std::filesystem::path(out.string() + ".ckpt");
}

void write_checkpoint(const std::filesystem::path& file, std::uint64_t hash, const std::vector<std::uint8_t>& bytes) {
  const std::filesystem::path tmp = file.string() + ".tmp-" + std::to_string(::getpid());
  const io::TempFileGuard guard(tmp);  // a signal while writing leaves no partial checkpoint
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    f << kCheckpointHeader;
    f.write(reinterpret_cast<const char*>(&hash), sizeof hash);
    f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    f.flush();
    if (!f) throw std::runtime_error("cannot write the checkpoint " + tmp.string());
  }
  std::filesystem::rename(tmp, file);
}

std::vector<std::uint8_t> read_checkpoint(const std::filesystem::path& file, std::uint64_t hash) {
  std::ifstream f(file, std::ios::binary);
  std::string header(std::strlen(kCheckpointHeader), '\0');
  if (!f.read(header.data(), static_cast<std::streamsize>(header.size())) || header != kCheckpointHeader)
    throw std::invalid_argument(file.string() + ": not an admix mix checkpoint");
  std::uint64_t stored = 0;
  if (!f.read(reinterpret_cast<char*>(&stored), sizeof stored))
    throw std::invalid_argument(file.string() + ": truncated checkpoint");
  if (stored != hash)
    throw std::invalid_argument(file.string() + ": the checkpoint was written for another config (the resolved "
                                                "configs differ); resume with the config and --set of the run");
  return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

// One H5MD observable: /observables/mix/<name>/{step, time, value} with the unit on value.
void write_series(io::H5Writer& w, const std::string& name, const std::vector<dem::MixerSample>& s,
                  const std::function<double(const dem::MixerSample&)>& get, const std::string& unit) {
  const std::string g = "/observables/mix/" + name;
  std::vector<std::int64_t> step;
  std::vector<double> time, value;
  for (const auto& x : s) {
    step.push_back(x.step);
    time.push_back(x.time);
    value.push_back(get(x));
  }
  w.write(g + "/step", step);
  w.write(g + "/time", time);
  w.attribute(g + "/time", "unit", std::string("s"));
  w.write(g + "/value", value);
  if (!unit.empty()) w.attribute(g + "/value", "unit", unit);
}

// The summary line's word on the plateau: a regime read from a blend still changing is provisional.
std::string plateau_note(const dem::MixerResult& r) {
  if (r.regime.empty()) return "";
  if (r.plateau.reached) return fmt::format(" (settled since {:.3g} s of drive)", r.plateau.since_s);
  return " (provisional: M and free drug still changing at the end of the drive)";
}

int run_mix_command(const config::Config& cfg, const CommonOptions& opts) {
  const auto t0 = std::chrono::steady_clock::now();
  dem::MixerDef def = read_def(cfg);
  def.threads = opts.threads > 0 ? opts.threads : 1;
  def.seed = static_cast<std::uint64_t>(cfg.integer("mixer.seed"));
  const auto out_path = output_path(opts, cfg.string("output.file"));
  std::vector<dem::shapes::TriangleMesh> body_meshes;  // body frame, for ParaView
  if (cfg.has("carrier.set"))
    for (const io::StoredCarrier& sc : read_carrier_set(cfg, carrier_set_file(cfg, out_path))) {
      def.bodies.push_back(io::carrier_body(sc));
      body_meshes.push_back(io::body_frame_mesh(sc));
    }
  dem::Agglomerate agg;
  const bool drug = def.n_agglomerates > 0;
  if (drug) {
    agg = cfg.has("agglomerate.file") ? io::read_agglomerate(cfg.string("agglomerate.file"))
                                      : build_agglomerate_with_progress(read_agglomerate_def(cfg), opts);
    def.agglomerates = {agg.positions};
    def.drug = agg.primary;
  }
  try {
    dem::validate_mixer(def);  // before the result file is opened
  } catch (const std::invalid_argument& e) {
    // The scene names the problem; the config says where: the load, or the cell.
    const std::string what = e.what();
    const bool load = what.find("load") != std::string::npos || what.find("carrier") != std::string::npos;
    throw config::InputError({cfg.error(load ? "carrier.count" : "mixer.kind", what)});
  }
  const std::uint64_t hash = config_hash(cfg);
  const std::filesystem::path ckpt = checkpoint_path(cfg, out_path);
  dem::MixerCheckpoints checkpoints;
  checkpoints.every_samples = static_cast<int>(cfg.integer("mixer.checkpoint_every"));
  checkpoints.every_wall_s = cfg.real("mixer.checkpoint_wall_time");
  if (checkpoints.every_samples > 0 || checkpoints.every_wall_s > 0.0)
    checkpoints.write = [&](const std::vector<std::uint8_t>& bytes) { write_checkpoint(ckpt, hash, bytes); };
  if (!opts.resume.empty()) checkpoints.resume = read_checkpoint(opts.resume, hash);
  io::H5Writer w(out_path);

  Progress progress("mix", 1000, opts.quiet);
  const double total = def.settle_time + def.mix_time;
  dem::MixerResult r = dem::run_mixer(
      def,
      [&](int phase, double t, double) {
        const double done = phase == 0 ? t : def.settle_time + t;
        progress.update(static_cast<std::int64_t>(1000.0 * done / total));
      },
      checkpoints);
  progress.finish();

  using S = dem::MixerSample;
  const auto& s = r.samples;
  write_series(w, "mixing_index", s, [](const S& x) { return x.mixing_index; }, "");
  write_series(w, "sac_percent", s, [](const S& x) { return x.sac_percent; }, "%");
  write_series(w, "coated_fraction", s, [](const S& x) { return x.coated_fraction; }, "");
  write_series(w, "damage_ratio", s, [](const S& x) { return x.damage_ratio; }, "");
  write_series(w, "coordination_ratio", s, [](const S& x) { return x.coordination_ratio; }, "");
  write_series(w, "free_fraction", s, [](const S& x) { return x.free_fraction; }, "");
  write_series(w, "direct_drug", s, [](const S& x) { return double(x.n_direct); }, "");
  write_series(w, "indirect_drug", s, [](const S& x) { return double(x.n_indirect); }, "");
  write_series(w, "contacts_drug_drug", s, [](const S& x) { return double(x.drug_drug); }, "");
  write_series(w, "contacts_drug_carrier", s, [](const S& x) { return double(x.drug_carrier); }, "");
  write_series(w, "contacts_fines_fines", s, [](const S& x) { return double(x.fines_fines); }, "");
  write_series(w, "contacts_fines_carrier", s, [](const S& x) { return double(x.fines_carrier); }, "");
  write_series(w, "contacts_fines_drug", s, [](const S& x) { return double(x.fines_drug); }, "");
  write_series(w, "contacts_carrier_carrier", s, [](const S& x) { return double(x.carrier_carrier); }, "");
  write_series(w, "free_clusters", s, [](const S& x) { return double(x.n_free_clusters); }, "");
  write_series(w, "largest_free_cluster", s, [](const S& x) { return double(x.largest_free_cluster); }, "");
  write_series(w, "dbscan_clusters", s, [](const S& x) { return double(x.n_dbscan_clusters); }, "");
  write_series(w, "carrier_lumps", s, [](const S& x) { return double(x.n_lumps); }, "");
  write_series(w, "largest_lump", s, [](const S& x) { return double(x.largest_lump); }, "");
  write_series(w, "wall_work", s, [](const S& x) { return x.wall_work_J; }, "J");
  write_series(w, "stokes_number", s, [](const S& x) { return x.stokes; }, "");
  const char* roles[] = {"carrier", "drug", "fines", "stand_in"};
  for (int k = 0; k < 4; ++k) {
    write_series(w, std::string("ke_translational_") + roles[k], s,
                 [k](const S& x) { return x.ke_translational[static_cast<std::size_t>(k)]; }, "J");
    write_series(w, std::string("ke_rotational_") + roles[k], s,
                 [k](const S& x) { return x.ke_rotational[static_cast<std::size_t>(k)]; }, "J");
  }
  std::vector<std::int64_t> loads;
  for (const auto& x : s) loads.insert(loads.end(), x.load.begin(), x.load.end());
  w.write("/observables/mix/load/value", loads, {s.size(), static_cast<std::size_t>(def.n_carriers)});
  w.attribute("/observables/mix/load/value", "meaning", std::string("drug attached to each carrier, per sample"));
  io::write_collision_stats(w, r.stats);
  mix_output::write_walls(w, r.layout.walls, def.vibrating.size);
  // Multisphere carriers: each shape's surface in its body frame, and the shape of each body
  // (carrier k is shape k mod shapes), so export-vtk can pose the surfaces with /mix/body_pose.
  for (std::size_t k = 0; k < body_meshes.size(); ++k) {
    const std::string g = "/mix/carrier_meshes/" + std::to_string(k);
    std::vector<double> v;
    std::vector<std::int64_t> t;
    for (const auto& x : body_meshes[k].vertices) v.insert(v.end(), {x.x(), x.y(), x.z()});
    for (const auto& f : body_meshes[k].faces) t.insert(t.end(), {f[0], f[1], f[2]});
    w.write(g + "/vertices", v, {v.size() / 3, 3});
    w.attribute(g + "/vertices", "unit", std::string("m"));
    w.write(g + "/triangles", t, {t.size() / 3, 3});
    w.write(g + "/name", def.bodies[k].name);
  }
  if (!body_meshes.empty()) {
    std::vector<std::int64_t> shape;
    for (int c = 0; c < def.n_carriers; ++c) shape.push_back(c % static_cast<int>(body_meshes.size()));
    w.write("/mix/body_shape", shape);
  }
  mix_output::write_frames(w, r);
  w.write("/mix/role", r.layout.role);
  w.attribute("/mix/role", "meaning", std::string("per particle: 0 carrier (sphere or sub-sphere), 1 drug, 2 fines, 3 "
                                                  "agglomerate stand-in; /particles/mix species holds the same"));
  w.write("/mix/carrier_of", r.layout.carrier_of);
  w.write("/mix/carrier_radius_m", r.layout.carrier_radius);
  // The blend when the drive starts (what a population balance of the drive starts from): drug
  // per carrier and drug per free cluster.
  w.write("/mix/drive_start/load", s.front().load);
  w.write("/mix/drive_start/free_cluster_sizes", s.front().free_cluster_sizes);
  w.attribute("/mix/drive_start/free_cluster_sizes", "meaning",
              std::string("drug primaries in each cluster attached to no carrier at the start of the drive"));
  const dem::MixerSample& last = s.back();
  w.write("/mix/summary/final_mixing_index", last.mixing_index);
  w.write("/mix/summary/final_sac_percent", last.sac_percent);
  w.write("/mix/summary/final_damage_ratio", last.damage_ratio);
  w.write("/mix/summary/final_free_fraction", last.free_fraction);
  w.write("/mix/summary/regime", r.regime);
  w.write("/mix/summary/plateau_reached", static_cast<std::int64_t>(r.plateau.reached ? 1 : 0));
  const dem::PlateauRules pr;
  w.attribute("/mix/summary/plateau_reached", "meaning",
              fmt::format("1 when M and the free drug fraction stayed within {:g} and {:g} of their final-window means "
                          "over at least the last {:g} % of the samples (the blend has settled)",
                          pr.mixing_index_tol, pr.free_fraction_tol, 100.0 * pr.hold_fraction));
  w.write("/mix/summary/plateau_since_s", r.plateau.since_s);
  w.write("/mix/summary/stokes_number", r.st);
  w.write("/mix/summary/lambda", r.lambda);
  w.write("/mix/summary/dt_s", r.dt);
  w.write("/mix/summary/steps", r.steps);
  w.write("/mix/summary/particle_steps_per_s", r.particle_steps_per_s);
  w.write("/mix/summary/drive_start_s", r.layout.drive_start_s);
  if (drug) io::write_agglomerate(w, agg);

  io::RunInfo info;
  info.seeds = {def.seed};
  if (drug && !cfg.has("agglomerate.file")) info.seeds.push_back(static_cast<std::uint64_t>(cfg.integer("agglomerate.seed")));
  info.threads = def.threads;
  info.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  io::write_provenance(w, &cfg, opts, info);
  w.commit();
  std::error_code ec;
  if (checkpoints.write) std::filesystem::remove(ckpt, ec);  // the run is complete; its result replaces it

  const auto& st = r.stats;
  const int n_drug = last.n_drug;
  JsonLine json;
  json.add("n_carriers", def.n_carriers)
      .add("n_drug", n_drug)
      .add("n_particles", r.layout.n_particles)
      .add("duration_s", st.duration_s)
      .add("final_mixing_index", last.mixing_index)
      .add("final_sac_percent", last.sac_percent)
      .add("final_damage_ratio", last.damage_ratio)
      .add("final_free_fraction", last.free_fraction)
      .add("carrier_collision_rate_hz", st.carrier_carrier_rate_per_s)
      .add("carrier_wall_rate_hz", st.carrier_wall_rate_per_s)
      .add("agglomerate_impact_rate_hz", st.agglomerate_carrier_rate_per_s)
      .add("carrier_contact_rate_hz", st.carrier_carrier_contact_rate_per_s)
      .add("carrier_wall_contact_rate_hz", st.carrier_wall_contact_rate_per_s)
      .add("agglomerate_contact_rate_hz", st.agglomerate_carrier_contact_rate_per_s)
      .add("collision_gap", st.collision_gap_fraction)
      .add("particle_steps_per_s", r.particle_steps_per_s)
      .add("dt_s", r.dt)
      .add("steps", r.steps)
      .add("stokes_number", r.st)
      .add("lambda", r.lambda)
      .add("regime", r.regime)
      .add("plateau_reached", r.plateau.reached)
      .add("plateau_since_s", r.plateau.since_s)
      .add("mode", st.mode)
      .add("wall_s", info.wall_s)
      .add("output", out_path.string());
  const std::string text = fmt::format(
      "mixer ({}, {}): {} carriers, {} drug, {} particles; dt {:.3g} s, {} steps, {:.3g} particle-steps/s\n"
      "  final M {:.4f}, SAC {:.3f} %, damage ratio {:.4f}, free drug {:.4f}, regime {}{}\n"
      "  collisions per carrier: carrier-carrier {:.4g} /s, carrier-wall {:.4g} /s, cluster impacts {:.4g} /s\n"
      "  contact begins per carrier: carrier-carrier {:.4g} /s, carrier-wall {:.4g} /s, cluster {:.4g} /s\n",
      def.kind == dem::MixerKind::Couette ? "couette" : "vibrating", st.mode, def.n_carriers, n_drug,
      r.layout.n_particles, r.dt, r.steps, r.particle_steps_per_s, last.mixing_index, last.sac_percent,
      last.damage_ratio, last.free_fraction, r.regime.empty() ? "-" : r.regime, plateau_note(r),
      st.carrier_carrier_rate_per_s,
      st.carrier_wall_rate_per_s, st.agglomerate_carrier_rate_per_s, st.carrier_carrier_contact_rate_per_s,
      st.carrier_wall_contact_rate_per_s, st.agglomerate_carrier_contact_rate_per_s);
  emit(opts, json, text + "wrote " + out_path.string());
  return 0;
}

}  // namespace

Command make_mix_command() {
  Command c;
  c.name = "mix";
  c.help = "small-batch DEM mixer (Couette shear cell or vibrating cell): blend metrics over time and collision "
           "statistics for the population balance";
  c.schema = mix_schema;
  c.run = run_mix_command;
  c.validate = validate_mix_config;
  c.resumable = true;
  return c;
}

}  // namespace admix::pipeline

// SPDX-License-Identifier: MIT
// Wall-collision dispersion test (docs/methods/scenes_and_metrics.md; Paper IV of the thesis): seeded shell
// placement, the pull onto a frozen carrier (sphere or rigid multisphere body), the kinetic-energy
// stop criterion, the wall impact at each speed on a copy of the built world with the carrier
// free, and the unit metrics (dispersion_metrics.cpp).
#include "dem_micro/scenes/dispersion.hpp"

#include "dem_micro/scenes/dispersion_impact.hpp"
#include "dem_micro/scenes/seeded_random.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <set>
#include <mutex>
#include <sstream>
#include <stdexcept>

namespace admix::dem {

namespace {

using V3 = Eigen::Vector3d;

constexpr std::uint64_t kShellStream = 0x64697370ULL;  // "disp"

void fail(const std::string& what) { throw std::invalid_argument("dispersion: " + what); }

std::size_t uz(int k) { return static_cast<std::size_t>(k); }

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Uniform-in-volume non-overlapping centres in the shell r_in <= |x| <= r_out (brute-force
// overlap test: a unit holds at most a few thousand drug).
std::vector<V3> place_in_shell(int n, double r_drug, double r_in, double r_out, std::uint64_t seed) {
  SeededStream rng(seed, kShellStream);
  std::vector<V3> out;
  out.reserve(uz(n));
  const double a3 = r_in * r_in * r_in;
  const double b3 = r_out * r_out * r_out;
  const double min_d2 = 4.0 * r_drug * r_drug;
  const std::int64_t max_tries = 2000LL * n + 10000;
  std::int64_t tries = 0;
  while (static_cast<int>(out.size()) < n) {
    if (++tries > max_tries) {
      std::ostringstream os;
      os << "could not place " << n << " non-overlapping drug particles in the shell (placed " << out.size()
         << " in " << max_tries << " tries); increase shell_thickness or lower n_drug";
      fail(os.str());
    }
    const double r = std::cbrt(a3 + rng.uniform() * (b3 - a3));
    const V3 x = r * rng.unit_vector();
    bool free = true;
    for (const V3& y : out)
      if ((x - y).squaredNorm() < min_d2) {
        free = false;
        break;
      }
    if (free) out.push_back(x);
  }
  return out;
}

void validate_counts(std::int64_t v, std::int64_t min, const char* what) {
  if (v < min) fail(std::string(what) + " must be >= " + std::to_string(min) + " (got " + std::to_string(v) + ")");
}

double gamma_carrier_drug(const DispersionDef& d) {
  return d.gamma_carrier_drug ? *d.gamma_carrier_drug : std::sqrt(d.carrier.work_of_adhesion * d.drug.work_of_adhesion);
}

using detail::carrier_frame;

double unit_kinetic_energy(const World& w) { return w.kinetic_energy_translational() + w.kinetic_energy_rotational(); }

SiteEnergyCheck site_energy_check(const DispersionDef& def, const UnitMetrics& m) {
  const DispersionCarrier& b = *def.body;
  SiteEnergyCheck c;
  c.input_median = b.site_energy_median;
  c.input_geometric_sd = b.site_energy_geometric_sd;
  c.sites = log_stats(b.site_work_of_adhesion);
  std::vector<double> touched;
  std::set<int> distinct;
  for (int site : m.contact_site) {
    touched.push_back(b.site_work_of_adhesion[uz(site)]);
    distinct.insert(site);
  }
  c.contacted = log_stats(touched);
  c.r_star = log_stats(m.contact_r_star);
  c.distinct_sites = static_cast<int>(distinct.size());
  // ln F_C = ln(1.5 pi Gamma_cd / sqrt(Gamma_cc)) + ln(Gamma_k) / 2 + ln R* (BodyDef site rule).
  const double median_in = c.input_median > 0.0 ? c.input_median : c.sites.median;
  c.predicted_median_N = 1.5 * std::numbers::pi * gamma_carrier_drug(def) *
                         std::sqrt(median_in / def.carrier.work_of_adhesion) * c.r_star.median;
  const double ls = std::log(c.input_geometric_sd);
  c.predicted_geometric_sd = std::exp(std::sqrt(0.25 * ls * ls + c.r_star.var_log));
  c.measured_median_N = m.contact_force.median;
  c.measured_geometric_sd = m.contact_force.geometric_sd;
  return c;
}

}  // namespace

double bounding_radius(const DispersionCarrier& c) {
  double r = 0.0;
  for (std::size_t k = 0; k < c.radii.size(); ++k) r = std::max(r, c.offsets[k].norm() + c.radii[k]);
  return r;
}

int shell_capacity(const DispersionDef& d) {
  constexpr double kRsaSaturation = 0.3841;
  const double r = d.drug.radius;
  const double r_in = (d.body ? bounding_radius(*d.body) : d.carrier.radius) + r + d.shell_gap;
  const double r_out = r_in + d.shell_thickness;
  const double swept = std::pow(r_out + r, 3) - std::pow(std::max(r_in - r, 0.0), 3);
  const double n = kRsaSaturation * swept / (r * r * r);
  return n < 2e9 ? static_cast<int>(n) : 2000000000;
}

void validate_dispersion(const DispersionDef& d) {
  if (d.n_drug < 1) fail("the unit needs at least one drug particle (n_drug = " + std::to_string(d.n_drug) + ")");
  if (d.speeds.empty()) fail("at least one impact speed is needed");
  for (double v : d.speeds)
    if (!(v > 0.0) || !std::isfinite(v)) fail("impact speeds must be positive (got " + std::to_string(v) + " m/s)");
  validate_species(d.carrier);
  validate_species(d.drug);
  validate_material_named(d.wall_material, d.wall_work_of_adhesion, "wall");
  if (d.gamma_carrier_drug && !(*d.gamma_carrier_drug >= 0.0)) fail("gamma_carrier_drug must be >= 0");
  if (!(gamma_carrier_drug(d) > 0.0)) fail("the carrier-drug work of adhesion must be > 0: without it no drug sticks");
  if (d.body) {
    const DispersionCarrier& b = *d.body;
    const std::string what = "carrier body '" + b.name + "': ";
    if (b.radii.empty()) fail(what + "no sub-spheres");
    if (b.offsets.size() != b.radii.size()) fail(what + "offsets and radii differ in number");
    if (!b.site_work_of_adhesion.empty() && b.site_work_of_adhesion.size() != b.radii.size())
      fail(what + "site energies and sub-spheres differ in number");
    if (!b.site_work_of_adhesion.empty() && !(d.carrier.work_of_adhesion > 0.0))
      fail(what + "site energies need the carrier's work_of_adhesion > 0");
    if (!(b.mass > 0.0) || !(b.principal_inertia.minCoeff() > 0.0)) fail(what + "mass and inertia must be > 0");
  }
  if (!(d.shell_gap >= 0.0) || !(d.shell_thickness > 0.0)) fail("shell_gap must be >= 0 and shell_thickness > 0");
  if (!(d.pull_fraction > 0.0 && d.pull_fraction < 1.0)) fail("pull_fraction must be in (0, 1)");
  if (!(d.ke_tolerance > 0.0)) fail("ke_tolerance must be > 0");
  if (!(d.wall_gap >= 0.0)) fail("wall_gap must be >= 0");
  if (!(d.crush_fraction > 0.0 && d.crush_fraction < 0.5))
    fail("crush_fraction must be in (0, 0.5) (below the engine's runaway-overlap limit)");
  validate_counts(d.build_check_interval, 1, "build_check_interval");
  validate_counts(d.build_max_steps, 1, "build_max_steps");
  validate_counts(d.impact_check_interval, 1, "impact_check_interval");
  validate_counts(d.stable_checks, 1, "stable_checks");
  validate_counts(d.impact_max_steps, 1, "impact_max_steps");
  validate_counts(d.polar_bins, 1, "polar_bins");
  validate_counts(d.azimuth_bins, 1, "azimuth_bins");
  validate_counts(d.force_bins, 1, "force_bins");
  validate_counts(d.threads, 0, "threads");
  // Last: the shell needs the checked sizes and body.
  if (d.n_drug > shell_capacity(d))
    fail("n_drug = " + std::to_string(d.n_drug) + " cannot be placed: the placement shell" +
         (d.body ? " of carrier '" + d.body->name + "'" : std::string()) + " holds at most about " +
         std::to_string(shell_capacity(d)) +
         " drug particles (random sequential addition saturates at packing 0.384); lower n_drug or widen "
         "shell_thickness");
}

DispersionResult run_dispersion(const DispersionDef& def, const DispersionProgress& progress, const DispersionRuns& runs) {
  validate_dispersion(def);
  const auto t_build = std::chrono::steady_clock::now();
  const int n = def.n_drug;
  const bool body = def.body.has_value();
  const double r_d = def.drug.radius;
  const double r_b = body ? bounding_radius(*def.body) : def.carrier.radius;
  const double r_in = r_b + r_d + def.shell_gap;
  const double r_out = r_in + def.shell_thickness;
  const std::vector<V3> x0 = place_in_shell(n, r_d, r_in, r_out, def.seed);

  // The wall lies below anything the shell can hold. The domain floor is the wall plane: no
  // centre reaches it without a runaway overlap; crushed drug is sent below it (see the impacts).
  const double wall_z = -(r_out + r_d + def.wall_gap);
  WorldDef wd;
  Species carrier_species = def.carrier;
  // A body's species gives material and Gamma_cc; its radius only sizes the time step and the
  // grid levels, so it is the bounding radius (the drug sets the Rayleigh time).
  if (body) carrier_species.radius = r_b;
  wd.species = {def.drug, carrier_species};
  if (def.gamma_carrier_drug)
    wd.pairs.push_back(PairOverride{.species_a = 0, .species_b = 1, .work_of_adhesion = *def.gamma_carrier_drug});
  detail::add_target_wall(wd, def, wall_z, r_b);
  World world(std::move(wd));
  for (const V3& x : x0) world.add_sphere(SphereDef{.species = 0, .position = x});
  int carrier = n;  // the sphere, or the first sub-sphere
  if (body) {
    world.add_body(body_def(*def.body, 1, true));
  } else {
    carrier = world.add_sphere(SphereDef{.species = 1, .position = V3::Zero(), .frozen = true});
  }

  // ---- building ----
  // Reference carrier-drug contact: R* of the drug on the bounding sphere, the species Gamma_cd
  // (no site factor), m* = m_drug (frozen carrier). For a sphere it is the actual contact.
  PairMaterial pm_ref = world.pair_material(0, carrier);
  pm_ref.gamma = gamma_carrier_drug(def);
  const JkrScale cs_ref = make_jkr_scale(pm_ref, r_d * r_b / (r_d + r_b));
  const double f_pull = def.pull_fraction * cs_ref.F_C;
  DispersionResult out;
  out.dt = world.dt();
  out.wall_z_m = wall_z;
  AdhesiveUnit& unit = out.unit;
  unit.bounding_radius_m = r_b;
  unit.ke_limit_J = def.ke_tolerance * n * cs_ref.F_C * cs_ref.delta_C;
  bool built = false;
  while (world.step_count() < def.build_max_steps) {
    const std::vector<char> attached = attached_drug(world, world.contacts(true), n);
    const bool all_attached = std::count(attached.begin(), attached.end(), char{1}) == n;
    if (all_attached && world.step_count() > 0 && unit_kinetic_energy(world) < unit.ke_limit_J) {
      built = true;
      break;
    }
    // Pull only what is not yet held, towards the centre (of mass, at the origin): attached drug
    // relaxes without a load.
    for (int k = 0; k < n; ++k) {
      const V3 to_centre = -world.position(k);
      world.set_external_force(k, attached[uz(k)] ? V3::Zero() : V3(f_pull * to_centre.normalized()));
    }
    world.run(std::min(def.build_check_interval, def.build_max_steps - world.step_count()));
    if (progress) progress(0, world.step_count());
  }
  if (!built) {
    std::ostringstream os;
    os << "dispersion: the adhesive unit was not built within build_max_steps = " << def.build_max_steps << " ("
       << count_attached_drug(world, world.contacts(true), n) << " of " << n << " drug attached, kinetic energy "
       << unit_kinetic_energy(world) << " J, limit " << unit.ke_limit_J
       << " J); raise build_max_steps or pull_fraction, or give the drug a "
       << "rolling friction (without it, drug rolling or spinning on the carrier keeps its kinetic energy)";
    throw std::runtime_error(os.str());
  }
  for (int k = 0; k < n; ++k) world.set_external_force(k, V3::Zero());
  const UnitMetricsOptions mopt{.polar_bins = def.polar_bins, .azimuth_bins = def.azimuth_bins,
                                .force_bins = def.force_bins};
  unit.steps = world.step_count();
  unit.kinetic_energy_J = unit_kinetic_energy(world);
  unit.drug_positions.assign(world.positions().begin(), world.positions().begin() + n);
  unit.metrics = measure_unit(world, n, carrier_frame(world, body, carrier), mopt);
  unit.adhesion = adhesion_energy(world, world.contacts(true), n);
  unit.carrier_mass_kg = body ? def.body->mass : world.mass(carrier);
  for (int k = 0; k < n; ++k) unit.drug_mass_kg += world.mass(k);
  if (body && !def.body->site_work_of_adhesion.empty()) unit.site_energy = site_energy_check(def, unit.metrics);
  unit.build_wall_s = seconds_since(t_build);

  // ---- impacts: a copy of the built world per speed, the carrier free ----
  detail::ImpactSetup setup{.n_loose = n, .body = body, .carrier = carrier, .wall_z = wall_z,
                            .r_star_min = detail::smallest_loose_r_star(
                                r_d, body ? std::span<const double>(def.body->radii) : std::span<const double>())};
  const std::size_t ns = def.speeds.size();
  out.runs.resize(ns);
  std::vector<std::size_t> which = runs.speeds;
  if (which.empty())
    for (std::size_t s = 0; s < ns; ++s) which.push_back(s);
  for (const std::size_t s : which)
    if (s >= ns) throw std::invalid_argument("dispersion: speed index " + std::to_string(s) + " is not in the sweep");
  std::mutex finished_mutex;
  detail::for_each_task(
      which.size(), def.threads,
      [&](std::size_t j) {
        const std::size_t s = which[j];
        const double v = def.speeds[s];
        detail::ImpactOutcome o = detail::fire_at_wall(world, setup, def, v, [&](std::int64_t step) {
          if (progress) progress(static_cast<int>(s) + 1, step);
        });
        DispersionRun& run = out.runs[s];
        run.speed_m_s = v;
        run.impact_energy_J = 0.5 * (unit.carrier_mass_kg + unit.drug_mass_kg) * v * v;
        run.energy_ratio = energy_ratio(unit.carrier_mass_kg + unit.drug_mass_kg, v, unit.adhesion.total_J);
        run.momentum_before = o.momentum_before;
        run.state_before = std::move(o.state_before);
        run.steps = o.steps;
        run.max_overlap_m = o.max_overlap_m;
        run.carrier_rebound_velocity_m_s = o.carrier_rebound_velocity_m_s;
        run.carrier_omega_after = o.carrier_omega_after;
        run.n_crushed = o.n_crushed;
        run.rebounded = o.rebounded;
        run.settled = o.settled;
        run.after = measure_unit(*o.world, n, carrier_frame(*o.world, body, carrier), mopt);
        run.dispersion_ratio = static_cast<double>(run.after.n_detached) / n;
        run.state_after = std::move(o.state_after);
        run.wall_s = o.wall_s;
        if (runs.finished) {
          const std::lock_guard<std::mutex> lock(finished_mutex);
          runs.finished(s, out);
        }
      },
      [&](std::size_t j) {
        std::ostringstream os;
        os << "dispersion: impact at " << def.speeds[which[j]] << " m/s"
           << (body ? " on carrier '" + def.body->name + "'" : std::string());
        return os.str();
      });
  return out;
}

}  // namespace admix::dem

// SPDX-License-Identifier: MIT
// Wall-collision dispersion test (DESIGN.md §5, §6; Paper IV of the thesis): seeded shell
// placement, the pull onto a frozen carrier, the kinetic-energy stop criterion, the wall impact
// at each speed on a copy of the built world, and the unit metrics (attachment through the
// contact graph, carrier contact points, spherical histograms, the JKR work of separation).
#include "dem_micro/scenes/dispersion.hpp"

#include "dem_micro/scenes/metrics.hpp"
#include "dem_micro/scenes/seeded_random.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace admix::dem {

namespace {

using V3 = Eigen::Vector3d;

constexpr std::uint64_t kShellStream = 0x64697370ULL;  // "disp"

void fail(const std::string& what) { throw std::invalid_argument("dispersion: " + what); }

std::size_t uz(int k) { return static_cast<std::size_t>(k); }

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

bool is_carrier(int id, std::span<const int> carrier_ids) {
  return std::find(carrier_ids.begin(), carrier_ids.end(), id) != carrier_ids.end();
}

// Drug connected to the carrier (directly or through drug-drug contacts), and the carrier contacts
// of every drug. Removed particles take part in no contact.
struct Attachment {
  std::vector<char> attached;
  std::vector<int> carrier_contacts;
  std::vector<IndexPair> drug_edges;
  std::vector<IndexPair> carrier_edges;  // (drug, carrier id)
};

Attachment attachment(const World& w, std::span<const ContactInfo> contacts, int n, std::span<const int> carrier_ids) {
  Attachment a;
  a.carrier_contacts.assign(uz(n), 0);
  std::vector<char> direct(uz(n), 0);
  for (const ContactInfo& c : contacts) {
    if (!c.touching || w.is_removed(c.i) || w.is_removed(c.j)) continue;
    const bool i_drug = c.i < n;
    const bool j_drug = c.j < n;
    if (i_drug && j_drug) {
      a.drug_edges.push_back({c.i, c.j});
    } else if (i_drug != j_drug) {
      const int d = i_drug ? c.i : c.j;
      const int o = i_drug ? c.j : c.i;
      if (!is_carrier(o, carrier_ids)) continue;
      direct[uz(d)] = 1;
      ++a.carrier_contacts[uz(d)];
      a.carrier_edges.push_back({d, o});
    }
  }
  // Connected components of the drug graph; a component touching the carrier is attached.
  const std::vector<int> label = connected_components(n, a.drug_edges);
  std::vector<char> comp_attached(uz(n), 0);
  for (int k = 0; k < n; ++k)
    if (direct[uz(k)]) comp_attached[uz(label[uz(k)])] = 1;
  a.attached.assign(uz(n), 0);
  for (int k = 0; k < n; ++k) a.attached[uz(k)] = comp_attached[uz(label[uz(k)])];
  return a;
}

int count_attached(const Attachment& a) {
  return static_cast<int>(std::count(a.attached.begin(), a.attached.end(), char{1}));
}

void validate_counts(std::int64_t v, std::int64_t min, const char* what) {
  if (v < min) fail(std::string(what) + " must be >= " + std::to_string(min) + " (got " + std::to_string(v) + ")");
}

}  // namespace

double contact_work_of_separation(const PairMaterial& pm, const ContactScale& cs) {
  if (!(pm.gamma > 0.0)) return 0.0;
  const double delta_eq = jkr_overlap(pm, cs, cs.a0);  // zero-force point of the attached branch
  return -jkr_energy(pm, cs, delta_eq);
}

AdhesionEnergy adhesion_energy(const World& w, std::span<const ContactInfo> contacts, int n_drug) {
  AdhesionEnergy e;
  for (const ContactInfo& c : contacts) {
    if (!c.touching || w.is_removed(c.i) || w.is_removed(c.j)) continue;
    const bool i_drug = c.i < n_drug;
    const bool j_drug = c.j < n_drug;
    if (!i_drug && !j_drug) continue;  // carrier sub-sphere pairs are not adhesion to break
    const double work = contact_work_of_separation(w.pair_material(c.i, c.j), w.contact_scale(c.i, c.j));
    (i_drug && j_drug ? e.drug_drug_J : e.carrier_drug_J) += work;
    e.total_J += work;
  }
  return e;
}

double energy_ratio(double total_mass, double speed, double adhesion_energy_J) {
  const double e_impact = 0.5 * total_mass * speed * speed;
  if (adhesion_energy_J > 0.0) return e_impact / adhesion_energy_J;
  return e_impact > 0.0 ? std::numeric_limits<double>::infinity() : 0.0;
}

UnitMetrics measure_unit(const World& w, int n_drug, std::span<const int> carrier_ids, const V3& carrier_centre,
                         int polar_bins, int azimuth_bins) {
  const std::vector<ContactInfo> contacts = w.contacts(true);
  const Attachment a = attachment(w, contacts, n_drug, carrier_ids);
  UnitMetrics m;
  m.n_attached = count_attached(a);
  m.n_detached = n_drug - m.n_attached;
  m.drug_drug_contacts = static_cast<std::int64_t>(a.drug_edges.size());
  m.carrier_drug_contacts = static_cast<std::int64_t>(a.carrier_edges.size());
  m.drug_histogram.assign(uz(polar_bins * azimuth_bins), 0.0);
  m.force_histogram.assign(uz(polar_bins * azimuth_bins), 0.0);
  const V3 impact_dir(0.0, 0.0, -1.0);
  auto bin_of = [&](int d) {
    const V3 r = (w.position(d) - carrier_centre).normalized();
    const double theta = std::acos(std::clamp(r.dot(impact_dir), -1.0, 1.0));
    double phi = std::atan2(r.y(), r.x());
    if (phi < 0.0) phi += 2.0 * std::numbers::pi;
    const int ib = std::min(polar_bins - 1, static_cast<int>(theta / std::numbers::pi * polar_bins));
    const int jb = std::min(azimuth_bins - 1, static_cast<int>(phi / (2.0 * std::numbers::pi) * azimuth_bins));
    return uz(ib * azimuth_bins + jb);
  };
  for (int d = 0; d < n_drug; ++d) {
    if (!a.attached[uz(d)]) continue;
    ++m.contact_points[uz(std::min(a.carrier_contacts[uz(d)], 3))];
    m.drug_histogram[bin_of(d)] += 1.0;
  }
  for (const IndexPair& e : a.carrier_edges) m.force_histogram[bin_of(e.i)] += w.contact_scale(e.i, e.j).F_C;
  return m;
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
  const double gamma_cd = d.gamma_carrier_drug ? *d.gamma_carrier_drug
                                               : std::sqrt(d.carrier.work_of_adhesion * d.drug.work_of_adhesion);
  if (!(gamma_cd > 0.0)) fail("the carrier-drug work of adhesion must be > 0: without it no drug sticks");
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
}

namespace {

ParticleState take_state(const World& w) {
  ParticleState s;
  s.step = w.step_count();
  s.time = w.time();
  s.position.assign(w.positions().begin(), w.positions().end());
  s.velocity.assign(w.velocities().begin(), w.velocities().end());
  return s;
}

double drug_kinetic_energy(const World& w) { return w.kinetic_energy_translational() + w.kinetic_energy_rotational(); }

}  // namespace

DispersionResult run_dispersion(const DispersionDef& def, const DispersionProgress& progress) {
  validate_dispersion(def);
  const int n = def.n_drug;
  const double r_d = def.drug.radius;
  const double r_c = def.carrier.radius;
  const double r_in = r_c + r_d + def.shell_gap;
  const double r_out = r_in + def.shell_thickness;
  const std::vector<V3> x0 = place_in_shell(n, r_d, r_in, r_out, def.seed);

  // The wall lies below anything the shell can hold; crushed drug leaves through the domain floor.
  const double wall_z = -(r_out + r_d + def.wall_gap);
  WorldDef wd;
  wd.species = {def.drug, def.carrier};
  if (def.gamma_carrier_drug)
    wd.pairs.push_back(PairOverride{.species_a = 0, .species_b = 1, .work_of_adhesion = *def.gamma_carrier_drug});
  wd.walls.push_back(WallDef{.name = "target", .kind = WallKind::Plane, .point = V3(0.0, 0.0, wall_z),
                             .direction = V3::UnitZ(), .material = def.wall_material,
                             .work_of_adhesion = def.wall_work_of_adhesion});
  const double extent = 50.0 * r_c;
  wd.options.domain = Domain{.lo = V3(-extent, -extent, wall_z + (1.0 - def.crush_fraction) * r_d),
                             .hi = V3::Constant(extent), .policy = Domain::Policy::Remove};
  wd.options.dt = def.dt;
  wd.options.dt_fraction = def.dt_fraction;
  wd.options.skin = def.skin;
  wd.options.threads = 1;
  World world(std::move(wd));
  for (const V3& x : x0) world.add_sphere(SphereDef{.species = 0, .position = x});
  const int carrier = world.add_sphere(SphereDef{.species = 1, .position = V3::Zero(), .frozen = true});
  const std::vector<int> carrier_ids{carrier};

  // ---- building ----
  const ContactScale cs_cd = world.contact_scale(0, carrier);
  const double f_pull = def.pull_fraction * cs_cd.F_C;
  DispersionResult out;
  out.dt = world.dt();
  out.wall_z_m = wall_z;
  AdhesiveUnit& unit = out.unit;
  unit.ke_limit_J = def.ke_tolerance * n * cs_cd.F_C * cs_cd.delta_C;
  bool built = false;
  while (world.step_count() < def.build_max_steps) {
    const Attachment a = attachment(world, world.contacts(true), n, carrier_ids);
    const bool all_attached = count_attached(a) == n;
    if (all_attached && world.step_count() > 0 && drug_kinetic_energy(world) < unit.ke_limit_J) {
      built = true;
      break;
    }
    // Pull only what is not yet held: attached drug relaxes without a load.
    for (int k = 0; k < n; ++k) {
      const V3 to_centre = world.position(carrier) - world.position(k);
      world.set_external_force(k, a.attached[uz(k)] ? V3::Zero() : V3(f_pull * to_centre.normalized()));
    }
    world.run(std::min(def.build_check_interval, def.build_max_steps - world.step_count()));
    if (progress) progress(0, world.step_count());
  }
  if (!built) {
    const Attachment a = attachment(world, world.contacts(true), n, carrier_ids);
    std::ostringstream os;
    os << "dispersion: the adhesive unit was not built within build_max_steps = " << def.build_max_steps << " ("
       << count_attached(a) << " of " << n << " drug attached, kinetic energy " << drug_kinetic_energy(world)
       << " J, limit " << unit.ke_limit_J << " J); raise build_max_steps or pull_fraction, or give the drug a "
       << "rolling friction (without it, drug rolling or spinning on the carrier keeps its kinetic energy)";
    throw std::runtime_error(os.str());
  }
  for (int k = 0; k < n; ++k) world.set_external_force(k, V3::Zero());
  unit.steps = world.step_count();
  unit.kinetic_energy_J = drug_kinetic_energy(world);
  unit.drug_positions.assign(world.positions().begin(), world.positions().begin() + n);
  unit.metrics = measure_unit(world, n, carrier_ids, V3::Zero(), def.polar_bins, def.azimuth_bins);
  unit.adhesion = adhesion_energy(world, world.contacts(true), n);
  unit.carrier_mass_kg = world.mass(carrier);
  for (int k = 0; k < n; ++k) unit.drug_mass_kg += world.mass(k);

  // ---- impacts: a copy of the built world per speed ----
  for (std::size_t s = 0; s < def.speeds.size(); ++s) {
    const double v = def.speeds[s];
    World w = world;
    w.set_frozen(carrier, false);
    for (int k = 0; k <= n; ++k) {
      w.set_velocity(k, V3(0.0, 0.0, -v));
      w.set_omega(k, V3::Zero());
    }
    DispersionRun run;
    run.speed_m_s = v;
    run.impact_energy_J = 0.5 * (unit.carrier_mass_kg + unit.drug_mass_kg) * v * v;
    run.energy_ratio = energy_ratio(unit.carrier_mass_kg + unit.drug_mass_kg, v, unit.adhesion.total_J);
    run.state_before = take_state(w);
    w.reset_max_overlap_peak();
    const std::int64_t start = w.step_count();
    int last_attached = -1;
    int unchanged = 0;
    while (w.step_count() - start < def.impact_max_steps) {
      w.run(std::min(def.impact_check_interval, def.impact_max_steps - (w.step_count() - start)));
      if (progress) progress(static_cast<int>(s) + 1, w.step_count() - start);
      bool on_wall = false;
      for (const WallContactInfo& c : w.wall_contacts()) on_wall = on_wall || c.particle == carrier;
      // Only the wall (directly or through crushed drug) can turn the carrier round.
      run.rebounded = !on_wall && w.velocity(carrier).z() > 0.0;
      if (!run.rebounded) continue;
      const int now = count_attached(attachment(w, w.contacts(true), n, carrier_ids));
      unchanged = now == last_attached ? unchanged + 1 : 0;
      last_attached = now;
      if (unchanged >= def.stable_checks) {
        run.settled = true;
        break;
      }
    }
    run.steps = w.step_count() - start;
    run.max_overlap_m = w.max_overlap_peak();
    run.carrier_rebound_velocity_m_s = w.velocity(carrier).z();
    run.n_crushed = static_cast<int>(w.removed().size());
    run.after = measure_unit(w, n, carrier_ids, w.position(carrier), def.polar_bins, def.azimuth_bins);
    run.dispersion_ratio = static_cast<double>(run.after.n_detached) / n;
    run.state_after = take_state(w);
    out.runs.push_back(std::move(run));
  }
  return out;
}

}  // namespace admix::dem

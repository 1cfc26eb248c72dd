// SPDX-License-Identifier: MIT
// Impact scene (docs/methods/scenes_and_metrics.md; Paper III of the thesis): agglomerate against a frozen sphere
// or multisphere carrier, metrics per impact (damage ratio, capture ratio, largest fragment, fragment sizes, DBSCAN
// clusters, collision number of Moreno-Atanasio and Ghadiri 2006, max overlap), and the seeded
// parallel sweep over speeds x directions.
#include "dem_micro/scenes/impact.hpp"

#include "dem_micro/scenes/metrics.hpp"
#include "dem_micro/scenes/peak_size.hpp"
#include "dem_micro/scenes/seeded_random.hpp"

#include <omp.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace admix::dem {

namespace {

using V3 = Eigen::Vector3d;

void fail(const std::string& what) { throw std::invalid_argument("impact: " + what); }

// Contact state used to decide that an impact is over.
struct ContactState {
  std::int64_t drug_contacts = 0;
  int captured = 0;
  int fragments = 0;
  bool operator==(const ContactState&) const = default;
};

struct Measured {
  ContactState state;
  std::vector<IndexPair> drug_edges;
  std::vector<char> attached;
};

Measured measure(const World& w, int n) {
  Measured m;
  m.attached.assign(static_cast<std::size_t>(n), 0);
  for (const ContactInfo& c : w.contacts(true)) {
    const bool i_drug = c.i < n;
    const bool j_drug = c.j < n;
    if (i_drug && j_drug) m.drug_edges.push_back({c.i, c.j});
    else if (i_drug) m.attached[static_cast<std::size_t>(c.i)] = 1;
    else if (j_drug) m.attached[static_cast<std::size_t>(c.j)] = 1;
  }
  m.state.drug_contacts = static_cast<std::int64_t>(m.drug_edges.size());
  m.state.captured = count_captured(n, m.drug_edges, m.attached);
  m.state.fragments = fragment_statistics(n, m.drug_edges).n_fragments;
  return m;
}

// CPU time of the calling thread (POSIX), s.
double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

ParticleSnapshot take_snapshot(const World& w) {
  ParticleSnapshot s;
  s.step = w.step_count();
  s.time = w.time();
  s.position.assign(w.positions().begin(), w.positions().end());
  s.velocity.assign(w.velocities().begin(), w.velocities().end());
  return s;
}

}  // namespace

void validate_impact(const Agglomerate& agglomerate, const ImpactDef& def) {
  if (def.n_directions < 1)
    fail("the direction count must be at least 1 (got " + std::to_string(def.n_directions) + ")");
  if (def.speeds.empty()) fail("at least one impact speed is needed");
  for (double v : def.speeds)
    if (!(v > 0.0) || !std::isfinite(v)) fail("impact speeds must be positive (got " + std::to_string(v) + " m/s)");
  if (!(def.gap >= 0.0)) fail("the initial gap must be >= 0");
  if (def.fixed_direction && !(def.fixed_direction->norm() > 0.0) )
    fail("a fixed impact direction must be a non-zero vector");
  if (!def.directions.empty()) {
    if (def.fixed_direction) fail("give either one fixed direction or a list of directions, not both");
    if (static_cast<std::size_t>(def.n_directions) > def.directions.size())
      fail("n_directions = " + std::to_string(def.n_directions) + " exceeds the " +
           std::to_string(def.directions.size()) + " listed directions");
    for (const auto& d : def.directions)
      if (!(d.norm() > 0.0) || !d.allFinite()) fail("every listed impact direction must be a non-zero vector");
  }
  validate_species(def.target);
  validate_species(agglomerate.primary);
  if (def.gamma_carrier_drug && !(*def.gamma_carrier_drug >= 0.0)) fail("gamma_carrier_drug must be >= 0");
  if (def.fixed_steps < 0 || def.max_steps < 1 || def.check_interval < 1 || def.stable_checks < 1)
    fail("step controls must be positive (fixed_steps >= 0, max_steps, check_interval, stable_checks >= 1)");
  if (def.snapshot_interval < 0 || def.snapshot_impacts < 0) fail("snapshot settings must be >= 0");
  if (def.dbscan_min_points < 1) fail("dbscan_min_points must be >= 1");
  if (def.peak_interval < 1) fail("peak_interval must be >= 1");
  for (const CarrierTarget& c : def.carriers) {
    const std::string who = "carrier '" + c.name + "'";
    if (c.offsets.empty() || c.offsets.size() != c.radii.size())
      fail(who + ": sub-sphere offsets and radii must be non-empty and of equal length");
    if (!c.site_work_of_adhesion.empty() && c.site_work_of_adhesion.size() != c.radii.size())
      fail(who + ": site energies and sub-spheres differ in number");
    if (c.mesh.faces.empty()) fail(who + ": no surface mesh (needed for the normalised peak size)");
    if (!(c.equivalent_radius > 0.0)) fail(who + ": the volume-equivalent radius must be positive");
    if (c.descriptors.size() != c.descriptor_names.size()) fail(who + ": descriptor names and values differ in number");
  }
  validate_agglomerate(agglomerate, def.max_initial_overlap_fraction);
}

int impact_count(const ImpactDef& def) {
  return std::max<int>(1, static_cast<int>(def.carriers.size())) * static_cast<int>(def.speeds.size()) * def.n_directions;
}

double multisphere_start_distance(const Agglomerate& agg, const CarrierTarget& carrier, const V3& dir, double gap) {
  V3 c = V3::Zero();
  for (const auto& x : agg.positions) c += x;
  c /= static_cast<double>(agg.positions.size());
  // Primary p at q_p - s dir, sub-sphere k at o_k: with w = q_p - o_k, |w - s dir|^2 = L^2 has
  // roots s = d.w +- sqrt((d.w)^2 - |w|^2 + L^2); coming in from s = +inf, the pair first reaches
  // separation L at the larger root (no real root: the line misses this pair).
  double s_first = -std::numeric_limits<double>::infinity();
  for (std::size_t p = 0; p < agg.positions.size(); ++p) {
    const V3 q = agg.positions[p] - c;
    for (std::size_t k = 0; k < carrier.offsets.size(); ++k) {
      const V3 w = q - carrier.offsets[k];
      const double L = agg.radii[p] + carrier.radii[k] + gap;
      const double b = dir.dot(w);
      const double disc = b * b - w.squaredNorm() + L * L;
      if (disc >= 0.0) s_first = std::max(s_first, b + std::sqrt(disc));
    }
  }
  if (!std::isfinite(s_first)) fail("carrier '" + carrier.name + "': the agglomerate's path misses the carrier");
  return s_first;
}

ImpactOutcome run_impact(const Agglomerate& agg, const ImpactDef& def, int speed_index, int direction_index,
                         int carrier_index) {
  const auto t_wall = std::chrono::steady_clock::now();
  const int n = static_cast<int>(agg.positions.size());
  const double speed = def.speeds.at(static_cast<std::size_t>(speed_index));
  const std::uint64_t seed = impact_seed(def.master_seed, static_cast<std::uint64_t>(direction_index));
  const V3 dir = !def.directions.empty() ? V3(def.directions.at(static_cast<std::size_t>(direction_index)).normalized())
                 : def.fixed_direction      ? V3(def.fixed_direction->normalized())
                                            : direction_from_seed(seed);
  const CarrierTarget* body = def.carriers.empty() ? nullptr : &def.carriers.at(static_cast<std::size_t>(carrier_index));

  WorldDef wd;
  wd.species = {agg.primary, def.target};
  if (def.gamma_carrier_drug) wd.pairs.push_back(PairOverride{.species_a = 0, .species_b = 1, .work_of_adhesion = *def.gamma_carrier_drug});
  wd.options.dt = def.dt;
  wd.options.dt_fraction = def.dt_fraction;
  wd.options.max_relative_speed = speed;  // the agglomerate against the frozen carrier
  wd.options.stroke_fraction = def.stroke_fraction;
  wd.options.contact_fraction = def.contact_fraction;
  wd.options.energy_check = def.energy_check;
  wd.options.skin = def.skin;
  wd.options.watch_shell = def.watch_shell;
  wd.options.threads = 1;
  World world(std::move(wd));

  V3 c = V3::Zero();
  for (const auto& x : agg.positions) c += x;
  c /= n;
  V3 shift;
  if (body) {
    // The leading primaries come within `gap` of the nearest sub-sphere on the way in.
    shift = -multisphere_start_distance(agg, *body, dir, def.gap) * dir - c;
  } else {
    // Agglomerate centred at -(R_c + R_out + gap) dir: its nearest surface point is `gap` from
    // the carrier's surface along the line of centres.
    double r_out = 0.0;
    for (std::size_t k = 0; k < agg.positions.size(); ++k)
      r_out = std::max(r_out, (agg.positions[k] - c).norm() + agg.radii[k]);
    shift = -(def.target.radius + r_out + def.gap) * dir - c;
  }
  for (const auto& x : agg.positions) world.add_sphere(SphereDef{.species = 0, .position = x + shift, .velocity = speed * dir});
  if (body) {
    world.add_body(body_def(*body, 1, true));
  } else {
    world.add_sphere(SphereDef{.species = 1, .position = V3::Zero(), .frozen = true});
  }
  // The stored contacts, stretched necks included, attached as they were at the end of the build.
  attach_contacts(world, agg);

  ImpactOutcome out;
  out.carrier_index = body ? carrier_index : 0;
  out.speed_index = speed_index;
  out.direction_index = direction_index;
  // C_0: the stored attached contacts (a file without them: the overlapping pairs).
  out.initial_contacts = agg.contacts.empty()
                             ? static_cast<std::int64_t>(contacts_from_positions(agg.positions, agg.radii, 0.0).size())
                             : static_cast<std::int64_t>(agg.contacts.size());
  const int global_index = (out.carrier_index * static_cast<int>(def.speeds.size()) + speed_index) * def.n_directions +
                           direction_index;
  const bool snapshots = def.snapshot_interval > 0 && global_index < def.snapshot_impacts;
  if (snapshots) out.snapshots.push_back(take_snapshot(world));

  // Deepest penetration (peak size): the lowest carrier contact point along u = -dir over the
  // impact, sampled every peak_interval steps. A contact point lies on the sub-sphere's surface,
  // x_k + R_k (x_p - x_k) / |x_p - x_k|.
  const V3 up = -dir;
  double deepest = std::numeric_limits<double>::infinity();
  auto sample_peak = [&] {
    for (const ContactInfo& ci : world.contacts(true)) {
      const bool i_drug = ci.i < n, j_drug = ci.j < n;
      if (i_drug == j_drug) continue;
      const int p = i_drug ? ci.i : ci.j, k = i_drug ? ci.j : ci.i;
      const V3 d = world.position(p) - world.position(k);
      const double len = d.norm();
      if (!(len > 0.0)) continue;
      deepest = std::min(deepest, up.dot(world.position(k) + world.radius(k) / len * d));
    }
  };

  // Advance to the next check, snapshot or peak sample, whichever comes first.
  auto next_multiple = [&](std::int64_t every) { return (world.step_count() / every + 1) * every; };
  auto advance_to = [&](std::int64_t target_step) {
    while (world.step_count() < target_step) {
      std::int64_t next = target_step;
      if (snapshots) next = std::min(next, next_multiple(def.snapshot_interval));
      if (body) next = std::min(next, next_multiple(def.peak_interval));
      const double cpu0 = thread_cpu_seconds();
      world.run(next - world.step_count());
      out.engine_cpu_seconds += thread_cpu_seconds() - cpu0;
      if (snapshots && world.step_count() % def.snapshot_interval == 0) out.snapshots.push_back(take_snapshot(world));
      if (body && world.step_count() % def.peak_interval == 0) sample_peak();
    }
  };

  world.reset_max_overlap_peak();
  if (def.fixed_steps > 0) {
    advance_to(def.fixed_steps);
  } else {
    // check_interval and max_steps count steps of the Rayleigh bound: when a speed bound sets a
    // shorter step they stretch by the same factor, so the time an impact is watched for does
    // not depend on which bound won (with 500-step checks at a third of the step an impact
    // ended before the agglomerate had come to rest on the carrier).
    const double stretch = world.dt_bound() == DtBound::Given ? 1.0 : std::max(1.0, world.dt_bounds().rayleigh / world.dt());
    const auto check_every = std::max<std::int64_t>(1, std::llround(static_cast<double>(def.check_interval) * stretch));
    const auto max_steps = std::max<std::int64_t>(1, std::llround(static_cast<double>(def.max_steps) * stretch));
    const double t_touch = def.gap / speed;  // the leading surface reaches the carrier
    ContactState last{-1, -1, -1};
    int unchanged = 0;
    while (world.step_count() < max_steps) {
      advance_to(std::min(max_steps, world.step_count() + check_every));
      const ContactState now = measure(world, n).state;
      if (world.time() > t_touch && now == last) {
        if (++unchanged >= def.stable_checks) break;
      } else {
        unchanged = 0;
      }
      last = now;
    }
    out.at_max_steps = world.step_count() >= max_steps && unchanged < def.stable_checks;
  }

  const Measured m = measure(world, n);
  const FragmentStats frag = fragment_statistics(n, m.drug_edges);
  std::vector<V3> final_positions(world.positions().begin(), world.positions().begin() + n);
  const double diameter = 2.0 * agg.primary.radius;

  records::ImpactRecord& r = out.record;
  r.carrier_id = body ? body->id : 0;
  r.carrier_name = body ? body->name : def.carrier_name;
  if (body) {
    r.descriptor_names = body->descriptor_names;
    r.carrier_descriptors = body->descriptors;
  }
  r.speed_m_s = speed;
  r.direction = {dir[0], dir[1], dir[2]};
  r.seed = seed;
  r.n_primaries = n;
  r.primary_diameter_m = diameter;
  const double gamma_ff = agg.primary.work_of_adhesion;
  r.collision_number = gamma_ff > 0.0 ? collision_number(agg.primary.density, diameter, agg.primary.material.youngs_modulus,
                                                         speed, gamma_ff)
                                      : 0.0;
  r.gamma_ratio = gamma_ff > 0.0 ? world.pair_material(0, n).gamma / gamma_ff : 0.0;
  r.damage_ratio = out.initial_contacts > 0 ? damage_ratio(out.initial_contacts, m.state.drug_contacts) : 0.0;
  if (!agg.contacts.empty()) {
    std::vector<std::uint64_t> now;
    now.reserve(m.drug_edges.size());
    auto key = [](int a, int b) { return (static_cast<std::uint64_t>(std::min(a, b)) << 32) | static_cast<std::uint32_t>(std::max(a, b)); };
    for (const IndexPair& e : m.drug_edges) now.push_back(key(e.i, e.j));
    std::sort(now.begin(), now.end());
    std::int64_t broken = 0;
    for (const IndexPair& e : agg.contacts) broken += std::binary_search(now.begin(), now.end(), key(e.i, e.j)) ? 0 : 1;
    out.broken_initial_fraction = static_cast<double>(broken) / static_cast<double>(agg.contacts.size());
  }
  r.n_captured = m.state.captured;
  r.capture_ratio = static_cast<double>(m.state.captured) / n;
  r.largest_fragment_fraction = frag.largest_fraction;
  r.n_fragments = frag.n_fragments;
  r.fragment_sizes = frag.sizes;
  r.free_fragment_sizes = free_fragment_sizes(n, m.drug_edges, m.attached);
  r.largest_free_fragment_fraction =
      r.free_fragment_sizes.empty() ? 0.0 : static_cast<double>(r.free_fragment_sizes.front()) / n;
  r.n_dbscan_clusters = dbscan(final_positions, diameter, def.dbscan_min_points).n_clusters;
  if (body) {
    sample_peak();
    // NaN when the agglomerate never touched the carrier (no engaged segment: 0/0).
    r.normalised_peak_size = std::isfinite(deepest) ? normalised_peak_size(body->mesh, up, deepest, body->equivalent_radius)
                                                    : std::numeric_limits<double>::quiet_NaN();
  } else {
    r.normalised_peak_size = 1.0;  // a sphere by definition (docs/methods/shapes.md)
  }
  r.max_overlap_m = world.max_overlap_peak();
  r.steps = world.step_count();
  out.particle_steps = static_cast<double>(n) * static_cast<double>(world.step_count());
  out.engine_seconds = world.stats().seconds;
  out.dt = world.dt();
  out.dt_bound = world.dt_bound();
  out.energy = world.energy_creation();
  if (snapshots && out.snapshots.back().step != world.step_count()) out.snapshots.push_back(take_snapshot(world));
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_wall).count();
  return out;
}

std::vector<ImpactOutcome> run_impacts(const Agglomerate& agg, const ImpactDef& def, const std::vector<int>& which,
                                       const ImpactProgress& progress, const ImpactFinished& finished) {
  validate_impact(agg, def);
  const int n_speeds = static_cast<int>(def.speeds.size());
  const int total = impact_count(def);
  for (const int k : which)
    if (k < 0 || k >= total)
      throw std::invalid_argument("impact " + std::to_string(k) + " is not in the sweep (0 to " + std::to_string(total - 1) + ")");
  const int n = static_cast<int>(which.size());
  std::vector<ImpactOutcome> out(which.size());
  std::exception_ptr error;
  int done = 0;
  // No more threads than impacts: an idle thread would only wait at the loop's barrier.
  const int threads = std::max(1, std::min(def.threads > 0 ? def.threads : omp_get_max_threads(), std::max(n, 1)));
  // Each impact is serial and seeded by its own indices; dynamic scheduling only changes which
  // thread runs it, never its numbers.
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (int j = 0; j < n; ++j) {
    bool skip = false;
#pragma omp critical(admix_impact_error)
    skip = static_cast<bool>(error);
    if (skip) continue;
    const int k = which[static_cast<std::size_t>(j)];
    const int ci = k / (n_speeds * def.n_directions);
    const int s = (k / def.n_directions) % n_speeds;
    const int d = k % def.n_directions;
    try {
      out[static_cast<std::size_t>(j)] = run_impact(agg, def, s, d, ci);
      if (finished) {
#pragma omp critical(admix_impact_finished)
        finished(k, out[static_cast<std::size_t>(j)]);
      }
    } catch (const std::exception& e) {
      std::ostringstream os;
      os << "impact " << k << " (";
      if (!def.carriers.empty()) os << "carrier " << def.carriers[static_cast<std::size_t>(ci)].name << ", ";
      os << "speed " << def.speeds[static_cast<std::size_t>(s)] << " m/s, direction " << d << ") stopped: " << e.what();
#pragma omp critical(admix_impact_error)
      if (!error) error = std::make_exception_ptr(std::runtime_error(os.str()));
    }
#pragma omp critical(admix_impact_progress)
    {
      ++done;
      if (progress) progress(done, n);
    }
  }
  if (error) std::rethrow_exception(error);
  return out;
}

ImpactSweep sweep_of(std::vector<ImpactOutcome> impacts) {
  ImpactSweep sweep;
  sweep.impacts = std::move(impacts);
  for (const ImpactOutcome& o : sweep.impacts) {
    sweep.particle_steps += o.particle_steps;
    sweep.compute_seconds += o.engine_seconds;
    sweep.cpu_seconds += o.engine_cpu_seconds;
  }
  return sweep;
}

ImpactSweep run_impact_sweep(const Agglomerate& agg, const ImpactDef& def, const ImpactProgress& progress) {
  std::vector<int> all(static_cast<std::size_t>(impact_count(def)));
  for (std::size_t k = 0; k < all.size(); ++k) all[k] = static_cast<int>(k);
  return sweep_of(run_impacts(agg, def, all, progress));
}

}  // namespace admix::dem

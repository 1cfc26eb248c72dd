// SPDX-License-Identifier: MIT
// Agglomerate builder (DESIGN.md §5): seeded non-overlapping random placement (rejection
// sampling on a cell hash) or a simple-cubic lattice, a weak constant centripetal pull of a
// fraction of the JKR pull-off force F_C = 1.5 pi Gamma R* (less its mean, so that no net force
// acts), and relaxation without the pull.
// The pull phase ends when radius of gyration, packing fraction and coordination number are
// steady; the relaxation without pull ends when, in addition, the kinetic energy is a small
// multiple of the contact work scale F_C delta_C per primary.
#include "dem_micro/scenes/agglomerate.hpp"

#include "dem_micro/scenes/metrics.hpp"
#include "dem_micro/scenes/seeded_random.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

namespace admix::dem {

namespace {

using V3 = Eigen::Vector3d;

constexpr std::uint64_t kPlacementStream = 0x61676731ULL;  // "agg1"

void fail(const std::string& what) { throw std::invalid_argument("agglomerate: " + what); }

std::int64_t cell_key(const V3& x, double h) {
  const auto c = [h](double v) { return static_cast<std::int64_t>(std::floor(v / h)) + (1 << 20); };
  return (c(x[0]) << 42) | (c(x[1]) << 21) | c(x[2]);
}

// Uniform non-overlapping centres in a ball (cube = false) of radius `extent`, or a cube of
// half-edge `extent`, keeping every primary inside the region.
std::vector<V3> place_random(int n, double r, double extent, bool cube, std::uint64_t seed) {
  const double inner = extent - r;
  if (!(inner > 0.0)) fail("region too small for one primary");
  SeededStream rng(seed, kPlacementStream);
  const double h = 2.0 * r;
  std::unordered_map<std::int64_t, std::vector<int>> cells;
  std::vector<V3> out;
  out.reserve(static_cast<std::size_t>(n));
  const std::int64_t max_tries = 2000LL * n + 10000;
  std::int64_t tries = 0;
  while (static_cast<int>(out.size()) < n) {
    if (++tries > max_tries) {
      std::ostringstream os;
      os << "could not place " << n << " non-overlapping primaries (placed " << out.size() << " in " << max_tries
         << " tries); lower initial_packing_fraction";
      fail(os.str());
    }
    V3 x(rng.uniform(-inner, inner), rng.uniform(-inner, inner), rng.uniform(-inner, inner));
    if (!cube && x.norm() > inner) continue;
    bool free = true;
    const V3 c = (x / h).array().floor();
    for (int dx = -1; dx <= 1 && free; ++dx)
      for (int dy = -1; dy <= 1 && free; ++dy)
        for (int dz = -1; dz <= 1 && free; ++dz) {
          const V3 probe = (c + V3(dx + 0.5, dy + 0.5, dz + 0.5)) * h;
          const auto it = cells.find(cell_key(probe, h));
          if (it == cells.end()) continue;
          for (int k : it->second)
            if ((out[static_cast<std::size_t>(k)] - x).squaredNorm() < h * h) free = false;
        }
    if (!free) continue;
    cells[cell_key(x, h)].push_back(static_cast<int>(out.size()));
    out.push_back(x);
  }
  return out;
}

// Simple-cubic lattice points at cell centres ((i + 1/2) s) inside a ball of radius R.
std::vector<V3> place_lattice(double spacing, double radius) {
  std::vector<V3> out;
  const int m = static_cast<int>(std::ceil(radius / spacing)) + 1;
  for (int i = -m; i < m; ++i)
    for (int j = -m; j < m; ++j)
      for (int k = -m; k < m; ++k) {
        const V3 x = spacing * V3(i + 0.5, j + 0.5, k + 0.5);
        if (x.norm() <= radius) out.push_back(x);
      }
  return out;
}

V3 centroid(std::span<const V3> x) {
  V3 c = V3::Zero();
  for (const auto& p : x) c += p;
  return x.empty() ? c : V3(c / static_cast<double>(x.size()));
}

void validate_def(const AgglomerateDef& d) {
  validate_species(d.primary);
  if (d.placement != AgglomeratePlacement::LatticeSphere) {
    if (d.n_primaries < 1) fail("n_primaries must be >= 1 (got " + std::to_string(d.n_primaries) + ")");
    if (!(d.initial_packing_fraction > 0.0 && d.initial_packing_fraction <= 0.3))
      fail("initial_packing_fraction must be in (0, 0.3] for random placement (got " +
           std::to_string(d.initial_packing_fraction) + ")");
  } else {
    if (!(d.lattice_radius > 0.0)) fail("lattice_radius must be > 0");
    if (!(d.lattice_overlap >= 0.0 && d.lattice_overlap < d.primary.radius))
      fail("lattice_overlap must be in [0, r) (got " + std::to_string(d.lattice_overlap) + " m)");
  }
  if (!(d.pull_fraction >= 0.0 && d.pull_fraction < 1.0)) fail("pull_fraction must be in [0, 1)");
  if (d.pull_fraction > 0.0 && !(d.primary.work_of_adhesion > 0.0))
    fail("a centripetal pull scales with the pull-off force and needs work_of_adhesion > 0");
  if (d.check_interval < 1) fail("check_interval must be >= 1");
  if (d.max_steps < 0 || d.relax_steps < 0) fail("step counts must be >= 0");
  if (!(d.steady_tolerance > 0.0) || !(d.ke_tolerance > 0.0)) fail("tolerances must be > 0");
}

void snapshot(const World& w, Agglomerate& a) {
  const auto n = static_cast<std::size_t>(a.n_particles);
  a.positions.assign(w.positions().begin(), w.positions().begin() + static_cast<std::ptrdiff_t>(n));
  const V3 c = centroid(a.positions);
  for (auto& x : a.positions) x -= c;
  a.kinetic_energy_J = w.kinetic_energy_translational() + w.kinetic_energy_rotational();
  a.steps = w.step_count();
  measure_structure(a, static_cast<std::int64_t>(w.n_touching()));
}

// Removes the rigid-body part of the motion (centre-of-mass velocity and rotation about the
// centroid, from I omega = L with the point-mass inertia tensor plus the spheres' own 2/5 m r^2):
// a free agglomerate keeps the momentum and angular momentum the pull gave it, which no contact
// dissipates, so "at rest" means without them.
void remove_rigid_motion(World& w, int n) {
  double m_tot = 0.0;
  V3 p = V3::Zero();
  V3 c = V3::Zero();
  for (int k = 0; k < n; ++k) {
    m_tot += w.mass(k);
    p += w.mass(k) * w.velocity(k);
    c += w.mass(k) * w.position(k);
  }
  const V3 v_cm = p / m_tot;
  c /= m_tot;
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
  V3 l = V3::Zero();
  for (int k = 0; k < n; ++k) {
    const V3 x = w.position(k) - c;
    const double m = w.mass(k);
    const double i_own = 0.4 * m * w.radius(k) * w.radius(k);
    inertia += m * (x.squaredNorm() * Eigen::Matrix3d::Identity() - x * x.transpose()) +
               i_own * Eigen::Matrix3d::Identity();
    l += m * x.cross(w.velocity(k) - v_cm) + i_own * w.omega(k);
  }
  const V3 omega = inertia.ldlt().solve(l);
  for (int k = 0; k < n; ++k) {
    const V3 x = w.position(k) - c;
    w.set_velocity(k, w.velocity(k) - v_cm - omega.cross(x));
    w.set_omega(k, w.omega(k) - omega);
  }
}

}  // namespace

const char* placement_name(AgglomeratePlacement p) {
  switch (p) {
    case AgglomeratePlacement::RandomSphere: return "random_sphere";
    case AgglomeratePlacement::RandomCube: return "random_cube";
    case AgglomeratePlacement::LatticeSphere: return "lattice_sphere";
  }
  return "unknown";
}

void measure_structure(Agglomerate& a, std::int64_t n_contacts) {
  a.n_particles = static_cast<int>(a.positions.size());
  a.n_contacts = n_contacts;
  a.radius_of_gyration_m = radius_of_gyration(a.positions);
  double v = 0.0;
  double outer = 0.0;
  const V3 c = centroid(a.positions);
  for (std::size_t k = 0; k < a.positions.size(); ++k) {
    v += 4.0 / 3.0 * std::numbers::pi * std::pow(a.radii[k], 3);
    outer = std::max(outer, (a.positions[k] - c).norm() + a.radii[k]);
  }
  const double r_e = std::sqrt(5.0 / 3.0) * a.radius_of_gyration_m;
  a.packing_fraction = r_e > 0.0 ? v / (4.0 / 3.0 * std::numbers::pi * r_e * r_e * r_e) : 0.0;
  a.coordination_number = coordination_number(a.n_particles, static_cast<std::size_t>(n_contacts));
  a.outer_radius_m = outer;
}

Agglomerate build_agglomerate(const AgglomerateDef& def, const AgglomerateProgress& progress) {
  validate_def(def);
  const double r = def.primary.radius;
  std::vector<V3> x0;
  if (def.placement == AgglomeratePlacement::LatticeSphere) {
    x0 = place_lattice(2.0 * r - def.lattice_overlap, def.lattice_radius);
    if (x0.empty()) fail("the lattice sphere holds no lattice point");
  } else {
    const double volume = def.n_primaries * 4.0 / 3.0 * std::numbers::pi * r * r * r / def.initial_packing_fraction;
    const bool cube = def.placement == AgglomeratePlacement::RandomCube;
    const double extent = cube ? 0.5 * std::cbrt(volume) : std::cbrt(3.0 * volume / (4.0 * std::numbers::pi));
    x0 = place_random(def.n_primaries, r, extent, cube, def.seed);
  }

  WorldDef wd;
  wd.species = {def.primary};
  wd.options.dt = def.dt;
  wd.options.dt_fraction = def.dt_fraction;
  wd.options.skin = def.skin;
  wd.options.watch_shell = def.watch_shell;
  wd.options.threads = 1;
  World world(std::move(wd));
  for (const auto& x : x0) world.add_sphere(SphereDef{.species = 0, .position = x});

  Agglomerate a;
  a.primary = def.primary;
  a.radii.assign(x0.size(), r);
  a.n_particles = static_cast<int>(x0.size());
  a.seed = def.seed;
  a.placement = placement_name(def.placement);

  const int n = a.n_particles;
  const double r_star = 0.5 * r;
  const double f_c = 1.5 * std::numbers::pi * def.primary.work_of_adhesion * r_star;
  const ContactScale cs = world.contact_scale(0, std::min(1, n - 1));
  const double ke_limit = def.ke_tolerance * f_c * std::max(cs.delta_C, 1e-3 * r) * n;

  const auto rel = [](double now, double before) { return std::abs(now - before) / std::max(std::abs(before), 1e-300); };
  if (def.pull_fraction > 0.0 && n > 1) {
    const double f_pull = def.pull_fraction * f_c;
    Agglomerate prev;
    int steady_count = 0;
    a.converged = false;
    while (world.step_count() < def.max_steps) {
      // Radial pulls towards the centroid do not sum to zero; their mean is removed so that the
      // pull does not drive the agglomerate as a whole, and exerts no torque about the centroid
      // (the x_k - c sum to zero).
      const V3 c = centroid(world.positions());
      std::vector<V3> pulls(static_cast<std::size_t>(n), V3::Zero());
      V3 mean = V3::Zero();
      for (int k = 0; k < n; ++k) {
        const V3 d = c - world.position(k);
        const double dn = d.norm();
        if (dn > 1e-3 * r) pulls[static_cast<std::size_t>(k)] = f_pull * d / dn;
        mean += pulls[static_cast<std::size_t>(k)];
      }
      mean /= n;
      for (int k = 0; k < n; ++k) world.set_external_force(k, pulls[static_cast<std::size_t>(k)] - mean);
      world.run(std::min(def.check_interval, def.max_steps - world.step_count()));
      snapshot(world, a);
      if (progress) progress(world.step_count(), def.max_steps, a);
      // Under the pull the structure decides: the kinetic energy is judged once it is removed.
      if (prev.n_particles > 0) {
        const bool steady = rel(a.radius_of_gyration_m, prev.radius_of_gyration_m) < def.steady_tolerance &&
                            rel(a.packing_fraction, prev.packing_fraction) < def.steady_tolerance &&
                            rel(a.coordination_number, prev.coordination_number) < def.steady_tolerance;
        steady_count = steady ? steady_count + 1 : 0;
        if (steady_count >= 2) {
          a.converged = true;
          break;
        }
      }
      prev = a;
    }
    for (int k = 0; k < n; ++k) world.set_external_force(k, V3::Zero());
    remove_rigid_motion(world, n);
  }
  // Relaxation without the pull: the set number of steps, then (settle) on until the kinetic
  // energy has dissipated and the structure no longer changes.
  world.run(def.relax_steps);
  snapshot(world, a);
  if (def.settle && n > 1) {
    bool settled = false;
    Agglomerate prev = a;
    while (world.step_count() < def.max_steps + def.relax_steps) {
      world.run(def.check_interval);
      snapshot(world, a);
      if (progress) progress(world.step_count(), def.max_steps + def.relax_steps, a);
      if (a.kinetic_energy_J < ke_limit && rel(a.coordination_number, prev.coordination_number) < def.steady_tolerance &&
          rel(a.radius_of_gyration_m, prev.radius_of_gyration_m) < def.steady_tolerance) {
        settled = true;
        break;
      }
      prev = a;
    }
    a.converged = a.converged && settled;
  }
  if (progress) progress(world.step_count(), world.step_count(), a);
  return a;
}

void validate_agglomerate(const Agglomerate& a, double max_overlap_fraction) {
  if (a.positions.empty()) fail("no primaries");
  if (a.positions.size() != a.radii.size())
    fail(std::to_string(a.positions.size()) + " positions but " + std::to_string(a.radii.size()) + " radii");
  for (std::size_t k = 0; k < a.positions.size(); ++k) {
    if (!(a.radii[k] > 0.0) || !std::isfinite(a.radii[k]))
      fail("primary " + std::to_string(k) + " has radius " + std::to_string(a.radii[k]) + " m (must be > 0)");
    if (!a.positions[k].allFinite()) fail("primary " + std::to_string(k) + " has a non-finite position");
  }
  for (const auto& c : contacts_from_positions(a.positions, a.radii, 0.0)) {
    const auto i = static_cast<std::size_t>(c.i);
    const auto j = static_cast<std::size_t>(c.j);
    const double overlap = a.radii[i] + a.radii[j] - (a.positions[i] - a.positions[j]).norm();
    const double limit = max_overlap_fraction * std::min(a.radii[i], a.radii[j]);
    if (overlap > limit) {
      std::ostringstream os;
      os.precision(4);
      os << "primaries " << c.i << " and " << c.j << " overlap by " << overlap << " m, more than the tolerance "
         << limit << " m (" << max_overlap_fraction << " of the smaller radius)";
      fail(os.str());
    }
  }
}

}  // namespace admix::dem

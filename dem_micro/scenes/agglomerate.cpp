// SPDX-License-Identifier: MIT
// Agglomerate builder (agglomerate.hpp): seeded non-overlapping random placement (rejection
// sampling on a cell hash) or a simple-cubic lattice, a weak constant centripetal pull of a
// fraction of the JKR pull-off force F_C = 1.5 pi Gamma R* (less its mean, so that no net force
// acts), and relaxation without the pull.
// The pull phase ends when radius of gyration, packing fraction and coordination number are
// steady, or, with a target, when the primaries are one body and the target is reached (then
// the velocities are quenched); the relaxation without pull ends when, in addition, the kinetic
// energy is a small multiple of the contact work scale F_C delta_C per primary.
#include "dem_micro/scenes/agglomerate.hpp"

#include "dem_micro/scenes/seeded_random.hpp"

#include <algorithm>
#include <iterator>
#include <limits>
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

// Ballistic particle-cluster aggregation (BPCA; Meakin, J. Colloid Interface Sci. 96 (1983) 415;
// the off-lattice form of Shen, Draine and Johnson, Astrophys. J. 689 (2008) 260): each new
// primary comes in on a straight line from a direction uniform on the sphere, with an impact
// parameter uniform over the disc that covers the cluster, and sticks where it first touches
// (at centre distance 2r - bond_overlap). The result is a connected tree (coordination
// 2 (N - 1) / N) whose packing falls with N (about 0.15-0.25 at N = 100-300 by the R_g
// measure): the loose end of the compaction path.
std::vector<V3> place_ballistic(int n, double r, double bond_overlap, std::uint64_t seed) {
  SeededStream rng(seed, kPlacementStream);
  std::vector<V3> out{V3::Zero()};
  out.reserve(static_cast<std::size_t>(n));
  const double contact = 2.0 * r - bond_overlap;
  const std::int64_t max_tries = 1000LL * n + 1000;
  std::int64_t tries = 0;
  V3 sum = V3::Zero();
  while (static_cast<int>(out.size()) < n) {
    if (++tries > max_tries) fail("ballistic aggregation: too many misses");
    const V3 c = sum / static_cast<double>(out.size());
    double reach = 0.0;
    for (const auto& x : out) reach = std::max(reach, (x - c).norm());
    reach += contact;
    const V3 u = rng.unit_vector();  // the direction of travel is -u
    // An orthonormal pair across u, and a point uniform on the disc of radius `reach`.
    const V3 e1 = (std::abs(u.x()) < 0.9 ? V3::UnitX() : V3::UnitY()).cross(u).normalized();
    const V3 e2 = u.cross(e1);
    const double rho = reach * std::sqrt(rng.uniform());
    const double phi = 2.0 * std::numbers::pi * rng.uniform();
    const V3 start = c + rho * (std::cos(phi) * e1 + std::sin(phi) * e2) + (reach + contact) * u;
    // First t > 0 with |start - t u - x| = contact: t = b - sqrt(b^2 - |w|^2 + contact^2), b = w.u,
    // w = start - x.
    double t_hit = std::numeric_limits<double>::infinity();
    for (const auto& x : out) {
      const V3 w = start - x;
      const double b = w.dot(u);
      const double disc = b * b - w.squaredNorm() + contact * contact;
      if (disc < 0.0) continue;
      const double t = b - std::sqrt(disc);
      if (t > 0.0) t_hit = std::min(t_hit, t);
    }
    if (!std::isfinite(t_hit)) continue;  // a miss: draw again
    out.push_back(start - t_hit * u);
    sum += out.back();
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
    if (d.placement != AgglomeratePlacement::Ballistic && !(d.initial_packing_fraction > 0.0 && d.initial_packing_fraction <= 0.3))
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
  const bool targets = d.target_packing_fraction != 0.0 || d.target_coordination != 0.0;
  if (d.target_packing_fraction != 0.0 && !(d.target_packing_fraction >= 0.2 && d.target_packing_fraction <= 0.64))
    fail("target_packing_fraction must be 0 (off) or in [0.2, 0.64] (got " + std::to_string(d.target_packing_fraction) + ")");
  if (d.target_coordination != 0.0 && !(d.target_coordination >= 2.0 && d.target_coordination <= 10.0))
    fail("target_coordination must be 0 (off) or in [2, 10] (got " + std::to_string(d.target_coordination) + ")");
  if (targets) {
    if (d.placement == AgglomeratePlacement::LatticeSphere) fail("structure targets need a random placement");
    if (!(d.pull_fraction > 0.0)) fail("structure targets need the centripetal pull (pull_fraction > 0)");
    if (d.placement != AgglomeratePlacement::Ballistic && d.target_packing_fraction != 0.0 &&
        !(d.initial_packing_fraction < d.target_packing_fraction))
      fail("initial_packing_fraction must be below target_packing_fraction (the pull only compacts)");
  }
  if (!(d.target_tolerance > 0.0 && d.target_tolerance < 1.0)) fail("target_tolerance must be in (0, 1)");
  if (d.pull_interval < 1) fail("pull_interval must be >= 1");
}

// Attached primary-primary contacts of the world (particles 0 .. n-1), i < j.
std::vector<IndexPair> attached_pairs(const World& w, int n) {
  std::vector<IndexPair> out;
  for (const ContactInfo& c : w.contacts(true))
    if (c.i < n && c.j < n) out.push_back({std::min(c.i, c.j), std::max(c.i, c.j)});
  std::sort(out.begin(), out.end(), [](const IndexPair& a, const IndexPair& b) { return a.i != b.i ? a.i < b.i : a.j < b.j; });
  return out;
}

// Relative change between two checks, and which measure it is, for the failure message.
struct Change {
  double r_g = 0.0, phi = 0.0, z = 0.0;
};

std::string structure_text(const Agglomerate& a) {
  std::ostringstream os;
  os.precision(4);
  os << "R_g " << a.radius_of_gyration_m << " m, packing fraction " << a.packing_fraction << ", coordination number "
     << a.coordination_number << ", kinetic energy " << a.kinetic_energy_J << " J";
  return os.str();
}

void snapshot(const World& w, Agglomerate& a) {
  const auto n = static_cast<std::size_t>(a.n_particles);
  a.positions.assign(w.positions().begin(), w.positions().begin() + static_cast<std::ptrdiff_t>(n));
  const V3 c = centroid(a.positions);
  for (auto& x : a.positions) x -= c;
  a.kinetic_energy_J = w.kinetic_energy_translational() + w.kinetic_energy_rotational();
  a.steps = w.step_count();
  a.dt = w.dt();
  a.dt_bound = w.dt_bound();
  a.energy = w.energy_creation();
  a.contacts = attached_pairs(w, a.n_particles);
  measure_structure(a, static_cast<std::int64_t>(a.contacts.size()));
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

namespace {

// JKR zero-load overlap delta_0 = a0^2 / (3 R*), a0^3 = 9 pi Gamma R*^2 / (2 E*), of two primaries
// of one species (0 without adhesion).
double jkr_zero_load_overlap(const Species& s, double r_i, double r_j) {
  if (!(s.work_of_adhesion > 0.0)) return 0.0;
  const double nu = s.material.poisson_ratio;
  const double e_star = s.material.youngs_modulus / (2.0 * (1.0 - nu * nu));
  const double r_star = r_i * r_j / (r_i + r_j);
  const double a0 = std::cbrt(9.0 * std::numbers::pi * s.work_of_adhesion * r_star * r_star / (2.0 * e_star));
  return a0 * a0 / (3.0 * r_star);
}

// delta_C = a0^2 / (2 6^(1/3) R*), the JKR pull-off stretch (displacement-controlled).
double jkr_pull_off_stretch(const Species& s, double r_i, double r_j) {
  return jkr_zero_load_overlap(s, r_i, r_j) * 3.0 / (2.0 * std::cbrt(6.0));
}

}  // namespace

const char* placement_name(AgglomeratePlacement p) {
  switch (p) {
    case AgglomeratePlacement::RandomSphere: return "random_sphere";
    case AgglomeratePlacement::RandomCube: return "random_cube";
    case AgglomeratePlacement::LatticeSphere: return "lattice_sphere";
    case AgglomeratePlacement::Ballistic: return "ballistic";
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
  } else if (def.placement == AgglomeratePlacement::Ballistic) {
    // Bonds at the JKR zero-load overlap (a tiny fraction of r without adhesion, so they touch).
    x0 = place_ballistic(def.n_primaries, r, std::max(jkr_zero_load_overlap(def.primary, r, r), 1e-9 * r), def.seed);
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
  wd.options.stroke_fraction = def.stroke_fraction;
  wd.options.contact_fraction = def.contact_fraction;
  wd.options.energy_check = def.energy_check;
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
  a.initial_radius_of_gyration_m = radius_of_gyration(x0);

  const int n = a.n_particles;
  const double r_star = 0.5 * r;
  const double f_c = 1.5 * std::numbers::pi * def.primary.work_of_adhesion * r_star;
  const JkrScale cs = world.jkr_scale(0, std::min(1, n - 1));
  const double ke_limit = def.ke_tolerance * f_c * std::max(cs.delta_C, 1e-3 * r) * n;
  const bool targets = def.target_packing_fraction > 0.0 || def.target_coordination > 0.0;

  const auto rel = [](double now, double before) { return std::abs(now - before) / std::max(std::abs(before), 1e-300); };
  const auto change = [&](const Agglomerate& now, const Agglomerate& before) {
    return Change{rel(now.radius_of_gyration_m, before.radius_of_gyration_m),
                  rel(now.packing_fraction, before.packing_fraction),
                  rel(now.coordination_number, before.coordination_number)};
  };
  std::string not_steady;  // the failure, for the message
  const auto describe = [&](const char* phase, std::int64_t cap, const Change& c) {
    std::ostringstream os;
    os.precision(3);
    os << phase << " not steady within " << cap << " steps: last relative change per check of R_g " << c.r_g
       << ", packing fraction " << c.phi << ", coordination number " << c.z << " (steady_tolerance "
       << def.steady_tolerance << ")";
    os << ", kinetic energy " << a.kinetic_energy_J << " J (limit " << ke_limit << " J)";
    os << "; at " << structure_text(a);
    return os.str();
  };

  // A sound build never spreads beyond the gas it was placed as (the pull only compacts, the
  // relaxation holds); twice its radius of gyration means it is blowing up, which is reported at
  // once instead of after max_steps.
  const auto check_not_exploded = [&] {
    if (!def.require_steady || n < 2 || !(a.radius_of_gyration_m > 2.0 * a.initial_radius_of_gyration_m)) return;
    std::ostringstream os;
    os.precision(4);
    os << "agglomerate (" << n << " primaries, seed " << def.seed << "): it exploded at step " << world.step_count()
       << " (R_g " << a.radius_of_gyration_m << " m, more than twice the " << a.initial_radius_of_gyration_m
       << " m it was placed with; kinetic energy " << a.kinetic_energy_J
       << " J): lower agglomerate.dt_fraction (0.05 builds Gamma = 1 J/m^2 at E = 100 MPa, r = 2.5 um)";
    throw AgglomerateError(os.str());
  };
  if (def.pull_fraction > 0.0 && n > 1) {
    const double f_pull = def.pull_fraction * f_c;
    Agglomerate prev;
    Change last;
    int steady_count = 0;
    bool reached = false;
    a.converged = false;
    std::int64_t next_check = world.step_count() + def.check_interval;
    while (world.step_count() < def.max_steps) {
      // Radial pulls towards the centroid do not sum to zero; their mean is removed so that the
      // pull does not drive the agglomerate as a whole, and exerts no torque about the centroid
      // (the x_k - c sum to zero). They are re-aimed every pull_interval steps: a constant force
      // held while a loose primary or fragment falls through the centre keeps accelerating it
      // past it, which pumps energy in (held for 2000 steps, this blew ballistic aggregates up).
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
      world.run(std::min(def.pull_interval, def.max_steps - world.step_count()));
      if (targets) {
        snapshot(world, a);
        check_not_exploded();
        if (progress) progress(world.step_count(), def.max_steps, a);
        // Stop at the first check where a set target is reached by one connected body.
        const bool hit = (def.target_packing_fraction > 0.0 && a.packing_fraction >= def.target_packing_fraction) ||
                         (def.target_coordination > 0.0 && a.coordination_number >= def.target_coordination);
        if (hit && fragment_statistics(n, a.contacts).n_fragments == 1) {
          reached = true;
          a.converged = true;
          break;
        }
        continue;
      }
      if (world.step_count() < next_check && world.step_count() < def.max_steps) continue;
      next_check = world.step_count() + def.check_interval;
      snapshot(world, a);
      check_not_exploded();
      if (progress) progress(world.step_count(), def.max_steps, a);
      // Under the pull the structure decides: the kinetic energy is judged once it is removed.
      if (prev.n_particles > 0) {
        last = change(a, prev);
        const bool steady = last.r_g < def.steady_tolerance && last.phi < def.steady_tolerance && last.z < def.steady_tolerance;
        steady_count = steady ? steady_count + 1 : 0;
        if (steady_count >= 2) {
          a.converged = true;
          break;
        }
      }
      prev = a;
    }
    for (int k = 0; k < n; ++k) world.set_external_force(k, V3::Zero());
    if (reached) {
      // Quench: the primaries still falling inwards would go on compacting the body.
      for (int k = 0; k < n; ++k) {
        world.set_velocity(k, V3::Zero());
        world.set_omega(k, V3::Zero());
      }
    } else {
      remove_rigid_motion(world, n);
    }
    if (!a.converged) {
      if (targets) {
        std::ostringstream os;
        os << "the compaction reached no structure target as one connected body within max_steps = " << def.max_steps
           << " steps (at " << structure_text(a) << ", " << fragment_statistics(n, a.contacts).n_fragments
           << " fragments)";
        not_steady = os.str();
      } else {
        // The pull is a means of compaction, not the agglomerate: capped, the agglomerate is
        // less compacted, which is reported; whether it is at rest is the relaxation's to say.
        a.compaction_capped = true;
        a.converged = true;
      }
    }
  }
  // Relaxation without the pull: the set number of steps, then (settle) on until the kinetic
  // energy has dissipated and the structure no longer changes.
  const std::int64_t relax_start = world.step_count();
  world.run(def.relax_steps);
  snapshot(world, a);
  if (def.settle && n > 1) {
    bool settled = false;
    Agglomerate prev = a;
    Change last;
    const std::int64_t relax_cap = relax_start + def.relax_steps + def.max_steps;
    while (world.step_count() < relax_cap) {
      world.run(def.check_interval);
      snapshot(world, a);
      check_not_exploded();
      if (progress) progress(world.step_count(), relax_cap, a);
      last = change(a, prev);
      if (a.kinetic_energy_J < ke_limit && last.z < def.steady_tolerance && last.r_g < def.steady_tolerance) {
        settled = true;
        break;
      }
      prev = a;
    }
    if (!settled && not_steady.empty()) not_steady = describe("the relaxation", def.relax_steps + def.max_steps, last);
    a.converged = a.converged && settled;
  }
  if (progress) progress(world.step_count(), world.step_count(), a);

  if (def.require_steady) {
    const std::string where = "agglomerate (" + std::to_string(n) + " primaries, seed " + std::to_string(def.seed) + "): ";
    const FragmentStats frag = fragment_statistics(n, a.contacts);
    // Exploded: in pieces and spread beyond the gas it was placed as.
    const bool exploded = n > 1 && frag.n_fragments > 1 && a.radius_of_gyration_m > a.initial_radius_of_gyration_m;
    const std::string hint = exploded ? "; it exploded (in " + std::to_string(frag.n_fragments) +
                                            " fragments, R_g above the placed gas's): lower agglomerate.dt_fraction "
                                            "(0.05 builds Gamma = 1 J/m^2 at E = 100 MPa, r = 2.5 um)"
                                      : "; raise agglomerate.max_steps, or check dt and restitution";
    if (!a.converged) throw AgglomerateError(where + not_steady + hint);
    if (n > 1 && frag.n_fragments > 1) {
      std::ostringstream os;
      os << where << "the result is not one body but " << frag.n_fragments << " fragments (largest "
         << frag.sizes.front() << " primaries); R_g " << a.radius_of_gyration_m << " m against "
         << a.initial_radius_of_gyration_m << " m placed" << hint;
      throw AgglomerateError(os.str());
    }
    const auto missed = [&](double target, double got, const char* what) {
      if (target > 0.0 && std::abs(got - target) > def.target_tolerance * target) {
        std::ostringstream os;
        os.precision(4);
        os << where << what << " " << got << " reached, target " << target << " within " << 100.0 * def.target_tolerance
           << " % (at " << structure_text(a)
           << "); a more dilute start (lower initial_packing_fraction) joins up looser, a stronger pull denser";
        throw AgglomerateError(os.str());
      }
    };
    missed(def.target_packing_fraction, a.packing_fraction, "packing fraction");
    missed(def.target_coordination, a.coordination_number, "coordination number");
  }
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
    const double limit = std::max(max_overlap_fraction * std::min(a.radii[i], a.radii[j]),
                                  2.0 * jkr_zero_load_overlap(a.primary, a.radii[i], a.radii[j]));
    if (overlap > limit) {
      std::ostringstream os;
      os.precision(4);
      os << "primaries " << c.i << " and " << c.j << " overlap by " << overlap << " m, more than the tolerance "
         << limit << " m (the larger of " << max_overlap_fraction
         << " of the smaller radius and twice the JKR zero-load overlap)";
      fail(os.str());
    }
  }
  const int n = static_cast<int>(a.positions.size());
  for (const IndexPair& c : a.contacts)
    if (c.i < 0 || c.j < 0 || c.i >= n || c.j >= n || c.i == c.j)
      fail("a stored contact (" + std::to_string(c.i) + ", " + std::to_string(c.j) + ") names no pair of its " +
           std::to_string(n) + " primaries");
  if (!a.converged)
    fail("it was not steady when built (max_steps reached); rebuild it with a larger agglomerate.max_steps");
  if (n > 1) {
    // Without stored contacts (an old file), pairs within the pull-off stretch of touching.
    const std::vector<IndexPair> edges =
        a.contacts.empty() ? contacts_from_positions(a.positions, a.radii,
                                                     jkr_pull_off_stretch(a.primary, a.radii[0], a.radii[0]))
                           : a.contacts;
    const FragmentStats frag = fragment_statistics(n, edges);
    if (frag.n_fragments > 1) {
      std::ostringstream os;
      os.precision(4);
      os << "it is not one body but " << frag.n_fragments << " fragments (largest " << frag.sizes.front() << " of " << n
         << " primaries, radius of gyration " << radius_of_gyration(a.positions)
         << " m): an exploded or unfinished build never feeds an impact";
      fail(os.str());
    }
  }
}

void attach_contacts(World& world, const Agglomerate& a) {
  const int n = static_cast<int>(a.positions.size());
  if (a.contacts.empty()) return;
  world.evaluate_forces();  // overlapping pairs attach here
  for (const IndexPair& c : a.contacts) {
    const V3 xi = world.position(c.i), xj = world.position(c.j);
    const V3 d = xj - xi;
    const double len = d.norm();
    const double gap = len - world.radius(c.i) - world.radius(c.j);
    if (!(gap > 0.0)) continue;
    // Close the gap with a margin of 1e-6 of it (so that rounding cannot leave it open).
    const V3 step = (0.5 * gap * (1.0 + 1e-6) / len) * d;
    world.set_position(c.i, xi + step);
    world.set_position(c.j, xj - step);
    world.evaluate_forces();
    world.set_position(c.i, xi);
    world.set_position(c.j, xj);
  }
  world.evaluate_forces();
  const std::vector<IndexPair> now = attached_pairs(world, n);
  std::vector<IndexPair> stored = a.contacts;
  for (auto& c : stored)
    if (c.i > c.j) std::swap(c.i, c.j);
  const auto less = [](const IndexPair& x, const IndexPair& y) { return x.i != y.i ? x.i < y.i : x.j < y.j; };
  std::sort(stored.begin(), stored.end(), less);
  if (now.size() != stored.size() ||
      !std::equal(now.begin(), now.end(), stored.begin(), [](const IndexPair& x, const IndexPair& y) { return x.i == y.i && x.j == y.j; })) {
    std::vector<IndexPair> extra, lost;
    std::set_difference(now.begin(), now.end(), stored.begin(), stored.end(), std::back_inserter(extra), less);
    std::set_difference(stored.begin(), stored.end(), now.begin(), now.end(), std::back_inserter(lost), less);
    std::ostringstream os;
    os << "agglomerate: re-attaching its " << stored.size() << " stored contacts gave " << now.size() << " ("
       << extra.size() << " extra, " << lost.size() << " lost";
    if (!extra.empty()) os << "; first extra " << extra.front().i << "-" << extra.front().j;
    if (!lost.empty()) os << "; first lost " << lost.front().i << "-" << lost.front().j;
    os << ")";
    throw AgglomerateError(os.str());
  }
}

}  // namespace admix::dem

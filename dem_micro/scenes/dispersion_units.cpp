// SPDX-License-Identifier: MIT
// The dispersion test on the units of a mixed blend (dispersion_units.hpp): the blend's contact
// graph by the JKR pull-off stretch, the units cut out of it, each rebuilt alone with its contacts
// re-attached, shot at the wall at every speed (dispersion_impact.cpp), and the FPF over units
// with its bootstrap interval.
#include "dem_micro/scenes/dispersion_units.hpp"

#include "dem_micro/scenes/dispersion_impact.hpp"
#include "dem_micro/scenes/seeded_random.hpp"

#include <algorithm>
#include <array>
#include <iterator>
#include <limits>
#include <cmath>
#include <map>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace admix::dem {

namespace {

using V3 = Eigen::Vector3d;

constexpr std::uint64_t kOrientStream = 0x756e6974ULL;  // "unit"
constexpr std::uint64_t kDrawStream = 0x64726177ULL;    // "draw"
constexpr std::uint64_t kBootStream = 0x626f6f74ULL;    // "boot"

constexpr int kCarrier = 0, kDrug = 1, kFines = 2;

std::size_t uz(int k) { return static_cast<std::size_t>(k); }

[[noreturn]] void fail(const std::string& what) { throw std::invalid_argument("dispersion units: " + what); }

const Species& species_of_role(const BlendMaterials& m, int role) {
  return role == kCarrier ? m.carrier : role == kDrug ? m.drug : m.fines;
}

// Gamma of a species pair as the mixer sets it: the explicit pair value, else sqrt(Gamma_i Gamma_j).
double pair_gamma(const BlendMaterials& m, int a, int b) {
  if (a > b) std::swap(a, b);
  const double ga = species_of_role(m, a).work_of_adhesion, gb = species_of_role(m, b).work_of_adhesion;
  std::optional<double> given;
  if (a == kCarrier && b == kDrug) given = m.gamma_drug_carrier;
  if (a == kCarrier && b == kFines) given = m.gamma_fines_carrier;
  if (a == kDrug && b == kFines) given = m.gamma_fines_drug;
  return given ? *given : std::sqrt(ga * gb);
}

// Carrier particle ranges: first particle id and count per carrier (sub-spheres are contiguous).
struct CarrierParticles {
  std::vector<int> first, count;
};

CarrierParticles check_snapshot(const BlendSnapshot& b) {
  const std::size_t n = b.position.size();
  if (b.radius.size() != n || b.role.size() != n || b.carrier_of.size() != n)
    fail("positions, radii, roles and carrier indices differ in number (" + std::to_string(n) + ", " +
         std::to_string(b.radius.size()) + ", " + std::to_string(b.role.size()) + ", " +
         std::to_string(b.carrier_of.size()) + ")");
  if (b.n_carriers < 1) fail("the blend has no carrier");
  CarrierParticles cp;
  cp.first.assign(uz(b.n_carriers), -1);
  cp.count.assign(uz(b.n_carriers), 0);
  for (std::size_t p = 0; p < n; ++p) {
    const int role = b.role[p];
    if (role == 3) fail("particle " + std::to_string(p) + " is an agglomerate stand-in: a carrier-only mixer run has no drug to disperse");
    if (role < 0 || role > 2) fail("particle " + std::to_string(p) + " has an unknown role " + std::to_string(role));
    if (!(b.radius[p] > 0.0) || !b.position[p].allFinite())
      fail("particle " + std::to_string(p) + " has a radius <= 0 or a non-finite position");
    if (role != kCarrier) {
      const double r_species = species_of_role(b.materials, role).radius;
      if (std::abs(b.radius[p] - r_species) > 1e-9 * r_species)
        fail("particle " + std::to_string(p) + " (" + (role == kDrug ? "drug" : "fines") + ") has radius " +
             std::to_string(b.radius[p]) + " m, its species " + std::to_string(r_species) + " m");
      continue;
    }
    const int c = b.carrier_of[p];
    if (c < 0 || c >= b.n_carriers) fail("carrier particle " + std::to_string(p) + " names carrier " + std::to_string(c));
    if (cp.first[uz(c)] < 0) cp.first[uz(c)] = static_cast<int>(p);
    if (cp.first[uz(c)] + cp.count[uz(c)] != static_cast<int>(p))
      fail("the particles of carrier " + std::to_string(c) + " are not contiguous");
    ++cp.count[uz(c)];
  }
  for (int c = 0; c < b.n_carriers; ++c)
    if (cp.count[uz(c)] == 0) fail("carrier " + std::to_string(c) + " has no particle");
  if (!b.bodies.empty()) {
    const auto nc = uz(b.n_carriers);
    if (b.body_shape.size() != nc || b.body_position.size() != nc || b.body_orientation.size() != nc)
      fail("multisphere carriers need a template and a pose per carrier");
    for (int c = 0; c < b.n_carriers; ++c) {
      const int t = b.body_shape[uz(c)];
      if (t < 0 || uz(t) >= b.bodies.size()) fail("carrier " + std::to_string(c) + " names template " + std::to_string(t));
      if (b.bodies[uz(t)].radii.size() != uz(cp.count[uz(c)]))
        fail("carrier " + std::to_string(c) + " has " + std::to_string(cp.count[uz(c)]) + " sub-spheres, its template '" +
             b.bodies[uz(t)].name + "' " + std::to_string(b.bodies[uz(t)].radii.size()));
    }
  } else {
    for (int c = 0; c < b.n_carriers; ++c)
      if (cp.count[uz(c)] != 1) fail("sphere carrier " + std::to_string(c) + " has " + std::to_string(cp.count[uz(c)]) + " particles");
  }
  return cp;
}

// The site Gamma of a carrier particle (0: none; the species' own).
double site_gamma(const BlendSnapshot& b, const CarrierParticles& cp, int p) {
  if (b.bodies.empty()) return 0.0;
  const int c = b.carrier_of[uz(p)];
  const CarrierBody& t = b.bodies[uz(b.body_shape[uz(c)])];
  return t.site_work_of_adhesion.empty() ? 0.0 : t.site_work_of_adhesion[uz(p - cp.first[uz(c)])];
}

// delta_C of the pair (i, j) of the blend: its species' materials, Gamma (times sqrt(Gamma_k /
// Gamma_cc) on a body site k, the engine's BodyDef rule) and R* = r_i r_j / (r_i + r_j).
double pair_delta_c(const BlendSnapshot& b, const CarrierParticles& cp, int i, int j) {
  const int ri = b.role[uz(i)], rj = b.role[uz(j)];
  double gamma = pair_gamma(b.materials, ri, rj);
  for (int p : {i, j}) {
    const double site = b.role[uz(p)] == kCarrier ? site_gamma(b, cp, p) : 0.0;
    if (site > 0.0) gamma *= std::sqrt(site / b.materials.carrier.work_of_adhesion);
  }
  if (!(gamma > 0.0)) return 0.0;
  const PairMaterial pm = make_pair_material(species_of_role(b.materials, ri).material,
                                             species_of_role(b.materials, rj).material, gamma);
  const double r_star = b.radius[uz(i)] * b.radius[uz(j)] / (b.radius[uz(i)] + b.radius[uz(j)]);
  return make_jkr_scale(pm, r_star).delta_C;
}

// An upper bound of delta_C over the blend's pairs (the candidate gap of the neighbour search):
// delta_C = a0^2 / (2 6^(1/3) R*) grows with Gamma and R* (as Gamma^(2/3) R*^(1/3) / E*^(2/3)),
// so each pair of roles is bounded by its largest radii and its largest site factor.
double largest_delta_c(const BlendSnapshot& b) {
  std::array<double, 3> r_max{0.0, 0.0, 0.0};
  for (std::size_t p = 0; p < b.radius.size(); ++p) r_max[uz(b.role[p])] = std::max(r_max[uz(b.role[p])], b.radius[p]);
  double site_max = 1.0;
  for (const CarrierBody& t : b.bodies)
    for (double s : t.site_work_of_adhesion) site_max = std::max(site_max, std::sqrt(s / b.materials.carrier.work_of_adhesion));
  double bound = 0.0;
  for (int x = 0; x < 3; ++x)
    for (int y = std::max(x, 1); y < 3; ++y) {  // carrier-carrier pairs are not searched
      if (!(r_max[uz(x)] > 0.0) || !(r_max[uz(y)] > 0.0)) continue;
      const double gamma = pair_gamma(b.materials, x, y) * (x == kCarrier ? site_max : 1.0);
      if (!(gamma > 0.0)) continue;
      const PairMaterial pm = make_pair_material(species_of_role(b.materials, x).material,
                                                 species_of_role(b.materials, y).material, gamma);
      const double r_star = r_max[uz(x)] * r_max[uz(y)] / (r_max[uz(x)] + r_max[uz(y)]);
      bound = std::max(bound, make_jkr_scale(pm, r_star).delta_C);
    }
  return bound * (1.0 + 1e-9);
}

}  // namespace

std::vector<IndexPair> blend_contacts(const BlendSnapshot& blend) {
  const CarrierParticles cp = check_snapshot(blend);
  std::vector<IndexPair> out;
  for (const IndexPair& c : contacts_from_positions(blend.position, blend.radius, largest_delta_c(blend))) {
    const int ri = blend.role[uz(c.i)], rj = blend.role[uz(c.j)];
    if (ri == kCarrier && rj == kCarrier) continue;
    const double gap = (blend.position[uz(c.j)] - blend.position[uz(c.i)]).norm() - blend.radius[uz(c.i)] -
                       blend.radius[uz(c.j)];
    if (gap < pair_delta_c(blend, cp, c.i, c.j)) out.push_back(c);
  }
  return out;
}

UnitExtraction extract_units(const BlendSnapshot& blend) {
  const CarrierParticles cp = check_snapshot(blend);
  const std::vector<IndexPair> contacts = blend_contacts(blend);
  const int n = static_cast<int>(blend.position.size());
  UnitExtraction ex;
  ex.contacts = static_cast<std::int64_t>(contacts.size());
  // Components of the drug-fines graph (carriers are not nodes of it).
  DisjointSets sets(n);
  for (const IndexPair& c : contacts)
    if (blend.role[uz(c.i)] != kCarrier && blend.role[uz(c.j)] != kCarrier) sets.unite(c.i, c.j);
  // Contacts of each component with each carrier.
  std::map<int, std::map<int, int>> touches;
  for (const IndexPair& c : contacts) {
    const bool i_carrier = blend.role[uz(c.i)] == kCarrier;
    if (i_carrier == (blend.role[uz(c.j)] == kCarrier)) continue;
    const int loose = i_carrier ? c.j : c.i, carrier = blend.carrier_of[uz(i_carrier ? c.i : c.j)];
    ++touches[sets.find(loose)][carrier];
  }
  std::map<int, int> owner;  // component root -> carrier
  for (const auto& [root, by_carrier] : touches) {
    int best = -1, most = 0;
    for (const auto& [carrier, count] : by_carrier)
      if (count > most) {  // ascending carrier order: a tie keeps the lower index
        best = carrier;
        most = count;
      }
    owner[root] = best;
    if (by_carrier.size() > 1) ++ex.bridges;
  }
  ex.units.resize(uz(blend.n_carriers));
  for (int c = 0; c < blend.n_carriers; ++c) {
    MixUnit& u = ex.units[uz(c)];
    u.carrier = c;
    if (blend.bodies.empty()) {
      u.carrier_radius = blend.radius[uz(cp.first[uz(c)])];
    } else {
      u.body = blend.body_shape[uz(c)];
      u.orientation = blend.body_orientation[uz(c)];
    }
  }
  auto centre = [&](int c) {
    return blend.bodies.empty() ? blend.position[uz(cp.first[uz(c)])] : blend.body_position[uz(c)];
  };
  // Members in id order, drug first: unit_id[p] is the id of blend particle p in its unit.
  std::vector<int> unit_of(uz(n), -1), unit_id(uz(n), -1);
  for (int pass : {kDrug, kFines})
    for (int p = 0; p < n; ++p) {
      if (blend.role[uz(p)] != pass) continue;
      (pass == kDrug ? ex.n_drug : ex.n_fines) += 1;
      const auto it = owner.find(sets.find(p));
      if (it == owner.end()) {
        (pass == kDrug ? ex.free_drug : ex.free_fines) += 1;
        continue;
      }
      MixUnit& u = ex.units[uz(it->second)];
      unit_of[uz(p)] = it->second;
      std::vector<V3>& list = pass == kDrug ? u.drug : u.fines;
      list.push_back(blend.position[uz(p)] - centre(it->second));
      u.source.push_back(p);
    }
  for (MixUnit& u : ex.units)
    for (std::size_t k = 0; k < u.source.size(); ++k) unit_id[uz(u.source[k])] = static_cast<int>(k);
  for (const IndexPair& c : contacts) {
    const bool i_carrier = blend.role[uz(c.i)] == kCarrier, j_carrier = blend.role[uz(c.j)] == kCarrier;
    if (!i_carrier && !j_carrier) {
      if (unit_of[uz(c.i)] < 0) continue;  // a free cluster
      MixUnit& u = ex.units[uz(unit_of[uz(c.i)])];
      const int a = unit_id[uz(c.i)], b = unit_id[uz(c.j)];
      u.contacts.push_back({std::min(a, b), std::max(a, b)});
      continue;
    }
    const int loose = i_carrier ? c.j : c.i, part = i_carrier ? c.i : c.j;
    const int carrier = blend.carrier_of[uz(part)];
    MixUnit& u = ex.units[uz(unit_of[uz(loose)])];
    if (unit_of[uz(loose)] != carrier) {
      ++u.cut_contacts;
      continue;
    }
    const int n_loose = static_cast<int>(u.source.size());
    u.contacts.push_back({unit_id[uz(loose)], n_loose + (part - cp.first[uz(carrier)])});
  }
  for (MixUnit& u : ex.units) {
    std::sort(u.contacts.begin(), u.contacts.end(),
              [](const IndexPair& a, const IndexPair& b) { return a.i != b.i ? a.i < b.i : a.j < b.j; });
    const int n_loose = static_cast<int>(u.source.size());
    std::vector<char> direct(u.drug.size(), 0);
    for (const IndexPair& c : u.contacts)
      if (c.j >= n_loose && c.i < static_cast<int>(u.drug.size())) direct[uz(c.i)] = 1;
    u.direct_drug = static_cast<int>(std::count(direct.begin(), direct.end(), char{1}));
  }
  return ex;
}

void validate_unit_dispersion(const UnitDispersionDef& def, const BlendMaterials& m) {
  const DispersionDef& d = def.impact;
  if (d.speeds.empty()) fail("at least one impact speed is needed");
  for (double v : d.speeds)
    if (!(v > 0.0) || !std::isfinite(v)) fail("impact speeds must be positive (got " + std::to_string(v) + " m/s)");
  if (def.n_units < 0) fail("n_units must be >= 0 (0: every unit with drug)");
  if (def.bootstrap_samples < 1) fail("bootstrap_samples must be >= 1");
  if (!(def.confidence > 0.0 && def.confidence < 1.0)) fail("confidence must be in (0, 1)");
  validate_species(m.carrier);
  validate_species(m.drug);
  validate_species(m.fines);
  validate_material_named(d.wall_material, d.wall_work_of_adhesion, "wall");
  if (!(d.wall_gap >= 0.0)) fail("wall_gap must be >= 0");
  if (!(d.crush_fraction > 0.0 && d.crush_fraction < 0.5))
    fail("crush_fraction must be in (0, 0.5) (below the engine's runaway-overlap limit)");
  if (d.impact_check_interval < 1 || d.stable_checks < 1 || d.impact_max_steps < 1)
    fail("impact_check_interval, stable_checks and impact_max_steps must be >= 1");
  if (d.threads < 0) fail("threads must be >= 0");
}

std::vector<int> draw_units(const std::vector<MixUnit>& units, int n_units, std::uint64_t seed) {
  std::vector<int> eligible;
  for (std::size_t k = 0; k < units.size(); ++k)
    if (!units[k].drug.empty()) eligible.push_back(static_cast<int>(k));
  if (n_units == 0) return eligible;
  if (n_units > static_cast<int>(eligible.size()))
    fail("n_units = " + std::to_string(n_units) + " but only " + std::to_string(eligible.size()) + " of the " +
         std::to_string(units.size()) + " carriers carry drug");
  // Partial Fisher-Yates shuffle.
  SeededStream rng(seed, kDrawStream);
  const int m = static_cast<int>(eligible.size());
  for (int k = 0; k < n_units; ++k) {
    const int pick = k + std::min(m - k - 1, static_cast<int>(rng.uniform() * (m - k)));
    std::swap(eligible[uz(k)], eligible[uz(pick)]);
  }
  eligible.resize(uz(n_units));
  std::sort(eligible.begin(), eligible.end());
  return eligible;
}

namespace {

// A unit alone in its world, at rest, with its contacts attached, ready to be fired.
struct BuiltUnit {
  std::optional<World> world;
  detail::ImpactSetup setup;
  UnitOutcome outcome;
};

// Closes each stretched wanted pair for one force evaluation (the loose particle of a carrier
// contact moves the whole gap, two loose particles half each), which sets its attached flag, and
// moves it back; then checks that the attached set is the wanted one.
void reattach(World& w, const std::vector<IndexPair>& wanted, int n_loose, int carrier_index) {
  const auto less = [](const IndexPair& a, const IndexPair& b) { return a.i != b.i ? a.i < b.i : a.j < b.j; };
  auto attached_now = [&] {
    std::vector<IndexPair> now;
    for (const ContactInfo& c : w.contacts(true))
      if (c.i < n_loose || c.j < n_loose) now.push_back({std::min(c.i, c.j), std::max(c.i, c.j)});
    std::sort(now.begin(), now.end(), less);
    return now;
  };
  w.evaluate_forces();  // overlapping pairs attach here
  const std::vector<IndexPair> first = attached_now();
  for (const IndexPair& c : wanted) {
    if (std::binary_search(first.begin(), first.end(), c, less)) continue;
    const V3 xi = w.position(c.i), xj = w.position(c.j);
    const V3 d = xj - xi;
    const double len = d.norm();
    const double gap = std::max(0.0, len - w.radius(c.i) - w.radius(c.j));
    // Closed with a margin of 1e-6 of the gap and 1e-9 of the radii (a pair that touches to the
    // last bit is not attached: the law needs an overlap).
    const V3 close = ((gap * (1.0 + 1e-6) + 1e-9 * (w.radius(c.i) + w.radius(c.j))) / len) * d;
    if (c.j < n_loose) {
      w.set_position(c.i, xi + 0.5 * close);
      w.set_position(c.j, xj - 0.5 * close);
    } else {
      w.set_position(c.i, xi + close);
    }
    w.evaluate_forces();
    w.set_position(c.i, xi);
    if (c.j < n_loose) w.set_position(c.j, xj);
  }
  w.evaluate_forces();
  const std::vector<IndexPair> now = attached_now();
  const bool same = now.size() == wanted.size() &&
                    std::equal(now.begin(), now.end(), wanted.begin(),
                               [](const IndexPair& a, const IndexPair& b) { return a.i == b.i && a.j == b.j; });
  if (!same) {
    std::ostringstream os;
    os << "re-attaching the " << wanted.size() << " contacts of the unit of carrier " << carrier_index << " gave "
       << now.size() << " attached";
    std::vector<IndexPair> lost;
    std::set_difference(wanted.begin(), wanted.end(), now.begin(), now.end(), std::back_inserter(lost), less);
    if (!lost.empty()) {
      const IndexPair& c = lost.front();
      os << "; first lost " << c.i << "-" << c.j << " at a gap of "
         << (w.position(c.j) - w.position(c.i)).norm() - w.radius(c.i) - w.radius(c.j) << " m, delta_C "
         << w.jkr_scale(c.i, c.j).delta_C << " m";
    }
    throw std::runtime_error(os.str());
  }
}

// fines_species: the blend has fines, so every unit's world has their species (and the same dt).
BuiltUnit build_unit(const UnitDispersionDef& def, const BlendSnapshot& blend, const MixUnit& u, bool fines_species) {
  const DispersionDef& d = def.impact;
  const BlendMaterials& m = blend.materials;
  const bool body = u.body >= 0;
  const int n_drug = static_cast<int>(u.drug.size()), n_fines = static_cast<int>(u.fines.size());
  const int n_loose = n_drug + n_fines;
  Eigen::Quaterniond rot = Eigen::Quaterniond::Identity();
  if (def.random_orientation) {
    SeededStream rng(impact_seed(d.seed, static_cast<std::uint64_t>(u.carrier)), kOrientStream);
    rot = rng.rotation();
  }
  auto place = [&](const V3& x) { return def.random_orientation ? V3(rot * x) : x; };

  // Species: drug, fines (where the blend has them), the carrier (a body's radius only sizes the
  // time step and the grid: its bounding radius).
  WorldDef wd;
  wd.species.push_back(m.drug);
  const int sp_fines = fines_species ? 1 : -1;
  if (fines_species) wd.species.push_back(m.fines);
  const int sp_carrier = static_cast<int>(wd.species.size());
  Species carrier = m.carrier;
  double r_b = u.carrier_radius;
  if (body) {
    r_b = bounding_radius(blend.bodies[uz(u.body)]);
    carrier.radius = r_b;
  } else {
    carrier.radius = u.carrier_radius;
  }
  wd.species.push_back(carrier);
  auto override_gamma = [&](int a, int b, const std::optional<double>& g) {
    if (g) wd.pairs.push_back(PairOverride{.species_a = a, .species_b = b, .work_of_adhesion = *g});
  };
  override_gamma(0, sp_carrier, m.gamma_drug_carrier);
  if (fines_species) {
    override_gamma(sp_fines, sp_carrier, m.gamma_fines_carrier);
    override_gamma(0, sp_fines, m.gamma_fines_drug);
  }
  // The wall lies wall_gap below the lowest point of the unit.
  double low = body ? 0.0 : -u.carrier_radius, reach = r_b;
  if (body) {
    const CarrierBody& t = blend.bodies[uz(u.body)];
    const Eigen::Quaterniond q = rot * u.orientation;
    for (std::size_t s = 0; s < t.radii.size(); ++s) low = std::min(low, (q * t.offsets[s]).z() - t.radii[s]);
  }
  for (int k = 0; k < n_loose; ++k) {
    const V3 x = place(k < n_drug ? u.drug[uz(k)] : u.fines[uz(k - n_drug)]);
    const double r = k < n_drug ? m.drug.radius : m.fines.radius;
    low = std::min(low, x.z() - r);
    reach = std::max(reach, x.norm() + r);
  }
  const double wall_z = low - d.wall_gap;
  detail::add_target_wall(wd, d, wall_z, reach);

  BuiltUnit b;
  b.world.emplace(std::move(wd));
  World& w = *b.world;
  for (int k = 0; k < n_loose; ++k)
    w.add_sphere(SphereDef{.species = k < n_drug ? 0 : sp_fines,
                           .position = place(k < n_drug ? u.drug[uz(k)] : u.fines[uz(k - n_drug)])});
  std::vector<double> carrier_radii;
  if (body) {
    const CarrierBody& t = blend.bodies[uz(u.body)];
    BodyDef bd = body_def(t, sp_carrier, true);
    bd.orientation = rot * u.orientation;
    w.add_body(bd);
    carrier_radii = t.radii;
  } else {
    w.add_sphere(SphereDef{.species = sp_carrier, .position = V3::Zero(), .frozen = true});
  }
  reattach(w, u.contacts, n_loose, u.carrier);

  double r_loose_min = m.drug.radius;
  if (n_fines > 0) r_loose_min = std::min(r_loose_min, m.fines.radius);
  b.setup = detail::ImpactSetup{.n_loose = n_loose, .body = body, .carrier = n_loose, .wall_z = wall_z,
                                .r_star_min = detail::smallest_loose_r_star(r_loose_min, carrier_radii)};
  UnitOutcome& o = b.outcome;
  o.carrier = u.carrier;
  o.n_drug = n_drug;
  o.n_fines = n_fines;
  o.direct_drug = u.direct_drug;
  o.n_contacts = static_cast<int>(u.contacts.size());
  o.cut_contacts = u.cut_contacts;
  o.rotation = rot;
  o.wall_z_m = wall_z;
  o.carrier_mass_kg = body ? blend.bodies[uz(u.body)].mass : w.mass(n_loose);
  for (int k = 0; k < n_loose; ++k) (k < n_drug ? o.drug_mass_kg : o.fines_mass_kg) += w.mass(k);
  o.adhesion_energy_J = adhesion_energy(w, w.contacts(true), n_loose).total_J;
  for (std::size_t p = 0; p < w.n_particles(); ++p) {
    const int id = static_cast<int>(p);
    o.radius.push_back(w.radius(id));
    o.role.push_back(id < n_drug ? kDrug : id < n_loose ? kFines : kCarrier);
  }
  return b;
}

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

}  // namespace

FpfSummary summarise_fpf(const std::vector<UnitOutcome>& units, std::size_t n_speeds, int bootstrap_samples,
                         double confidence, std::uint64_t seed) {
  FpfSummary s;
  const std::size_t n = units.size();
  // Detached drug and fines mass of unit k at speed v (all drug of one species: count x mass).
  auto detached = [&](const UnitOutcome& u, std::size_t v, bool fines) {
    const UnitRun& r = u.runs[v];
    return fines ? (u.n_fines > 0 ? u.fines_mass_kg * (static_cast<double>(r.fines_detached) / u.n_fines) : 0.0)
                 : u.drug_mass_kg * (static_cast<double>(r.drug_detached) / u.n_drug);
  };
  auto pooled = [&](const std::vector<std::size_t>& pick, std::size_t v, bool fines) {
    double num = 0.0, den = 0.0;
    for (std::size_t k : pick) {
      num += detached(units[k], v, fines);
      den += fines ? units[k].fines_mass_kg : units[k].drug_mass_kg;
    }
    return den > 0.0 ? num / den : 0.0;
  };
  std::vector<std::size_t> all(n);
  for (std::size_t k = 0; k < n; ++k) all[k] = k;
  // The same resampled sets of units for every speed, so the intervals of two speeds are paired.
  std::vector<std::vector<std::size_t>> draws(uz(bootstrap_samples), std::vector<std::size_t>(n));
  SeededStream rng(seed, kBootStream);
  for (auto& pick : draws)
    for (auto& k : pick) k = std::min(n - 1, static_cast<std::size_t>(rng.uniform() * static_cast<double>(n)));
  for (std::size_t v = 0; v < n_speeds; ++v) {
    s.fpf.push_back(n > 0 ? pooled(all, v, false) : 0.0);
    s.fines_detached.push_back(n > 0 ? pooled(all, v, true) : 0.0);
    double mean = 0.0;
    for (const UnitOutcome& u : units) mean += u.runs[v].fpf;
    s.fpf_unit_mean.push_back(n > 0 ? mean / static_cast<double>(n) : 0.0);
    if (n == 0) {
      s.fpf_low.push_back(0.0);
      s.fpf_high.push_back(0.0);
      continue;
    }
    std::vector<double> boot;
    boot.reserve(draws.size());
    for (const auto& pick : draws) boot.push_back(pooled(pick, v, false));
    s.fpf_low.push_back(quantile(boot, 0.5 * (1.0 - confidence)));
    s.fpf_high.push_back(quantile(boot, 0.5 * (1.0 + confidence)));
  }
  return s;
}

UnitDispersionResult run_unit_dispersion(const UnitDispersionDef& def, const BlendSnapshot& blend,
                                         const UnitExtraction& units, const UnitDispersionProgress& progress) {
  validate_unit_dispersion(def, blend.materials);
  const DispersionDef& d = def.impact;
  const std::vector<int> drawn = draw_units(units.units, def.n_units, d.seed);
  UnitDispersionResult res;
  for (const MixUnit& u : units.units) res.eligible_units += u.drug.empty() ? 0 : 1;
  const bool fines = std::count(blend.role.begin(), blend.role.end(), kFines) > 0;
  std::vector<BuiltUnit> built(drawn.size());
  detail::for_each_task(
      drawn.size(), d.threads, [&](std::size_t k) { built[k] = build_unit(def, blend, units.units[uz(drawn[k])], fines); },
      [&](std::size_t k) { return "dispersion: unit of carrier " + std::to_string(drawn[k]); });
  const std::size_t ns = d.speeds.size();
  for (BuiltUnit& b : built) b.outcome.runs.resize(ns);
  detail::for_each_task(
      built.size() * ns, d.threads,
      [&](std::size_t task) {
        BuiltUnit& b = built[task / ns];
        const std::size_t s = task % ns;
        const double v = d.speeds[s];
        detail::ImpactOutcome o = detail::fire_at_wall(*b.world, b.setup, d, v, [&](std::int64_t step) {
          if (progress) progress(task, step);
        });
        const World& w = *o.world;
        const UnitOutcome& u = b.outcome;
        UnitRun& run = b.outcome.runs[s];
        run.speed_m_s = v;
        run.energy_ratio = energy_ratio(u.carrier_mass_kg + u.drug_mass_kg + u.fines_mass_kg, v, u.adhesion_energy_J);
        const std::vector<char> attached = attached_drug(w, w.contacts(true), b.setup.n_loose);
        for (int k = 0; k < b.setup.n_loose; ++k)
          if (!attached[uz(k)]) (k < u.n_drug ? run.drug_detached : run.fines_detached) += 1;
        run.fpf = static_cast<double>(run.drug_detached) / u.n_drug;
        run.n_crushed = o.n_crushed;
        run.rebounded = o.rebounded;
        run.settled = o.settled;
        run.carrier_rebound_velocity_m_s = o.carrier_rebound_velocity_m_s;
        run.max_overlap_m = o.max_overlap_m;
        run.steps = o.steps;
        run.wall_s = o.wall_s;
        run.state_before = std::move(o.state_before);
        run.state_after = std::move(o.state_after);
      },
      [&](std::size_t task) {
        std::ostringstream os;
        os << "dispersion: unit of carrier " << drawn[task / ns] << " at " << d.speeds[task % ns] << " m/s";
        return os.str();
      });
  if (!built.empty()) res.dt = built.front().world->dt();
  for (BuiltUnit& b : built) res.units.push_back(std::move(b.outcome));
  res.summary = summarise_fpf(res.units, ns, def.bootstrap_samples, def.confidence, d.seed);
  return res;
}

}  // namespace admix::dem

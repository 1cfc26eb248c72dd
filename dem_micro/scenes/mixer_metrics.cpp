// SPDX-License-Identifier: MIT
// Blend metrics of a mixer (mixer_metrics.hpp): attachment by multi-source breadth-first search
// over the touching contacts, M, SAC, layers, clusters, lumps, and Paper II's regime rules.
#include "dem_micro/scenes/mixer_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace admix::dem {
namespace {

std::size_t uz(int k) { return static_cast<std::size_t>(k); }
bool is_fine(int role) { return role == static_cast<int>(Role::Drug) || role == static_cast<int>(Role::Fines); }

}  // namespace

Attachment attach_to_carriers(const BlendInput& in, int n_carriers) {
  const std::size_t n = in.position.size();
  Attachment a;
  a.owner.assign(n, -1);
  a.hops.assign(n, 0);
  a.free_cluster.assign(n, -1);
  // Adjacency (CSR) of the touching graph.
  std::vector<int> deg(n + 1, 0);
  for (const IndexPair& e : in.touching) ++deg[uz(e.i) + 1], ++deg[uz(e.j) + 1];
  for (std::size_t p = 0; p < n; ++p) deg[p + 1] += deg[p];
  std::vector<int> adj(uz(deg[n]));
  std::vector<int> fill(deg.begin(), deg.end() - 1);
  for (const IndexPair& e : in.touching) {
    adj[uz(fill[uz(e.i)]++)] = e.j;
    adj[uz(fill[uz(e.j)]++)] = e.i;
  }
  // Breadth-first from every carrier particle at once, in particle order: a drug reached at the
  // same depth from two carriers goes to the one whose wave came first (the lower particle id).
  std::deque<int> queue;
  for (std::size_t p = 0; p < n; ++p) {
    if (in.carrier_of[p] >= 0) {
      if (in.carrier_of[p] >= n_carriers) throw std::invalid_argument("attach_to_carriers: carrier index out of range");
      a.owner[p] = in.carrier_of[p];
      queue.push_back(static_cast<int>(p));
    }
  }
  while (!queue.empty()) {
    const int p = queue.front();
    queue.pop_front();
    for (int e = deg[uz(p)]; e < deg[uz(p) + 1]; ++e) {
      const int q = adj[uz(e)];
      if (a.owner[uz(q)] >= 0 || !is_fine(in.role[uz(q)])) continue;
      a.owner[uz(q)] = a.owner[uz(p)];
      a.hops[uz(q)] = a.hops[uz(p)] + 1;
      queue.push_back(q);
    }
  }
  // Components of the free drug/fines.
  for (std::size_t p = 0; p < n; ++p) {
    if (!is_fine(in.role[p]) || a.owner[p] >= 0 || a.free_cluster[p] >= 0) continue;
    const int label = static_cast<int>(a.free_cluster_size.size());
    int size = 0;
    queue.push_back(static_cast<int>(p));
    a.free_cluster[p] = label;
    while (!queue.empty()) {
      const int x = queue.front();
      queue.pop_front();
      ++size;
      for (int e = deg[uz(x)]; e < deg[uz(x) + 1]; ++e) {
        const int q = adj[uz(e)];
        if (!is_fine(in.role[uz(q)]) || a.free_cluster[uz(q)] >= 0) continue;
        a.free_cluster[uz(q)] = label;
        queue.push_back(q);
      }
    }
    a.free_cluster_size.push_back(size);
  }
  return a;
}

double mixing_index(std::span<const int> load, int n_drug) {
  const auto nc = static_cast<double>(load.size());
  if (load.size() < 2) throw std::invalid_argument("mixing_index: needs at least two carriers");
  if (n_drug <= 0) return 0.0;
  const double mean = n_drug / nc;
  double s2 = 0.0;
  for (int k : load) s2 += (k - mean) * (k - mean);
  s2 /= nc - 1.0;
  const double s0 = nc * mean * mean / (nc - 1.0);
  return 1.0 - s2 / s0;
}

double contact_work_scale(double gamma, double r_star, double e_star) {
  return std::cbrt(std::pow(gamma, 5) * std::pow(r_star, 4) / (e_star * e_star));
}

MixerSample measure_blend(const BlendInput& in, int n_carriers, std::int64_t initial_drug_drug, Attachment* attachment) {
  const std::size_t n = in.position.size();
  if (in.radius.size() != n || in.role.size() != n || in.carrier_of.size() != n)
    throw std::invalid_argument("measure_blend: per-particle arrays differ in length");
  if (in.carrier_radius.size() != uz(n_carriers)) throw std::invalid_argument("measure_blend: one radius per carrier");
  Attachment a = attach_to_carriers(in, n_carriers);
  MixerSample s;
  const int kDrug = static_cast<int>(Role::Drug);
  const int kFines = static_cast<int>(Role::Fines);
  const int kCarrier = static_cast<int>(Role::Carrier);
  for (const IndexPair& e : in.touching) {
    const int ri = in.role[uz(e.i)];
    const int rj = in.role[uz(e.j)];
    auto is = [&](int x, int y) { return (ri == x && rj == y) || (ri == y && rj == x); };
    if (is(kDrug, kDrug)) ++s.drug_drug;
    else if (is(kDrug, kCarrier)) ++s.drug_carrier;
    else if (is(kFines, kFines)) ++s.fines_fines;
    else if (is(kFines, kCarrier)) ++s.fines_carrier;
    else if (is(kFines, kDrug)) ++s.fines_drug;
    else if (ri == kCarrier && rj == kCarrier && in.carrier_of[uz(e.i)] != in.carrier_of[uz(e.j)]) ++s.carrier_carrier;
  }
  s.load.assign(uz(n_carriers), 0);
  std::vector<int> first_layer(uz(n_carriers), 0);
  std::vector<int> max_layer(uz(n_carriers), 0);
  std::vector<Eigen::Vector3d> free_drug;
  // Carrier sub-spheres per carrier, for the distance to a multisphere surface.
  std::vector<std::vector<int>> parts(uz(n_carriers));
  for (std::size_t p = 0; p < n; ++p)
    if (in.carrier_of[p] >= 0) parts[uz(in.carrier_of[p])].push_back(static_cast<int>(p));
  const double rd = in.drug_radius;
  for (std::size_t p = 0; p < n; ++p) {
    if (in.role[p] != kDrug) continue;
    ++s.n_drug;
    const int c = a.owner[p];
    if (c < 0) {
      free_drug.push_back(in.position[p]);
      continue;
    }
    ++s.n_attached;
    ++s.load[uz(c)];
    if (a.hops[p] == 1) {
      ++s.n_direct;
      ++first_layer[uz(c)];
    } else {
      ++s.n_indirect;
    }
    // Distance of the centre to the carrier's surface (sphere or sub-sphere union).
    double d = std::numeric_limits<double>::infinity();
    for (int q : parts[uz(c)]) d = std::min(d, (in.position[p] - in.position[uz(q)]).norm() - in.radius[uz(q)]);
    // Layer l holds centres within (2 l - 1) r_d of the surface: l = max(1, ceil((d / r_d + 1) / 2)).
    const int layer = std::max(1, static_cast<int>(std::ceil((d / rd + 1.0) / 2.0 - 1e-9)));
    if (uz(layer) > s.layer_counts.size()) s.layer_counts.resize(uz(layer), 0);
    ++s.layer_counts[uz(layer - 1)];
    max_layer[uz(c)] = std::max(max_layer[uz(c)], layer);
  }
  s.free_fraction = s.n_drug > 0 ? static_cast<double>(s.n_drug - s.n_attached) / s.n_drug : 0.0;
  s.mixing_index = (n_carriers >= 2 && s.n_drug > 0) ? mixing_index(s.load, s.n_drug) : 0.0;
  double area = 0.0;
  double covered = 0.0;
  int coated = 0;
  for (int c = 0; c < n_carriers; ++c) {
    const double R = in.carrier_radius[uz(c)];
    area += 4.0 * std::numbers::pi * R * R;
    covered += first_layer[uz(c)] * std::numbers::pi * rd * rd;
    if (s.load[uz(c)] > 0 && max_layer[uz(c)] < 4) ++coated;
  }
  s.sac_percent = area > 0.0 ? 100.0 * covered / area : 0.0;
  s.coated_fraction = n_carriers > 0 ? static_cast<double>(coated) / n_carriers : 0.0;
  s.damage_ratio = initial_drug_drug > 0 ? damage_ratio(initial_drug_drug, s.drug_drug) : 0.0;
  s.coordination_ratio = initial_drug_drug > 0 ? static_cast<double>(s.drug_drug) / initial_drug_drug : 1.0;
  s.n_free_clusters = static_cast<int>(a.free_cluster_size.size());
  for (int sz : a.free_cluster_size) s.largest_free_cluster = std::max(s.largest_free_cluster, sz);
  if (!free_drug.empty()) s.n_dbscan_clusters = dbscan(free_drug, 2.0 * rd, 5).n_clusters;
  // Drug primaries per free cluster (a cluster of fines alone holds none and is left out).
  std::vector<int> drug_in(a.free_cluster_size.size(), 0);
  for (std::size_t p = 0; p < n; ++p)
    if (in.role[p] == kDrug && a.free_cluster[p] >= 0) ++drug_in[uz(a.free_cluster[p])];
  for (int c : drug_in)
    if (c > 0) s.free_cluster_sizes.push_back(c);
  std::sort(s.free_cluster_sizes.rbegin(), s.free_cluster_sizes.rend());
  // Lumps: carriers joined by touching each other or through one attached cluster bridging them
  // (a drug/fines particle attached to carrier a touching a particle of carrier b, or two attached
  // particles of a and b touching).
  DisjointSets lumps(std::max(n_carriers, 1));
  for (const IndexPair& e : in.touching) {
    const int ca = in.carrier_of[uz(e.i)] >= 0 ? in.carrier_of[uz(e.i)] : a.owner[uz(e.i)];
    const int cb = in.carrier_of[uz(e.j)] >= 0 ? in.carrier_of[uz(e.j)] : a.owner[uz(e.j)];
    if (ca >= 0 && cb >= 0 && ca != cb) lumps.unite(ca, cb);
  }
  std::vector<int> lump_size(uz(std::max(n_carriers, 1)), 0);
  for (int c = 0; c < n_carriers; ++c) ++lump_size[uz(lumps.find(c))];
  for (int sz : lump_size) {
    if (sz >= 2) ++s.n_lumps;
    s.largest_lump = std::max(s.largest_lump, sz);
  }
  if (attachment) *attachment = std::move(a);
  return s;
}

std::string classify_regime(std::span<const MixerSample> samples, double lambda, const RegimeRules& rules) {
  if (samples.empty() || samples.back().n_drug == 0) return "";
  // The final state: means over the last plateau_window of the samples (at least one).
  const auto n = samples.size();
  const auto k = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(rules.plateau_window * n)));
  double m = 0.0, free = 0.0, damage = 0.0;
  for (std::size_t i = n - k; i < n; ++i) {
    m += samples[i].mixing_index;
    free += samples[i].free_fraction;
    damage += samples[i].damage_ratio;
  }
  m /= static_cast<double>(k);
  free /= static_cast<double>(k);
  damage /= static_cast<double>(k);
  if (free >= rules.debris_fraction && damage > rules.excess_damage) return "excess";
  if (m >= rules.good_mixing_index && free < rules.debris_fraction) return "sufficient";
  return lambda > 1.0 ? "insufficient-coalescence" : "insufficient-jamming";
}

Plateau find_plateau(std::span<const MixerSample> samples, const PlateauRules& rules) {
  Plateau p;
  const auto n = samples.size();
  if (n == 0) return p;
  const auto k = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(rules.window * n)));
  double m = 0.0, free = 0.0;
  for (std::size_t i = n - k; i < n; ++i) {
    m += samples[i].mixing_index;
    free += samples[i].free_fraction;
  }
  m /= static_cast<double>(k);
  free /= static_cast<double>(k);
  // Walk back from the end while the samples stay in the band.
  std::size_t first = n;
  while (first > 0 && std::abs(samples[first - 1].mixing_index - m) <= rules.mixing_index_tol &&
         std::abs(samples[first - 1].free_fraction - free) <= rules.free_fraction_tol)
    --first;
  if (first == n) return p;  // the last sample itself lies outside the band around the window mean
  p.since_s = samples[first].time;
  p.settled_fraction = static_cast<double>(n - first) / static_cast<double>(n);
  p.reached = p.settled_fraction >= rules.hold_fraction;
  return p;
}

}  // namespace admix::dem

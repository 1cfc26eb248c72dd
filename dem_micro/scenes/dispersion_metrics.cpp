// SPDX-License-Identifier: MIT
// Metrics of an adhesive unit (dispersion_metrics.hpp; docs/methods/scenes_and_metrics.md).
#include "dem_micro/scenes/dispersion_metrics.hpp"

#include "dem_micro/scenes/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace admix::dem {

namespace {

using V3 = Eigen::Vector3d;

std::size_t uz(int k) { return static_cast<std::size_t>(k); }

struct Attachment {
  std::vector<char> attached;
  std::vector<int> carrier_contacts;     // per drug
  std::vector<IndexPair> drug_edges;
  std::vector<IndexPair> carrier_edges;  // (drug, carrier particle id)
};

// Removed particles take part in no contact.
Attachment attachment(const World& w, std::span<const ContactInfo> contacts, int n) {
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

double quantile_sorted(const std::vector<double>& s, double q) {
  if (s.empty()) return 0.0;
  const double pos = q * static_cast<double>(s.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, s.size() - 1);
  return s[lo] + (pos - static_cast<double>(lo)) * (s[hi] - s[lo]);
}

}  // namespace

LogStats log_stats(std::span<const double> values) {
  LogStats s;
  if (values.empty()) return s;
  std::vector<double> sorted(values.begin(), values.end());
  std::sort(sorted.begin(), sorted.end());
  s.median = quantile_sorted(sorted, 0.5);
  double sum = 0.0;
  for (double v : values) sum += std::log(v);
  s.mean_log = sum / static_cast<double>(values.size());
  double ss = 0.0;
  for (double v : values) ss += (std::log(v) - s.mean_log) * (std::log(v) - s.mean_log);
  // Sample variance (n - 1); a single value has no spread.
  s.var_log = values.size() > 1 ? ss / static_cast<double>(values.size() - 1) : 0.0;
  s.geometric_sd = std::exp(std::sqrt(s.var_log));
  return s;
}

ForceDistribution force_distribution(std::vector<double> values, int n_bins) {
  if (n_bins < 1) throw std::invalid_argument("force_distribution: n_bins must be >= 1");
  for (double v : values)
    if (!(v > 0.0) || !std::isfinite(v)) throw std::invalid_argument("force_distribution: values must be > 0");
  ForceDistribution d;
  d.values = std::move(values);
  if (d.values.empty()) return d;
  const LogStats s = log_stats(d.values);
  d.median = s.median;
  d.geometric_mean = std::exp(s.mean_log);
  d.geometric_sd = s.geometric_sd;
  const auto [mn, mx] = std::minmax_element(d.values.begin(), d.values.end());
  d.min = *mn;
  d.max = *mx;
  // Equal bins in ln F; a sample of equal values gets one decade-wide range about them.
  double lo = std::log(d.min);
  double hi = std::log(d.max);
  if (!(hi > lo)) {
    lo -= 0.5 * std::numbers::ln10;
    hi += 0.5 * std::numbers::ln10;
  }
  d.bin_edges.resize(uz(n_bins + 1));
  for (int k = 0; k <= n_bins; ++k) d.bin_edges[uz(k)] = std::exp(lo + (hi - lo) * k / n_bins);
  d.bin_edges.front() = std::min(d.bin_edges.front(), d.min);
  d.bin_edges.back() = std::max(d.bin_edges.back(), d.max);
  d.counts.assign(uz(n_bins), 0.0);
  for (double v : d.values) {
    const int b = std::clamp(static_cast<int>((std::log(v) - lo) / (hi - lo) * n_bins), 0, n_bins - 1);
    d.counts[uz(b)] += 1.0;
  }
  return d;
}

std::vector<char> attached_drug(const World& w, std::span<const ContactInfo> contacts, int n_drug) {
  return attachment(w, contacts, n_drug).attached;
}

int count_attached_drug(const World& w, std::span<const ContactInfo> contacts, int n_drug) {
  const std::vector<char> a = attached_drug(w, contacts, n_drug);
  return static_cast<int>(std::count(a.begin(), a.end(), char{1}));
}

int drug_layer(double surface_distance, double r_drug) {
  // Smallest i >= 1 with d <= (2i - 1) r (docs/methods/scenes_and_metrics.md#metrics).
  const double i = std::ceil(0.5 * (surface_distance / r_drug + 1.0));
  return std::max(1, static_cast<int>(i));
}

double contact_work_of_separation(const PairMaterial& pm, const JkrScale& cs) {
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
    // Each contact with its own material (site Gamma) and R* (its sub-sphere's radius).
    const double work = contact_work_of_separation(w.pair_material(c.i, c.j), w.jkr_scale(c.i, c.j));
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

UnitMetrics measure_unit(const World& w, int n_drug, const CarrierFrame& frame, const UnitMetricsOptions& opt) {
  const std::vector<ContactInfo> contacts = w.contacts(true);
  const Attachment a = attachment(w, contacts, n_drug);
  UnitMetrics m;
  m.n_attached = static_cast<int>(std::count(a.attached.begin(), a.attached.end(), char{1}));
  m.n_detached = n_drug - m.n_attached;
  m.drug_drug_contacts = static_cast<std::int64_t>(a.drug_edges.size());
  const int pb = opt.polar_bins;
  const int ab = opt.azimuth_bins;
  m.drug_histogram.assign(uz(pb * ab), 0.0);
  m.force_histogram.assign(uz(pb * ab), 0.0);
  auto bin_of = [&](int d) {
    const V3 r = (frame.to_frame * (w.position(d) - frame.centre)).normalized();
    const double theta = std::acos(std::clamp(-r.z(), -1.0, 1.0));
    double phi = std::atan2(r.y(), r.x());
    if (phi < 0.0) phi += 2.0 * std::numbers::pi;
    const int ib = std::min(pb - 1, static_cast<int>(theta / std::numbers::pi * pb));
    const int jb = std::min(ab - 1, static_cast<int>(phi / (2.0 * std::numbers::pi) * ab));
    return uz(ib * ab + jb);
  };
  // Carrier particles: every id >= n_drug that is still in the simulation.
  std::vector<int> carrier;
  for (int p = n_drug; p < static_cast<int>(w.n_particles()); ++p)
    if (!w.is_removed(p)) carrier.push_back(p);
  const double r_d = n_drug > 0 ? w.radius(0) : 0.0;
  for (int d = 0; d < n_drug; ++d) {
    if (!a.attached[uz(d)]) continue;
    ++m.contact_points[uz(std::min(a.carrier_contacts[uz(d)], 3))];
    m.drug_histogram[bin_of(d)] += 1.0;
    double dist = std::numeric_limits<double>::infinity();
    for (int p : carrier) dist = std::min(dist, (w.position(d) - w.position(p)).norm() - w.radius(p));
    const int layer = drug_layer(dist, r_d);
    if (static_cast<int>(m.layers.size()) < layer) m.layers.resize(uz(layer), 0);
    ++m.layers[uz(layer - 1)];
  }
  m.coated = m.layers.size() < 4;
  std::vector<double> fc, per_drug(uz(n_drug), 0.0);
  for (const IndexPair& e : a.carrier_edges) {
    if (!a.attached[uz(e.i)]) continue;  // a carrier contact makes its drug attached; kept for clarity
    const JkrScale cs = w.jkr_scale(e.i, e.j);
    fc.push_back(cs.F_C);
    per_drug[uz(e.i)] += cs.F_C;
    m.force_histogram[bin_of(e.i)] += cs.F_C;
    m.contact_r_star.push_back(cs.R_star);
    m.contact_gamma.push_back(w.pair_material(e.i, e.j).gamma);
    m.contact_site.push_back(e.j - n_drug);
  }
  m.carrier_drug_contacts = static_cast<std::int64_t>(fc.size());
  std::vector<double> fd;
  for (int d = 0; d < n_drug; ++d)
    if (per_drug[uz(d)] > 0.0) fd.push_back(per_drug[uz(d)]);
  m.contact_force = force_distribution(std::move(fc), opt.force_bins);
  m.drug_force = force_distribution(std::move(fd), opt.force_bins);
  return m;
}

}  // namespace admix::dem

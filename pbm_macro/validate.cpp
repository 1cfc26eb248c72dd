// SPDX-License-Identifier: MIT
// Input checks of the population-balance problem: each failure names the item. Kernels must be
// proper probability laws whose mean captured and largest free fragment fractions leave a
// non-negative free mass (mass conservation); the carrier types must find their kernel groups
// (by fitted carrier name or id) when there are impacts; f(V) and the initial load laws must sum
// to one, rates must be non-negative, and there must be carriers and drug.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "pbm_macro/kernel_tables.hpp"
#include "pbm_macro/pbm.hpp"

namespace admix::pbm {

InputError::InputError(std::string item, const std::string& message)
    : std::invalid_argument(item + ": " + message), item_(std::move(item)) {}

namespace {

constexpr double kSumTolerance = 1e-9;

// Every problem of a problem, so that one bad item does not hide the next.
using Faults = std::vector<InputError>;

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

void non_negative(Faults& bad, double v, const std::string& item) {
  if (!(v >= 0.0) || !std::isfinite(v)) bad.emplace_back(item, "must be a finite non-negative rate, got " + num(v));
}

void probability(Faults& bad, double v, const std::string& item) {
  if (!(v >= 0.0 && v <= 1.0)) bad.emplace_back(item, "must be a probability in [0, 1], got " + num(v));
}

void sums_to_one(Faults& bad, const std::vector<double>& p, const std::string& item) {
  double sum = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!(p[i] >= 0.0)) {
      bad.emplace_back(item, "entry " + std::to_string(i) + " is negative (" + num(p[i]) + ")");
      return;
    }
    sum += p[i];
  }
  if (std::abs(sum - 1.0) > kSumTolerance) bad.emplace_back(item, "probabilities sum to " + num(sum) + ", not 1");
}

double family_mean(const records::BoundedFit& f) {
  const double beta_mean = f.alpha / (f.alpha + f.beta);
  if (f.family == records::BoundedFamily::ZeroOneInflatedBeta) return f.p1 + (1.0 - f.p0 - f.p1) * beta_mean;
  return beta_mean;
}

void check_fit(Faults& bad, const records::BoundedFit& f, const std::string& item) {
  if (!(f.alpha > 0.0) || !std::isfinite(f.alpha)) bad.emplace_back(item + ".alpha", "must be > 0, got " + num(f.alpha));
  if (!(f.beta > 0.0) || !std::isfinite(f.beta)) bad.emplace_back(item + ".beta", "must be > 0, got " + num(f.beta));
  if (f.family == records::BoundedFamily::ZeroOneInflatedBeta) {
    probability(bad, f.p0, item + ".p0");
    probability(bad, f.p1, item + ".p1");
    if (f.p0 + f.p1 > 1.0 + kSumTolerance)
      bad.emplace_back(item, "zero/one inflation p0 + p1 = " + num(f.p0 + f.p1) + " exceeds 1: probabilities do not sum to one");
  }
}

}  // namespace

std::vector<InputError> problems(const Problem& pb) {
  Faults bad;
  const auto& pop = pb.population;
  if (!(pop.n_carriers >= 2.0))
    bad.emplace_back("population.n_carriers", "empty population: need at least 2 carriers, got " + num(pop.n_carriers));
  if (pop.types.empty()) bad.emplace_back("population.carriers", "empty population: no carrier types");
  if (!(pop.drug_radius_m > 0.0)) bad.emplace_back("population.drug_radius", "must be > 0");
  double fsum = 0.0, drug = 0.0;
  for (std::size_t t = 0; t < pop.types.size(); ++t) {
    const auto& c = pop.types[t];
    const std::string item = "population.carriers." + c.name;
    if (!(c.fraction >= 0.0)) bad.emplace_back(item + ".fraction", "must be >= 0, got " + num(c.fraction));
    if (!(c.radius_m > 0.0)) bad.emplace_back(item + ".radius", "must be > 0, got " + num(c.radius_m));
    if (c.initial_loads.size() != c.initial_probability.size() || c.initial_loads.empty())
      bad.emplace_back(item + ".initial_loads", "needs as many probabilities as loads (and at least one)");
    for (double k : c.initial_loads)
      if (!(k >= 0.0)) bad.emplace_back(item + ".initial_loads", "loads must be >= 0, got " + num(k));
    sums_to_one(bad, c.initial_probability, item + ".initial_probability");
    fsum += c.fraction;
    for (std::size_t i = 0; i < std::min(c.initial_loads.size(), c.initial_probability.size()); ++i)
      drug += c.fraction * c.initial_probability[i] * c.initial_loads[i];
    for (std::size_t u = 0; u < t; ++u)
      if (pop.types[u].id == c.id) bad.emplace_back(item + ".id", "carrier id " + std::to_string(c.id) + " used twice");
  }
  if (std::abs(fsum - 1.0) > kSumTolerance)
    bad.emplace_back("population.carriers", "carrier type fractions sum to " + num(fsum) + ", not 1");
  if (pop.cluster_sizes.size() != pop.cluster_per_carrier.size())
    bad.emplace_back("population.clusters", "sizes and numbers per carrier differ in length");
  for (std::size_t i = 0; i < std::min(pop.cluster_sizes.size(), pop.cluster_per_carrier.size()); ++i) {
    if (pop.cluster_sizes[i] < 1) bad.emplace_back("population.clusters.sizes", "cluster sizes must be >= 1");
    if (!(pop.cluster_per_carrier[i] >= 0.0))
      bad.emplace_back("population.clusters.per_carrier", "must be >= 0, got " + num(pop.cluster_per_carrier[i]));
    drug += pop.cluster_sizes[i] * pop.cluster_per_carrier[i];
  }
  if (!(drug > 0.0)) bad.emplace_back("population", "empty population: no drug (no free clusters and no initial load)");

  const auto& r = pb.rates;
  non_negative(bad, r.impact, "rates.impact");
  non_negative(bad, r.deposition, "rates.deposition");
  non_negative(bad, r.detachment, "rates.detachment");
  non_negative(bad, r.exchange, "rates.exchange");
  non_negative(bad, r.selection_exponent, "rates.selection_exponent");
  if (!(r.selection_scale > 0.0)) bad.emplace_back("rates.selection_scale", "must be > 0");
  probability(bad, r.redeposit_fraction, "rates.redeposit_fraction");
  probability(bad, r.exchange_transfer, "rates.exchange_transfer");
  probability(bad, r.exchange_detach, "rates.exchange_detach");
  if (r.exchange_transfer + r.exchange_detach > 1.0)
    bad.emplace_back("rates.exchange_detach", "transfer + detach probabilities exceed 1 (" +
                                                  num(r.exchange_transfer + r.exchange_detach) + ")");
  if (r.deposition > 0.0 && r.impact > 0.0 && r.deposition_max_size >= r.impact_min_size)
    bad.emplace_back("rates.deposition_max_size", "clusters up to " + std::to_string(r.deposition_max_size) +
                                                      " deposit but clusters from " + std::to_string(r.impact_min_size) +
                                                      " impact: the size ranges overlap");

  if (!pb.speeds.probability.empty()) {
    if (pb.speeds.bin_edges_m_s.size() != pb.speeds.probability.size() + 1)
      bad.emplace_back("speeds.bin_edges", "needs one more edge than probabilities");
    for (std::size_t i = 0; i + 1 < pb.speeds.bin_edges_m_s.size(); ++i)
      if (!(pb.speeds.bin_edges_m_s[i + 1] > pb.speeds.bin_edges_m_s[i])) {
        bad.emplace_back("speeds.bin_edges", "edges must increase");
        break;
      }
    sums_to_one(bad, pb.speeds.probability, "speeds.probability");
  }
  const auto& groups = pb.kernels.set.groups;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const auto& k = groups[g];
    const std::string item = "kernels.groups[" + std::to_string(g) + "]";
    check_fit(bad, k.capture, item + ".capture");
    check_fit(bad, k.largest_fragment, item + ".largest_fragment");
    const auto& fr = k.fragments;
    if (!fr.probability.empty()) {
      if (fr.bin_edges.size() != fr.probability.size() + 1)
        bad.emplace_back(item + ".fragments.bin_edges", "needs one more edge than probabilities");
      // All zero where no secondary fragment was seen (full capture, say).
      const bool none_seen = std::all_of(fr.probability.begin(), fr.probability.end(), [](double q) { return q == 0.0; });
      if (!none_seen) sums_to_one(bad, fr.probability, item + ".fragments.probability");
    }
    if (!(fr.mean_count >= 0.0) || !(fr.mean_mass_fraction >= 0.0) || fr.mean_mass_fraction > 1.0)
      bad.emplace_back(item + ".fragments", "mean count and mass fraction must lie in [0, 1]");
    if (pb.kernels.fragment_law == FragmentLaw::KernelSet && fr.mean_count > 0.0) {
      // Every impact splits the agglomerate into the captured cluster, the largest free fragment
      // and the other free fragments, so the means of the three add up to one. The fitted means
      // of the two laws need not equal the sample means exactly: the sum may miss 1 by the
      // half-widths of their mean intervals (plus 1e-3 for kernels given without intervals).
      // The outcomes themselves conserve mass whatever the means (kernel_set_pieces).
      const double total = k.capture.mean + k.largest_fragment.mean + fr.mean_mass_fraction;
      auto half = [](const records::Interval& i) {
        const double w = 0.5 * (i.high - i.low);
        return std::isfinite(w) && w > 0.0 ? w : 0.0;
      };
      const double slack = 1e-3 + half(k.capture.mean_ci) + half(k.largest_fragment.mean_ci);
      if (std::abs(total - 1.0) > slack)
        bad.emplace_back(item, "does not conserve mass: mean captured fraction " + num(k.capture.mean) +
                                   " + mean largest free fragment " + num(k.largest_fragment.mean) +
                                   " + other free fragments " + num(fr.mean_mass_fraction) + " = " + num(total) +
                                   ", not 1 within " + num(slack) + " (is the largest fragment a free one?)");
    }
    if (std::abs(k.capture.mean - family_mean(k.capture)) > 1e-3 && k.capture.mean != 0.0)
      bad.emplace_back(item + ".capture.mean", "stated mean " + num(k.capture.mean) +
                                                   " differs from the family's mean " + num(family_mean(k.capture)));
  }
  // Impacts need kernels for every carrier type: by the fitted carrier's name where one is given,
  // else by id.
  if (r.impact > 0.0) {
    std::string fitted;
    for (const auto& g : groups) {
      const std::string one = "'" + g.carrier_name + "' (id " + std::to_string(g.carrier_id) + ")";
      if (fitted.find(one) == std::string::npos) fitted += (fitted.empty() ? "" : ", ") + one;
    }
    for (std::size_t t = 0; t < pop.types.size(); ++t) {
      if (!groups_of_type(pb, static_cast<int>(t)).empty()) continue;
      const auto& c = pop.types[t];
      const std::string how = c.kernel_carrier.empty() ? "id " + std::to_string(c.id) : "name '" + c.kernel_carrier + "'";
      bad.emplace_back("population.carriers." + c.name + (c.kernel_carrier.empty() ? ".id" : ".kernel_carrier"),
                       "no kernel group for carrier type '" + c.name + "' (fitted carrier " + how + "); the kernel set '" +
                           pb.kernels.set.name + "' has " + (fitted.empty() ? std::string("no groups") : fitted));
    }
  }
  if (pb.output_times.empty()) bad.emplace_back("output.times", "needs at least one output time");
  double prev = 0.0;
  for (double t : pb.output_times) {
    if (!(t > prev)) {
      bad.emplace_back("output.times", "times must be positive and increasing");
      break;
    }
    prev = t;
  }
  return bad;
}

void validate(const Problem& pb) {
  const std::vector<InputError> bad = problems(pb);
  if (!bad.empty()) throw bad.front();
}

}  // namespace admix::pbm

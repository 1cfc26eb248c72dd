// SPDX-License-Identifier: MIT
// Kinetic Monte Carlo twin of the mean-field model (Gillespie, J. Phys. Chem. 81 (1977) 2340,
// direct method) for finite populations of N_c carriers: the same events, rates and kernel
// tables (kernel_tables.hpp), so that replicate means converge to the mean-field values with the
// finite-N_c corrections and the spread over replicates is the one several DEM runs would show.
// Random numbers: Philox4x32-10 (Random123), key = (seed, replicate), counter = draw index;
// replicates are independent streams, so results do not depend on the thread count.
#include <Random123/philox.h>

#include <chrono>
#include <cmath>
#include <exception>
#include <string>

#include "pbm_macro/kernel_tables.hpp"
#include "pbm_macro/model.hpp"

namespace admix::pbm {
namespace {

class Stream {
 public:
  Stream(std::uint64_t seed, std::uint64_t replicate) {
    key_ = {{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32)}};
    ctr_ = {{0, 0, static_cast<std::uint32_t>(replicate), static_cast<std::uint32_t>(replicate >> 32)}};
  }
  // Uniform on (0, 1) with 53 random bits.
  double uniform() {
    if (used_ >= 2) {
      if (++ctr_[0] == 0) ++ctr_[1];
      out_ = gen_(ctr_, key_);
      used_ = 0;
    }
    const std::uint32_t a = out_[2 * used_] >> 5, b = out_[2 * used_ + 1] >> 6;
    ++used_;
    return (a * 67108864.0 + b + 0.5) / 9007199254740992.0;
  }
  long below(long n) { return std::min(n - 1, static_cast<long>(uniform() * static_cast<double>(n))); }

 private:
  r123::Philox4x32 gen_;
  r123::Philox4x32::ctr_type ctr_{}, out_{};
  r123::Philox4x32::key_type key_{};
  int used_ = 2;
};

// Largest-remainder rounding of fractions * n to integers summing to n.
std::vector<long> apportion(const std::vector<double>& w, long n) {
  std::vector<long> out(w.size());
  std::vector<std::pair<double, std::size_t>> rem;
  long used = 0;
  for (std::size_t i = 0; i < w.size(); ++i) {
    const double x = w[i] * static_cast<double>(n);
    out[i] = static_cast<long>(std::floor(x + 1e-9));
    used += out[i];
    rem.push_back({x - static_cast<double>(out[i]), i});
  }
  std::stable_sort(rem.begin(), rem.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  for (std::size_t k = 0; used < n && k < rem.size(); ++k, ++used) ++out[rem[k].second];
  return out;
}

struct Observed {
  double mean_load, second_moment, variance_attached, sigma2, mixing_index, sac_percent, free_fraction;
};

class Replicate {
 public:
  Replicate(const Problem& pb, const KernelBank& bank, int n, std::uint64_t seed, int index)
      : pb_(pb), bank_(bank), n_(n), rng_(seed, static_cast<std::uint64_t>(index)) {
    const auto& pop = pb.population;
    std::vector<double> frac;
    for (const auto& t : pop.types) frac.push_back(t.fraction);
    const auto counts = apportion(frac, n);
    for (std::size_t t = 0; t < pop.types.size(); ++t) {
      const auto& type = pop.types[t];
      const auto per = apportion(type.initial_probability, counts[t]);
      for (std::size_t i = 0; i < per.size(); ++i) {
        const long k = std::lround(type.initial_loads[i]);
        if (std::abs(type.initial_loads[i] - static_cast<double>(k)) > 1e-9)
          throw InputError("population.carriers." + type.name + ".initial_loads",
                           "kinetic Monte Carlo needs integer loads, got " + std::to_string(type.initial_loads[i]));
        for (long c = 0; c < per[i]; ++c) {
          load_.push_back(k);
          type_.push_back(static_cast<int>(t));
          attached_ += k;
        }
      }
      capacity_.push_back(first_layer_capacity(pop, static_cast<int>(t)));
    }
    clusters_.assign(static_cast<std::size_t>(largest_initial_cluster(pb)) + 1, 0);
    for (std::size_t i = 0; i < pop.cluster_sizes.size(); ++i)
      add_cluster(pop.cluster_sizes[i], std::lround(pop.cluster_per_carrier[i] * n));
    drug_ = attached_;
    for (std::size_t x = 1; x < clusters_.size(); ++x) drug_ += static_cast<long>(x) * clusters_[x];
  }

  long run(const std::vector<double>& times, std::vector<Observed>& out, long max_events) {
    const Rates& r = pb_.rates;
    double t = 0.0;
    std::size_t next = 0;
    long events = 0;
    out.push_back(observe());
    while (next < times.size()) {
      if (events % 4096 == 0) refresh_weights();
      const double r_imp = r.impact * impact_weight_;
      const double r_dep = r.deposition * static_cast<double>(deposit_count_);
      const double r_det = r.detachment * static_cast<double>(attached_);
      const double r_cc = r.exchange * n_ / 2.0;  // pair collisions: each carrier at r.exchange
      const double total = r_imp + r_dep + r_det + r_cc;
      const double dt = total > 0.0 ? -std::log(rng_.uniform()) / total : INFINITY;
      while (next < times.size() && t + dt > times[next]) {
        out.push_back(observe());
        ++next;
      }
      if (next == times.size()) break;
      t += dt;
      if (++events > max_events) throw std::runtime_error("kinetic Monte Carlo: more than max_events events");
      double u = rng_.uniform() * total;
      if (u < r_imp) impact();
      else if ((u -= r_imp) < r_dep) deposit();
      else if ((u -= r_dep) < r_det) detach();
      else collide();
    }
    return events;
  }

 private:
  double selection(long x) const {
    const Rates& r = pb_.rates;
    if (x < r.impact_min_size) return 0.0;
    if (r.selection_exponent == 0.0) return 1.0;
    const double base = (static_cast<double>(x) - r.selection_offset) / r.selection_scale;
    return base > 0.0 ? std::pow(base, r.selection_exponent) : 0.0;
  }
  void add_cluster(long x, long count) {
    if (static_cast<std::size_t>(x) >= clusters_.size()) clusters_.resize(static_cast<std::size_t>(x) + 1, 0);
    clusters_[static_cast<std::size_t>(x)] += count;
    impact_weight_ += selection(x) * static_cast<double>(count);
    if (x <= pb_.rates.deposition_max_size) deposit_count_ += count;
  }
  void refresh_weights() {
    impact_weight_ = 0.0;
    deposit_count_ = 0;
    for (std::size_t x = 1; x < clusters_.size(); ++x) {
      impact_weight_ += selection(static_cast<long>(x)) * static_cast<double>(clusters_[x]);
      if (static_cast<long>(x) <= pb_.rates.deposition_max_size) deposit_count_ += clusters_[x];
    }
  }
  long pick_cdf(const std::vector<double>& p, double scale) {
    double u = rng_.uniform() * scale;
    for (std::size_t i = 0; i < p.size(); ++i)
      if ((u -= p[i]) < 0.0) return static_cast<long>(i);
    for (std::size_t i = p.size(); i-- > 0;)
      if (p[i] > 0.0) return static_cast<long>(i);
    return 0;
  }
  void impact() {
    double u = rng_.uniform() * impact_weight_;
    long x = static_cast<long>(clusters_.size()) - 1;
    for (std::size_t s = 1; s < clusters_.size(); ++s) {
      const double w = selection(static_cast<long>(s)) * static_cast<double>(clusters_[s]);
      if (w > 0.0 && (u -= w) < 0.0) {
        x = static_cast<long>(s);
        break;
      }
    }
    while (clusters_[static_cast<std::size_t>(x)] == 0 || selection(x) == 0.0) --x;  // rounding guard
    const long c = rng_.below(n_);
    const SizeKernel& k = bank_.at(type_[static_cast<std::size_t>(c)], static_cast<int>(x));
    std::vector<double> weights;
    for (const auto& comp : k.components) weights.push_back(comp.weight);
    const auto& comp = k.components[static_cast<std::size_t>(pick_cdf(weights, 1.0))];
    const long m = pick_cdf(comp.p_captured, 1.0);
    add_cluster(x, -1);
    load_[static_cast<std::size_t>(c)] += m;
    attached_ += m;
    const long free_mass = x - m;
    if (free_mass <= 0) return;
    if (bank_.law() == FragmentLaw::BinaryUniform) {
      if (free_mass == 1) {
        add_cluster(1, 1);
      } else {
        const long j = 1 + rng_.below(free_mass - 1);
        add_cluster(j, 1);
        add_cluster(free_mass - j, 1);
      }
      return;
    }
    const long g = pick_cdf(comp.largest_prob, 1.0);
    kernel_set_pieces(x, free_mass, comp.largest_value[static_cast<std::size_t>(g)], comp.secondary_size, pieces_);
    for (const auto& [size, count] : pieces_) add_cluster(size, count);
  }
  void deposit() {
    double u = rng_.uniform() * static_cast<double>(deposit_count_);
    long x = 1;
    for (std::size_t s = 1; s < clusters_.size() && static_cast<long>(s) <= pb_.rates.deposition_max_size; ++s)
      if (clusters_[s] > 0 && (u -= static_cast<double>(clusters_[s])) < 0.0) {
        x = static_cast<long>(s);
        break;
      }
    while (clusters_[static_cast<std::size_t>(x)] == 0) --x;
    const long c = rng_.below(n_);
    add_cluster(x, -1);
    load_[static_cast<std::size_t>(c)] += x;
    attached_ += x;
  }
  void detach() {
    double u = rng_.uniform() * static_cast<double>(attached_);
    std::size_t c = 0;
    for (; c + 1 < load_.size(); ++c)
      if ((u -= static_cast<double>(load_[c])) < 0.0) break;
    while (load_[c] == 0) --c;
    --load_[c];
    if (rng_.uniform() < pb_.rates.redeposit_fraction) {
      ++load_[static_cast<std::size_t>(rng_.below(n_))];
    } else {
      --attached_;
      add_cluster(1, 1);
    }
  }
  void collide() {
    const std::size_t i = static_cast<std::size_t>(rng_.below(n_));
    std::size_t j = static_cast<std::size_t>(rng_.below(n_ - 1));
    if (j >= i) ++j;
    const double q = pb_.rates.exchange_transfer, pd = pb_.rates.exchange_detach;
    long to_j = 0, to_i = 0, lost = 0;
    for (long d = 0; d < load_[i]; ++d) {
      const double u = rng_.uniform();
      if (u < q) ++to_j;
      else if (u < q + pd) ++lost;
    }
    const long lost_i = lost;
    for (long d = 0; d < load_[j]; ++d) {
      const double u = rng_.uniform();
      if (u < q) ++to_i;
      else if (u < q + pd) ++lost;
    }
    load_[i] += to_i - to_j - lost_i;
    load_[j] += to_j - to_i - (lost - lost_i);
    attached_ -= lost;
    if (lost > 0) add_cluster(1, lost);
  }
  Observed observe() const {
    const auto& pop = pb_.population;
    double sum = 0.0, sq = 0.0, dev = 0.0, sac = 0.0;
    const double nbar = static_cast<double>(drug_) / n_;
    for (std::size_t c = 0; c < load_.size(); ++c) {
      const double k = static_cast<double>(load_[c]);
      sum += k;
      sq += k * k;
      dev += (k - nbar) * (k - nbar);
      const int t = type_[c];
      const double rc = pop.types[static_cast<std::size_t>(t)].radius_m;
      sac += first_layer_count(capacity_[static_cast<std::size_t>(t)], k) * pop.drug_radius_m * pop.drug_radius_m /
             (4.0 * rc * rc);
    }
    Observed o{};
    o.mean_load = sum / n_;
    o.second_moment = sq / n_;
    o.variance_attached = o.second_moment - o.mean_load * o.mean_load;
    o.sigma2 = dev / (n_ - 1.0);
    o.mixing_index = 1.0 - o.sigma2 / (n_ * nbar * nbar / (n_ - 1.0));
    o.sac_percent = 100.0 * sac / n_;
    o.free_fraction = 1.0 - sum / static_cast<double>(drug_);
    return o;
  }

  const Problem& pb_;
  const KernelBank& bank_;
  int n_;
  Stream rng_;
  std::vector<long> load_;
  std::vector<int> type_;
  std::vector<double> capacity_;
  std::vector<long> clusters_;
  std::vector<std::pair<long, long>> pieces_;
  long attached_ = 0, drug_ = 0, deposit_count_ = 0;
  double impact_weight_ = 0.0;
};

void summarise(const std::vector<std::vector<Observed>>& all, double Observed::*field, KmcSeries& out) {
  const std::size_t nt = all.front().size();
  const double r = static_cast<double>(all.size());
  out.mean.assign(nt, 0.0);
  out.std_error.assign(nt, 0.0);
  for (std::size_t k = 0; k < nt; ++k) {
    double s = 0.0, s2 = 0.0;
    for (const auto& rep : all) s += rep[k].*field;
    const double m = s / r;
    for (const auto& rep : all) s2 += (rep[k].*field - m) * (rep[k].*field - m);
    out.mean[k] = m;
    out.std_error[k] = all.size() > 1 ? std::sqrt(s2 / (r - 1.0) / r) : 0.0;
  }
}

}  // namespace

KmcResult run_kmc(const Problem& problem, const KmcOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  validate(problem);
  const double nc = options.n_carriers > 0 ? options.n_carriers : std::round(problem.population.n_carriers);
  if (nc < 2.0) throw InputError("kmc.n_carriers", "needs at least 2 carriers");
  if (nc > 1e7) throw InputError("kmc.n_carriers", "the population of " + std::to_string(nc) +
                                                     " carriers is too large for kinetic Monte Carlo; give a carrier count");
  if (options.replicates < 1) throw InputError("kmc.replicates", "needs at least one replicate");
  const int n = static_cast<int>(nc);
  const KernelBank bank(problem);
  // Build every table the replicates can touch before they run in parallel (the bank caches).
  if (problem.rates.impact > 0.0)
    for (std::size_t t = 0; t < problem.population.types.size(); ++t) {
      if (!bank.has_kernels(static_cast<int>(t)))
        throw InputError("kernels", "no kernel group for carrier type '" + problem.population.types[t].name + "'");
      for (long x = 1; x <= largest_initial_cluster(problem); ++x) bank.at(static_cast<int>(t), static_cast<int>(x));
    }
  std::vector<std::vector<Observed>> all(static_cast<std::size_t>(options.replicates));
  std::vector<long> events(all.size(), 0);
  std::vector<std::exception_ptr> errors(all.size());
  int finished = 0;
#pragma omp parallel for schedule(dynamic)
  for (int r = 0; r < options.replicates; ++r) {
    try {
      Replicate rep(problem, bank, n, options.seed, r);
      events[static_cast<std::size_t>(r)] = rep.run(problem.output_times, all[static_cast<std::size_t>(r)], options.max_events);
    } catch (...) {
      errors[static_cast<std::size_t>(r)] = std::current_exception();  // rethrown outside the team
    }
#pragma omp critical(admix_kmc_progress)
    {
      ++finished;
      if (options.on_replicate) options.on_replicate(finished);
    }
  }
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  KmcResult res;
  res.times.push_back(0.0);
  res.times.insert(res.times.end(), problem.output_times.begin(), problem.output_times.end());
  summarise(all, &Observed::mean_load, res.mean_load);
  summarise(all, &Observed::second_moment, res.second_moment);
  summarise(all, &Observed::variance_attached, res.variance_attached);
  summarise(all, &Observed::sigma2, res.sigma2);
  summarise(all, &Observed::mixing_index, res.mixing_index);
  summarise(all, &Observed::sac_percent, res.sac_percent);
  summarise(all, &Observed::free_fraction, res.free_fraction);
  res.n_carriers = n;
  res.replicates = options.replicates;
  for (long e : events) res.events += e;
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return res;
}

}  // namespace admix::pbm

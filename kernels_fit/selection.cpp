// SPDX-License-Identifier: MIT
// Kolmogorov-Smirnov distance with mass points, parametric-bootstrap GoF and AIC ranking
// (see selection.hpp).
#include "kernels_fit/selection.hpp"

#include "kernels_fit/bootstrap.hpp"
#include "kernels_fit/random.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace admix::fit {

namespace {

// CDF with its left limits; the beta-binomial's is tabulated once per parameter set.
class Cdf {
 public:
  explicit Cdf(const FamilyParams& p) : p_(p) {
    if (p.family == BoundedFamily::BetaBinomial) table_ = beta_binomial_cdf_table(p.n_trials, p.a, p.b);
  }
  double at(double x) const {
    if (table_.empty()) return family_cdf(p_, x);
    if (x < 0.0) return 0.0;
    if (x >= 1.0) return 1.0;
    return table_[index(std::floor(x * p_.n_trials + 1e-9))];
  }
  double left(double x) const {
    if (table_.empty()) return family_cdf_left(p_, x);
    if (x <= 0.0) return 0.0;
    if (x > 1.0) return 1.0;
    const double k = std::ceil(x * p_.n_trials - 1e-9) - 1.0;
    return k < 0.0 ? 0.0 : table_[index(k)];
  }

 private:
  std::size_t index(double k) const {
    return std::min(static_cast<std::size_t>(std::max(k, 0.0)), table_.size() - 1);
  }
  FamilyParams p_;
  std::vector<double> table_;
};

}  // namespace

double ks_distance(const FamilyParams& p, const Sample& s) {
  std::vector<double> x = s.x;
  std::sort(x.begin(), x.end());
  const Cdf cdf(p);
  const auto n = static_cast<double>(x.size());
  double d = 0.0;
  double fn_before = 0.0;  // F_n just below the current distinct value
  for (std::size_t i = 0; i < x.size();) {
    std::size_t j = i;
    while (j < x.size() && x[j] == x[i]) ++j;
    const double fn = static_cast<double>(j) / n;
    // Between the previous and this distinct value F_n = fn_before and F rises to F(x-).
    d = std::max({d, std::abs(fn_before - cdf.left(x[i])), std::abs(fn - cdf.at(x[i]))});
    fn_before = fn;
    i = j;
  }
  return d;
}

GofResult gof_parametric_bootstrap(const FamilyFit& fit, const Sample& s, const GofOptions& options) {
  GofResult res;
  res.statistic = ks_distance(fit.params, s);
  const int b = options.replicates;
  if (b <= 0) return res;
  const int n = static_cast<int>(s.x.size());
  std::vector<double> d(static_cast<std::size_t>(b), std::numeric_limits<double>::quiet_NaN());
  const std::vector<double> ones(static_cast<std::size_t>(n), 1.0);
  const int threads = resolve_threads(options.threads);
#pragma omp parallel for schedule(static) num_threads(threads)
  for (int r = 0; r < b; ++r) {
    CounterStream rng(options.seed, options.stream, static_cast<std::uint64_t>(r));
    FamilyParams truth = fit.params;
    truth.n_trials = s.n_trials;
    Sample synthetic = draw_sample(truth, n, rng);
    prepare_logs(synthetic);
    const FamilyFit refit = fit_family(fit.params.family, synthetic, ones, false);
    if (refit.admissible && refit.converged) d[static_cast<std::size_t>(r)] = ks_distance(refit.params, synthetic);
  }
  int exceed = 0;
  for (double v : d) {
    if (std::isnan(v)) continue;
    ++res.replicates_used;
    if (v >= res.statistic) ++exceed;
  }
  res.p_value = (1.0 + exceed) / (1.0 + res.replicates_used);
  return res;
}

FamilyComparison compare_families(const Sample& s, const std::vector<BoundedFamily>& candidates,
                                  const GofOptions& gof) {
  FamilyComparison c;
  c.fits.resize(kFamilyCount);
  c.gof.resize(kFamilyCount);
  const std::vector<double> ones(s.x.size(), 1.0);
  double best_aic = std::numeric_limits<double>::infinity();
  for (int f = 0; f < kFamilyCount; ++f) {
    c.fits[static_cast<std::size_t>(f)].params.family = static_cast<BoundedFamily>(f);
    c.fits[static_cast<std::size_t>(f)].aic = std::numeric_limits<double>::infinity();
    c.fits[static_cast<std::size_t>(f)].reason = "not a candidate";
  }
  for (BoundedFamily family : candidates) {
    const auto f = static_cast<std::size_t>(family);
    c.fits[f] = fit_family(family, s, ones, true);
    const FamilyFit& fit = c.fits[f];
    if (!fit.admissible) continue;
    if (gof.replicates > 0) {
      GofOptions g = gof;
      g.stream = mix64(gof.stream ^ (0x100ull + f));
      c.gof[f] = gof_parametric_bootstrap(fit, s, g);
    } else {
      c.gof[f].statistic = ks_distance(fit.params, s);
      c.gof[f].p_value = std::numeric_limits<double>::quiet_NaN();
    }
    if (fit.aic < best_aic) {
      best_aic = fit.aic;
      c.best = family;
      c.any_admissible = true;
    }
  }
  return c;
}

}  // namespace admix::fit

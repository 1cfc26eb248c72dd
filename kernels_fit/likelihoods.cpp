// SPDX-License-Identifier: MIT
// Likelihoods, moments, CDFs and inversion samplers of the bounded families (see likelihoods.hpp).
// Beta-binomial moments: Var(K/n) = a b (a + b + n) / (n (a + b)^2 (a + b + 1)) (Johnson, Kemp and
// Kotz, Univariate Discrete Distributions, 3rd ed., §6.7.2). Zero/one-inflated Beta moments from
// the mixture: E X = p1 + (1 - p0 - p1) mu, E X^2 = p1 + (1 - p0 - p1) (var_B + mu^2).
#include "kernels_fit/likelihoods.hpp"

#include "kernels_fit/math.hpp"
#include "kernels_fit/random.hpp"


#include <algorithm>
#include <cmath>
#include <limits>

namespace admix::fit {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

using math::lbeta;

double beta_log_density(double a, double b, double x) {
  return (a - 1.0) * std::log(x) + (b - 1.0) * std::log1p(-x) - lbeta(a, b);
}

double beta_mean(double a, double b) { return a / (a + b); }
double beta_var(double a, double b) {
  const double s = a + b;
  return a * b / (s * s * (s + 1.0));
}

// Inverse Beta CDF kept strictly inside (0, 1), so that a drawn value never breaks a Beta refit.
double beta_quantile(double a, double b, double u) {
  const double x = math::ibeta_inv(a, b, u);
  return std::clamp(x, 1e-300, 1.0 - 0x1.0p-53);
}

}  // namespace

const char* family_name(BoundedFamily family) {
  switch (family) {
    case BoundedFamily::Beta: return "beta";
    case BoundedFamily::BetaBinomial: return "beta_binomial";
    case BoundedFamily::ZeroOneInflatedBeta: return "zero_one_inflated_beta";
  }
  return "unknown";
}

int free_parameter_count(BoundedFamily family) {
  return family == BoundedFamily::ZeroOneInflatedBeta ? 4 : 2;
}

double family_mean(const FamilyParams& p) {
  const double mu = beta_mean(p.a, p.b);
  if (p.family == BoundedFamily::ZeroOneInflatedBeta) return p.p1 + (1.0 - p.p0 - p.p1) * mu;
  return mu;
}

double family_variance(const FamilyParams& p) {
  const double mu = beta_mean(p.a, p.b);
  const double vb = beta_var(p.a, p.b);
  switch (p.family) {
    case BoundedFamily::Beta: return vb;
    case BoundedFamily::BetaBinomial: {
      const double n = p.n_trials;
      const double s = p.a + p.b;
      return p.a * p.b * (s + n) / (n * s * s * (s + 1.0));
    }
    case BoundedFamily::ZeroOneInflatedBeta: {
      const double m = family_mean(p);
      const double second = p.p1 + (1.0 - p.p0 - p.p1) * (vb + mu * mu);
      return second - m * m;
    }
  }
  return 0.0;
}

void prepare_logs(Sample& s) {
  s.log_x.resize(s.x.size());
  s.log_1mx.resize(s.x.size());
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    const bool inside = s.x[i] > 0.0 && s.x[i] < 1.0;
    s.log_x[i] = inside ? std::log(s.x[i]) : 0.0;
    s.log_1mx[i] = inside ? std::log1p(-s.x[i]) : 0.0;
  }
}

EndpointCounts endpoint_counts(const Sample& s, const std::vector<double>& w) {
  EndpointCounts c;
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    if (w[i] == 0.0) continue;
    if (s.x[i] <= 0.0) c.zeros += w[i];
    else if (s.x[i] >= 1.0) c.ones += w[i];
    else c.interior += w[i];
  }
  return c;
}

double log_likelihood(const FamilyParams& p, const Sample& s, const std::vector<double>& w,
                      bool common_scale) {
  const bool counted = s.has_counts();
  const double cell = (common_scale && counted) ? std::log(static_cast<double>(s.n_trials)) : 0.0;
  double ll = 0.0;
  switch (p.family) {
    case BoundedFamily::Beta: {
      const double lb = lbeta(p.a, p.b);
      for (std::size_t i = 0; i < s.x.size(); ++i) {
        if (w[i] == 0.0) continue;
        const double x = s.x[i];
        if (x <= 0.0 || x >= 1.0) return -kInf;
        ll += w[i] * ((p.a - 1.0) * std::log(x) + (p.b - 1.0) * std::log1p(-x) - lb - cell);
      }
      return ll;
    }
    case BoundedFamily::BetaBinomial: {
      if (!counted) return -kInf;
      const double n = s.n_trials;
      const double lb = lbeta(p.a, p.b);
      const double lgn = math::lgamma(n + 1.0);
      for (std::size_t i = 0; i < s.x.size(); ++i) {
        if (w[i] == 0.0) continue;
        const double k = s.k[i];
        const double lchoose = lgn - math::lgamma(k + 1.0) - math::lgamma(n - k + 1.0);
        ll += w[i] * (lchoose + lbeta(k + p.a, n - k + p.b) - lb);
      }
      return ll;
    }
    case BoundedFamily::ZeroOneInflatedBeta: {
      const EndpointCounts c = endpoint_counts(s, w);
      if ((c.zeros > 0.0 && p.p0 <= 0.0) || (c.ones > 0.0 && p.p1 <= 0.0)) return -kInf;
      if (c.zeros > 0.0) ll += c.zeros * std::log(p.p0);
      if (c.ones > 0.0) ll += c.ones * std::log(p.p1);
      const double lrest = std::log1p(-p.p0 - p.p1);
      for (std::size_t i = 0; i < s.x.size(); ++i) {
        const double x = s.x[i];
        if (w[i] == 0.0 || x <= 0.0 || x >= 1.0) continue;
        ll += w[i] * (lrest + beta_log_density(p.a, p.b, x) - cell);
      }
      return ll;
    }
  }
  return -kInf;
}

std::vector<double> beta_binomial_cdf_table(int n_trials, double a, double b) {
  // pmf(k + 1) / pmf(k) = (n - k)(k + a) / ((k + 1)(n - k - 1 + b)), from pmf(0) = B(a, n + b) / B(a, b).
  const double n = n_trials;
  std::vector<double> cdf(static_cast<std::size_t>(n_trials) + 1);
  double log_pmf = lbeta(a, n + b) - lbeta(a, b);
  double acc = 0.0;
  for (int k = 0; k <= n_trials; ++k) {
    acc += std::exp(log_pmf);
    cdf[static_cast<std::size_t>(k)] = std::min(acc, 1.0);
    if (k < n_trials) {
      log_pmf += std::log((n - k) * (k + a)) - std::log((k + 1.0) * (n - k - 1.0 + b));
    }
  }
  cdf.back() = 1.0;
  return cdf;
}

double family_cdf(const FamilyParams& p, double x) {
  if (x < 0.0) return 0.0;
  if (x >= 1.0) return 1.0;
  switch (p.family) {
    case BoundedFamily::Beta: return x <= 0.0 ? 0.0 : math::ibeta(p.a, p.b, x);
    case BoundedFamily::BetaBinomial: {
      const auto table = beta_binomial_cdf_table(p.n_trials, p.a, p.b);
      const auto k = static_cast<std::size_t>(std::floor(x * p.n_trials + 1e-9));
      return table[std::min(k, table.size() - 1)];
    }
    case BoundedFamily::ZeroOneInflatedBeta:
      return p.p0 + (x <= 0.0 ? 0.0 : (1.0 - p.p0 - p.p1) * math::ibeta(p.a, p.b, x));
  }
  return 0.0;
}

double family_cdf_left(const FamilyParams& p, double x) {
  if (x <= 0.0) return 0.0;
  if (x > 1.0) return 1.0;
  switch (p.family) {
    case BoundedFamily::Beta: return x >= 1.0 ? 1.0 : math::ibeta(p.a, p.b, x);
    case BoundedFamily::BetaBinomial: {
      // P(X < x) = P(K <= ceil(x n) - 1).
      const double kc = std::ceil(x * p.n_trials - 1e-9) - 1.0;
      if (kc < 0.0) return 0.0;
      return family_cdf(p, kc / p.n_trials);
    }
    case BoundedFamily::ZeroOneInflatedBeta:
      return x >= 1.0 ? 1.0 - p.p1 : p.p0 + (1.0 - p.p0 - p.p1) * math::ibeta(p.a, p.b, x);
  }
  return 0.0;
}

int beta_binomial_quantile(int n_trials, double a, double b, double u_p, double u_k) {
  const double prob = math::ibeta_inv(a, b, u_p);
  if (prob <= 0.0) return 0;
  if (prob >= 1.0) return n_trials;
  // Smallest k with P(K <= k) >= u_k, P(K <= k) = I_(1-p)(n - k, k + 1); bisection on k.
  int lo = 0;
  int hi = n_trials;
  while (lo < hi) {
    const int mid = lo + (hi - lo) / 2;
    const double cdf = math::ibeta(static_cast<double>(n_trials - mid), mid + 1.0, 1.0 - prob);
    if (cdf >= u_k) hi = mid;
    else lo = mid + 1;
  }
  return lo;
}

Sample draw_sample(const FamilyParams& p, int n, CounterStream& rng) {
  Sample s;
  s.x.resize(static_cast<std::size_t>(n));
  if (p.family == BoundedFamily::BetaBinomial) {
    s.n_trials = p.n_trials;
    s.k.resize(static_cast<std::size_t>(n));
  }
  // All draws share one parameter set: the beta-binomial is inverted on its tabulated CDF
  // (O(log n) per draw) instead of through a Beta and a binomial quantile.
  std::vector<double> table;
  if (p.family == BoundedFamily::BetaBinomial) table = beta_binomial_cdf_table(p.n_trials, p.a, p.b);
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    const double u1 = rng.uniform();
    const double u2 = rng.uniform();
    switch (p.family) {
      case BoundedFamily::Beta: s.x[i] = beta_quantile(p.a, p.b, u1); break;
      case BoundedFamily::BetaBinomial:
        s.k[i] = static_cast<int>(std::min<std::ptrdiff_t>(
            std::lower_bound(table.begin(), table.end(), u1) - table.begin(), p.n_trials));
        s.x[i] = static_cast<double>(s.k[i]) / p.n_trials;
        break;
      case BoundedFamily::ZeroOneInflatedBeta:
        if (u1 < p.p0) s.x[i] = 0.0;
        else if (u1 < p.p0 + p.p1) s.x[i] = 1.0;
        else s.x[i] = beta_quantile(p.a, p.b, u2);
        break;
    }
  }
  return s;
}

}  // namespace admix::fit

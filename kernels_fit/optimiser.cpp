// SPDX-License-Identifier: MIT
// Bounded damped-Newton optimiser and the family MLEs (see optimiser.hpp).
// Beta score in (a, b): mean log x - psi(a) + psi(a + b), mean log(1 - x) - psi(b) + psi(a + b);
// beta-binomial score: sum [psi(k + a) - psi(n + a + b)] - psi(a) + psi(a + b) and the same in b
// with n - k (Griffiths 1973, Biometrics 29:637). Hessians from trigamma; the chain rule to
// u = log a adds the score on the diagonal: d2l/du2 = a^2 d2l/da2 + a dl/da.
#include "kernels_fit/optimiser.hpp"

#include "kernels_fit/math.hpp"


#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

namespace admix::fit {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

using math::digamma;
using math::trigamma;

bool finite_all(const Eigen::VectorXd& v) { return v.allFinite(); }

}  // namespace

OptimiserResult minimise_bounded(const Objective& f, Eigen::VectorXd u0, const Eigen::VectorXd& lower,
                                 const Eigen::VectorXd& upper, const OptimiserOptions& options) {
  const Eigen::Index n = u0.size();
  OptimiserResult r;
  r.u = u0.cwiseMax(lower).cwiseMin(upper);
  Eigen::VectorXd g(n);
  Eigen::MatrixXd h(n, n);
  r.value = f(r.u, &g, &h);
  if (!std::isfinite(r.value) || !finite_all(g)) return r;
  // Largest gradient component over the variables not held at a bound.
  auto free_norm = [&](const Eigen::VectorXd& grad, const Eigen::VectorXd& u) {
    double m = 0.0;
    for (Eigen::Index i = 0; i < n; ++i) {
      const bool held = (u[i] <= lower[i] && grad[i] > 0.0) || (u[i] >= upper[i] && grad[i] < 0.0);
      if (!held) m = std::max(m, std::abs(grad[i]));
    }
    return m;
  };
  double lambda = 0.0;
  for (r.iterations = 0; r.iterations < options.max_iterations; ++r.iterations) {
    // Variables held at a bound by a gradient pointing outwards are fixed for this step.
    std::vector<Eigen::Index> free;
    for (Eigen::Index i = 0; i < n; ++i) {
      const bool at_low = r.u[i] <= lower[i] && g[i] > 0.0;
      const bool at_high = r.u[i] >= upper[i] && g[i] < 0.0;
      if (!at_low && !at_high) free.push_back(i);
    }
    double gmax = 0.0;
    for (Eigen::Index i : free) gmax = std::max(gmax, std::abs(g[i]));
    if (free.empty() || gmax < options.gradient_tolerance) {
      r.converged = true;
      break;
    }
    const auto m = static_cast<Eigen::Index>(free.size());
    Eigen::MatrixXd hf(m, m);
    Eigen::VectorXd gf(m);
    for (Eigen::Index i = 0; i < m; ++i) {
      gf[i] = g[free[static_cast<std::size_t>(i)]];
      for (Eigen::Index j = 0; j < m; ++j) hf(i, j) = h(free[static_cast<std::size_t>(i)], free[static_cast<std::size_t>(j)]);
    }
    const double scale = std::max(1e-12, hf.diagonal().cwiseAbs().maxCoeff());
    bool accepted = false;
    for (int attempt = 0; attempt < 60 && !accepted; ++attempt) {
      Eigen::MatrixXd damped = hf;
      damped.diagonal().array() += lambda;
      Eigen::LLT<Eigen::MatrixXd> llt(damped);
      if (llt.info() != Eigen::Success) {
        lambda = std::max(4.0 * lambda, 1e-6 * scale);
        continue;
      }
      const Eigen::VectorXd df = llt.solve(-gf);
      Eigen::VectorXd trial = r.u;
      for (Eigen::Index i = 0; i < m; ++i) trial[free[static_cast<std::size_t>(i)]] += df[i];
      trial = trial.cwiseMax(lower).cwiseMin(upper);
      const double step = (trial - r.u).cwiseAbs().maxCoeff();
      Eigen::VectorXd gt(n);
      Eigen::MatrixXd ht(n, n);
      const double ft = f(trial, &gt, &ht);
      // Near the optimum the decrease of f falls below its rounding noise (sums of log-gamma
      // terms of size |f|) while the gradient is still accurate: there a step is also accepted
      // when f stays within the noise and the gradient shrinks, so Newton keeps converging.
      const double noise = 1e-13 * std::max(1.0, std::abs(r.value));
      const bool better = std::isfinite(ft) && finite_all(gt) &&
                          (ft <= r.value || (ft <= r.value + noise && free_norm(gt, trial) < free_norm(g, r.u)));
      if (better) {
        r.u = trial;
        r.value = ft;
        g = gt;
        h = ht;
        lambda /= 4.0;
        accepted = true;
        if (step < options.step_tolerance) {
          // No further progress possible in floating point: converged if the gradient agrees.
          r.converged = free_norm(g, r.u) < 1e-6;
          r.at_bound = ((r.u - lower).array() <= 0.0).any() || ((upper - r.u).array() <= 0.0).any();
          return r;
        }
      } else {
        lambda = std::max(4.0 * lambda, 1e-6 * scale);
      }
    }
    if (!accepted) {
      // No step improves f or the gradient within rounding: the point is as good as double
      // precision allows if the gradient is already tiny.
      r.converged = free_norm(g, r.u) < 1e-7;
      break;
    }
  }
  r.at_bound = ((r.u - lower).array() <= 0.0).any() || ((upper - r.u).array() <= 0.0).any();
  return r;
}

namespace {

// Weighted sufficient statistics of the Beta part: W, mean log x, mean log(1 - x) over interior x.
struct BetaStats {
  double weight = 0.0;
  double mean_log_x = 0.0;
  double mean_log_1mx = 0.0;
  double mean = 0.0;
  double variance = 0.0;
  int distinct = 0;
};

BetaStats beta_stats(const Sample& s, const std::vector<double>& w) {
  BetaStats st;
  double sx = 0.0;
  double sxx = 0.0;
  double first = -1.0;
  const bool logs = s.has_logs();
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    const double x = s.x[i];
    if (w[i] == 0.0 || x <= 0.0 || x >= 1.0) continue;
    st.weight += w[i];
    st.mean_log_x += w[i] * (logs ? s.log_x[i] : std::log(x));
    st.mean_log_1mx += w[i] * (logs ? s.log_1mx[i] : std::log1p(-x));
    sx += w[i] * x;
    sxx += w[i] * x * x;
    if (st.distinct == 0) {
      first = x;
      st.distinct = 1;
    } else if (st.distinct == 1 && x != first) {
      st.distinct = 2;
    }
  }
  if (st.weight > 0.0) {
    st.mean_log_x /= st.weight;
    st.mean_log_1mx /= st.weight;
    st.mean = sx / st.weight;
    st.variance = std::max(0.0, sxx / st.weight - st.mean * st.mean);
  }
  return st;
}

// Method-of-moments start: precision phi = mu (1 - mu) / var - 1.
Eigen::VectorXd moment_start(double mean, double variance) {
  const double mu = std::clamp(mean, 0.01, 0.99);
  double phi = variance > 0.0 ? mu * (1.0 - mu) / variance - 1.0 : 10.0;
  phi = std::clamp(phi, 0.05, 1e4);
  Eigen::VectorXd u(2);
  u << std::log(std::clamp(mu * phi, kShapeMin, kShapeMax)), std::log(std::clamp((1.0 - mu) * phi, kShapeMin, kShapeMax));
  return u;
}

OptimiserResult fit_beta_part(const BetaStats& st) {
  const double s1 = st.mean_log_x;
  const double s2 = st.mean_log_1mx;
  Objective f = [s1, s2](const Eigen::VectorXd& u, Eigen::VectorXd* g, Eigen::MatrixXd* h) {
    const double a = std::exp(u[0]);
    const double b = std::exp(u[1]);
    const double lb = math::lgamma(a) + math::lgamma(b) - math::lgamma(a + b);
    const double value = -((a - 1.0) * s1 + (b - 1.0) * s2 - lb);
    if (g != nullptr) {
      const double pab = digamma(a + b);
      const double ga = s1 - digamma(a) + pab;
      const double gb = s2 - digamma(b) + pab;
      (*g) << -a * ga, -b * gb;
      if (h != nullptr) {
        const double tab = trigamma(a + b);
        const double haa = -trigamma(a) + tab;
        const double hbb = -trigamma(b) + tab;
        (*h) << -(a * a * haa + a * ga), -(a * b * tab), -(a * b * tab), -(b * b * hbb + b * gb);
      }
    }
    return value;
  };
  const Eigen::VectorXd lo = Eigen::VectorXd::Constant(2, std::log(kShapeMin));
  const Eigen::VectorXd hi = Eigen::VectorXd::Constant(2, std::log(kShapeMax));
  return minimise_bounded(f, moment_start(st.mean, st.variance), lo, hi);
}

// Observed information of the Beta part in (a, b), total weight W.
Eigen::Matrix2d beta_information(double a, double b, double weight) {
  const double tab = trigamma(a + b);
  Eigen::Matrix2d info;
  info << trigamma(a) - tab, -tab, -tab, trigamma(b) - tab;
  return weight * info;
}

}  // namespace

FamilyFit fit_family(BoundedFamily family, const Sample& s, const std::vector<double>& w,
                     bool with_covariance) {
  FamilyFit fit;
  fit.params.family = family;
  fit.params.n_trials = s.n_trials;
  const EndpointCounts ends = endpoint_counts(s, w);
  const double total = ends.zeros + ends.ones + ends.interior;
  if (total <= 0.0) {
    fit.reason = "no observations";
    return fit;
  }
  const int k = free_parameter_count(family);

  if (family == BoundedFamily::BetaBinomial) {
    if (!s.has_counts()) {
      fit.reason = "no counts (primaries per agglomerate unknown)";
      return fit;
    }
    // Aggregate the weights on the distinct counts: the likelihood costs O(distinct counts).
    std::map<int, double> by_count;
    double sx = 0.0;
    double sxx = 0.0;
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (w[i] == 0.0) continue;
      by_count[s.k[i]] += w[i];
      sx += w[i] * s.x[i];
      sxx += w[i] * s.x[i] * s.x[i];
    }
    if (by_count.size() < 2) {
      fit.reason = "all counts identical";
      return fit;
    }
    std::vector<double> kk;
    std::vector<double> ww;
    for (const auto& [count, weight] : by_count) {
      kk.push_back(count);
      ww.push_back(weight / total);
    }
    const double n = s.n_trials;
    Objective f = [&kk, &ww, n](const Eigen::VectorXd& u, Eigen::VectorXd* g, Eigen::MatrixXd* h) {
      const double a = std::exp(u[0]);
      const double b = std::exp(u[1]);
      const double lnab = math::lgamma(n + a + b);
      double value = math::lgamma(a) + math::lgamma(b) - math::lgamma(a + b);
      double ga = 0.0, gb = 0.0, haa = 0.0, hbb = 0.0;
      for (std::size_t j = 0; j < kk.size(); ++j) {
        value -= ww[j] * (math::lgamma(kk[j] + a) + math::lgamma(n - kk[j] + b) - lnab);
        if (g != nullptr) {
          ga += ww[j] * digamma(kk[j] + a);
          gb += ww[j] * digamma(n - kk[j] + b);
          if (h != nullptr) {
            haa += ww[j] * trigamma(kk[j] + a);
            hbb += ww[j] * trigamma(n - kk[j] + b);
          }
        }
      }
      if (g != nullptr) {
        const double common = digamma(a + b) - digamma(n + a + b);
        ga += common - digamma(a);
        gb += common - digamma(b);
        (*g) << -a * ga, -b * gb;
        if (h != nullptr) {
          const double tcommon = trigamma(a + b) - trigamma(n + a + b);
          haa += tcommon - trigamma(a);
          hbb += tcommon - trigamma(b);
          (*h) << -(a * a * haa + a * ga), -(a * b * tcommon), -(a * b * tcommon), -(b * b * hbb + b * gb);
        }
      }
      return value;
    };
    // Moment start for the beta-binomial: Var(K/n) = mu (1 - mu) (1 + (n - 1) rho) / n.
    const double mean = sx / total;
    const double var = std::max(0.0, sxx / total - mean * mean);
    const double mu = std::clamp(mean, 0.01, 0.99);
    double rho = n > 1.0 ? (var * n / (mu * (1.0 - mu)) - 1.0) / (n - 1.0) : 0.5;
    rho = std::clamp(rho, 1e-4, 0.95);
    const double phi = 1.0 / rho - 1.0;
    Eigen::VectorXd u0(2);
    u0 << std::log(std::clamp(mu * phi, kShapeMin, kShapeMax)), std::log(std::clamp((1.0 - mu) * phi, kShapeMin, kShapeMax));
    const Eigen::VectorXd lo = Eigen::VectorXd::Constant(2, std::log(kShapeMin));
    const Eigen::VectorXd hi = Eigen::VectorXd::Constant(2, std::log(kShapeMax));
    const OptimiserResult r = minimise_bounded(f, u0, lo, hi);
    fit.params.a = std::exp(r.u[0]);
    fit.params.b = std::exp(r.u[1]);
    fit.converged = r.converged;
    fit.at_bound = r.at_bound;
    fit.iterations = r.iterations;
    if (with_covariance) {
      Eigen::VectorXd g(2);
      Eigen::MatrixXd h(2, 2);
      f(r.u, &g, &h);
      // Back from u = log a to a: d2l/da2 = (d2l/du2 - a dl/da ... ) / a^2; g is -dl/du.
      const double a = fit.params.a;
      const double b = fit.params.b;
      Eigen::Matrix2d info;
      info << (h(0, 0) - g[0]) / (a * a), h(0, 1) / (a * b), h(1, 0) / (a * b), (h(1, 1) - g[1]) / (b * b);
      fit.covariance = (total * info).inverse();
    }
  } else {
    const BetaStats st = beta_stats(s, w);
    if (family == BoundedFamily::Beta && (ends.zeros > 0.0 || ends.ones > 0.0)) {
      fit.reason = "exact 0 or 1 in the sample (a Beta density vanishes or diverges there)";
      return fit;
    }
    if (st.distinct < 2 || st.variance <= 0.0) {
      fit.reason = "fewer than two distinct values strictly inside (0, 1)";
      return fit;
    }
    const OptimiserResult r = fit_beta_part(st);
    fit.params.a = std::exp(r.u[0]);
    fit.params.b = std::exp(r.u[1]);
    fit.converged = r.converged;
    fit.at_bound = r.at_bound;
    fit.iterations = r.iterations;
    if (family == BoundedFamily::ZeroOneInflatedBeta) {
      fit.params.p0 = ends.zeros / total;
      fit.params.p1 = ends.ones / total;
    }
    if (with_covariance) {
      const Eigen::Matrix2d cov_ab = beta_information(fit.params.a, fit.params.b, st.weight).inverse();
      if (family == BoundedFamily::Beta) {
        fit.covariance = cov_ab;
      } else {
        // Multinomial block for (p0, p1), independent of the Beta part given the counts.
        const double p0 = fit.params.p0;
        const double p1 = fit.params.p1;
        fit.covariance = Eigen::MatrixXd::Zero(4, 4);
        fit.covariance(0, 0) = p0 * (1.0 - p0) / total;
        fit.covariance(1, 1) = p1 * (1.0 - p1) / total;
        fit.covariance(0, 1) = fit.covariance(1, 0) = -p0 * p1 / total;
        fit.covariance.block<2, 2>(2, 2) = cov_ab;
      }
    }
  }
  if (!with_covariance) {
    // Refits inside a bootstrap need the parameters only; the optimiser kept them finite.
    fit.admissible = true;
    return fit;
  }
  fit.log_likelihood = log_likelihood(fit.params, s, w, false);
  fit.log_likelihood_common = log_likelihood(fit.params, s, w, true);
  fit.admissible = std::isfinite(fit.log_likelihood);
  if (!fit.admissible) fit.reason = "likelihood is zero at the optimum";
  fit.aic = fit.admissible ? 2.0 * k - 2.0 * fit.log_likelihood_common : kInf;
  return fit;
}

}  // namespace admix::fit

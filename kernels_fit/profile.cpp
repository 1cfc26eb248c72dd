// SPDX-License-Identifier: MIT
// Profile-likelihood intervals of the shape parameters (see profile.hpp for the method and the
// references).
#include "kernels_fit/profile.hpp"

#include "kernels_fit/math.hpp"
#include "kernels_fit/optimiser.hpp"

#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/tools/minima.hpp>
#include <boost/math/tools/roots.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <utility>
#include <vector>

namespace admix::fit {

namespace {

const double kLogMin = std::log(kShapeMin);
const double kLogMax = std::log(kShapeMax);

// The part of the log-likelihood that depends on (a, b), from sufficient statistics, so that one
// evaluation costs a few lgamma calls (Beta and the Beta part of the inflated family) or one per
// distinct count (beta-binomial). Terms free of (a, b) (binomial coefficients, the inflation
// probabilities) cancel in the likelihood ratio.
struct ShapeLikelihood {
  BoundedFamily family = BoundedFamily::Beta;
  double interior = 0.0;  // weight of the points strictly inside (0, 1)
  double sum_log_x = 0.0;
  double sum_log_1mx = 0.0;
  double n_trials = 0.0;
  std::vector<double> counts;   // distinct counts k (beta-binomial)
  std::vector<double> weights;  // their multiplicities

  ShapeLikelihood(BoundedFamily f, const Sample& s) : family(f) {
    if (f == BoundedFamily::BetaBinomial) {
      n_trials = s.n_trials;
      std::map<int, double> by_count;
      for (int k : s.k) by_count[k] += 1.0;
      for (const auto& [k, m] : by_count) {
        counts.push_back(k);
        weights.push_back(m);
        interior += m;
      }
      return;
    }
    for (double x : s.x) {
      if (x <= 0.0 || x >= 1.0) continue;
      interior += 1.0;
      sum_log_x += std::log(x);
      sum_log_1mx += std::log1p(-x);
    }
  }

  double operator()(double a, double b) const {
    const double lb = math::lbeta(a, b);
    if (family != BoundedFamily::BetaBinomial) return (a - 1.0) * sum_log_x + (b - 1.0) * sum_log_1mx - interior * lb;
    double l = -interior * lb;
    for (std::size_t j = 0; j < counts.size(); ++j) l += weights[j] * math::lbeta(counts[j] + a, n_trials - counts[j] + b);
    return l;
  }
};

// TOMS 748 on a bracket found by stepping out from the MLE. The statistic is evaluated through
// nested maximisations, so rounding can make it non-monotonic near the ends; a bracket Boost
// rejects is reported as no interval (the caller falls back to another method), not as a failed fit.
template <class F>
std::optional<std::pair<double, double>> solve_bracketed(F f, double lo, double hi,
                                                         boost::math::tools::eps_tolerance<double> tol,
                                                         std::uintmax_t& iterations) {
  try {
    return boost::math::tools::toms748_solve(f, lo, hi, tol, iterations);
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

// One end of a likelihood-ratio interval: step out from the estimate `hat` towards `limit` by h,
// 1.6 h, 1.6^2 h, ... until the statistic `excess` (< 0 at hat) reaches 0, then TOMS 748 on the
// last step. at_limit: it stayed below 0 up to the limit; ok = false: no interval (a NaN, or a
// bracket the solver rejects).
struct IntervalEnd {
  bool ok = false;
  bool at_limit = false;
  double value = 0.0;
};
template <class F>
IntervalEnd interval_end(F excess, double hat, double limit, double h, int max_steps) {
  const double dir = limit < hat ? -1.0 : 1.0;
  double inner = hat;
  double outer = hat;
  for (int k = 0; k < max_steps; ++k) {
    inner = outer;
    outer = hat + dir * h;
    if (dir * (outer - limit) >= 0.0) outer = limit;
    const double f_outer = excess(outer);
    if (std::isnan(f_outer)) return {};
    if (f_outer >= 0.0) {
      auto tol = boost::math::tools::eps_tolerance<double>(40);
      std::uintmax_t iterations = 100;
      const auto root = solve_bracketed(excess, std::min(inner, outer), std::max(inner, outer), tol, iterations);
      if (!root) return {};
      const double end = 0.5 * (root->first + root->second);
      return {std::isfinite(end), false, end};
    }
    if (outer == limit) break;
    h *= 1.6;
  }
  return {true, true, limit};
}

// Minimum of f on [lo, hi]: a grid scan finds the best cell, then Brent refines it within its two
// neighbouring cells. Brent alone on the whole range can stop far from a sharply peaked optimum
// (a tight sample, precision ~ 200, profiled over the mean on (0, 1) gave a profile 240 log units
// below the maximum), which then broke the interval's bracket.
template <class F>
double bracketed_minimum(F f, double lo, double hi) {
  constexpr int kCells = 64;
  const double h = (hi - lo) / kCells;
  int best = 0;
  double f_best = f(lo);
  for (int i = 1; i <= kCells; ++i) {
    const double v = f(lo + h * i);
    if (v < f_best) {
      f_best = v;
      best = i;
    }
  }
  const double a = lo + h * std::max(0, best - 1);
  const double b = lo + h * std::min(kCells, best + 1);
  // Half the mantissa bits: Brent's best; the profile is then accurate to round-off.
  std::uintmax_t iterations = 200;
  const auto r = boost::math::tools::brent_find_minima(f, a, b, std::numeric_limits<double>::digits / 2, iterations);
  return std::min(r.second, f_best);
}

// Log-likelihood with the parameter `which` fixed at exp(t) and the other maximised (over its
// logarithm on the whole shape range: bracketed_minimum).
double profile_log_likelihood(const ShapeLikelihood& ll, int which, double t) {
  const double fixed = std::exp(t);
  auto negative = [&](double v) {
    const double free = std::exp(v);
    const double l = which == 0 ? ll(fixed, free) : ll(free, fixed);
    return std::isfinite(l) ? -l : std::numeric_limits<double>::max();
  };
  return -bracketed_minimum(negative, kLogMin, kLogMax);
}

}  // namespace

ProfileInterval profile_shape_interval(const FamilyParams& mle, const Sample& s, int which, double confidence,
                                       double se_log) {
  ProfileInterval out;
  const ShapeLikelihood ll(mle.family, s);
  if (ll.interior <= 0.0) return out;
  const double t_hat = std::log(which == 0 ? mle.a : mle.b);
  const double critical = boost::math::quantile(boost::math::chi_squared_distribution<double>(1.0), confidence);
  // The maximum as the profile finds it (at least the MLE's likelihood), so the statistic is >= 0.
  const double l_max = std::max(ll(mle.a, mle.b), profile_log_likelihood(ll, which, t_hat));
  if (!std::isfinite(l_max)) return out;
  auto excess = [&](double t) {
    return 2.0 * (l_max - profile_log_likelihood(ll, which, t)) - critical;
  };
  // The statistic must start below the critical value at the MLE; otherwise the profile
  // maximisation went astray (a flat or multimodal likelihood) and the caller uses another method.
  if (!(excess(t_hat) < 0.0)) return out;
  double step = std::isfinite(se_log) && se_log > 0.0 ? std::clamp(se_log, 0.02, 2.0) : 0.5;
  double ends[2] = {0.0, 0.0};
  for (int side = 0; side < 2; ++side) {
    // Within the critical drop up to the shape range: the end is that bound.
    const IntervalEnd e = interval_end(excess, t_hat, side == 0 ? kLogMin : kLogMax, step, 60);
    if (!e.ok) return out;
    ends[side] = e.value;
  }
  out.interval = {std::exp(ends[0]), std::exp(ends[1])};
  out.ok = true;
  return out;
}

namespace {

// Profile over one free coordinate v in [lo, hi] of the shapes (a, b) = shapes(theta, v).
template <class Shapes>
double profile_over(const ShapeLikelihood& ll, const Shapes& shapes, double theta, double lo, double hi) {
  auto negative = [&](double v) {
    const auto [a, b] = shapes(theta, v);
    const double l = a > 0.0 && b > 0.0 ? ll(a, b) : -std::numeric_limits<double>::infinity();
    return std::isfinite(l) ? -l : std::numeric_limits<double>::max();
  };
  return -bracketed_minimum(negative, lo, hi);
}

}  // namespace

ProfileInterval profile_moment_interval(const FamilyParams& mle, const Sample& s, int which, double confidence) {
  ProfileInterval out;
  if (mle.family != BoundedFamily::Beta) return out;
  const ShapeLikelihood ll(mle.family, s);
  if (ll.interior <= 0.0) return out;
  const double critical = boost::math::quantile(boost::math::chi_squared_distribution<double>(1.0), confidence);
  const double phi_hat = mle.a + mle.b;
  const double mu_hat = mle.a / phi_hat;
  const double var_hat = mu_hat * (1.0 - mu_hat) / (1.0 + phi_hat);
  // Mean: theta = logit mu, free v = log phi. Variance: theta = log var, free v = mu, with
  // phi = mu (1 - mu) / var - 1 > 0, i.e. mu(1 - mu) > var.
  auto shapes = [which](double theta, double v) {
    if (which == 0) {
      const double mu = 1.0 / (1.0 + std::exp(-theta));
      const double phi = std::exp(v);
      return std::pair<double, double>{mu * phi, (1.0 - mu) * phi};
    }
    const double var = std::exp(theta);
    const double phi = v * (1.0 - v) / var - 1.0;
    return std::pair<double, double>{v * phi, (1.0 - v) * phi};
  };
  auto range = [which](double theta) {
    if (which == 0) return std::pair<double, double>{std::log(2.0 * kShapeMin), std::log(2.0 * kShapeMax)};
    const double root = std::sqrt(std::max(0.0, 1.0 - 4.0 * std::exp(theta)));
    const double pad = 1e-9;
    return std::pair<double, double>{0.5 * (1.0 - root) + pad, 0.5 * (1.0 + root) - pad};
  };
  auto profile = [&](double theta) {
    const auto [lo, hi] = range(theta);
    return lo < hi ? profile_over(ll, shapes, theta, lo, hi) : -std::numeric_limits<double>::infinity();
  };
  const double theta_hat = which == 0 ? std::log(mu_hat / (1.0 - mu_hat)) : std::log(var_hat);
  const double theta_min = which == 0 ? -40.0 : std::log(1e-14);
  const double theta_max = which == 0 ? 40.0 : std::log(0.25) - 1e-9;
  const double l_max = std::max(ll(mle.a, mle.b), profile(theta_hat));
  if (!std::isfinite(l_max)) return out;
  auto excess = [&](double th) {
    const double l = profile(th);
    return std::isfinite(l) ? 2.0 * (l_max - l) - critical : 1e300;
  };
  if (!(excess(theta_hat) < 0.0)) return out;
  double ends[2] = {0.0, 0.0};
  for (int side = 0; side < 2; ++side) {
    const IntervalEnd e = interval_end(excess, theta_hat, side == 0 ? theta_min : theta_max, 0.05, 80);
    if (!e.ok || e.at_limit) return out;
    ends[side] = e.value;
  }
  if (which == 0) {
    out.interval = {1.0 / (1.0 + std::exp(-ends[0])), 1.0 / (1.0 + std::exp(-ends[1]))};
  } else {
    out.interval = {std::exp(ends[0]), std::exp(ends[1])};
  }
  out.ok = std::isfinite(out.interval.low) && std::isfinite(out.interval.high);
  return out;
}

}  // namespace admix::fit

// SPDX-License-Identifier: MIT
// BCa bootstrap (see bootstrap.hpp for the formulas and references).
#include "kernels_fit/bootstrap.hpp"

#include "kernels_fit/random.hpp"

#include <boost/math/distributions/normal.hpp>

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace admix::fit {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double phi_inv(double p) { return boost::math::quantile(boost::math::normal_distribution<double>(), p); }
double phi(double z) { return boost::math::cdf(boost::math::normal_distribution<double>(), z); }

}  // namespace

int resolve_threads(int threads) { return threads > 0 ? threads : omp_get_max_threads(); }

double sorted_quantile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return kNaN;
  const double pos = std::clamp(q, 0.0, 1.0) * static_cast<double>(sorted.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  const double f = pos - static_cast<double>(lo);
  return sorted[lo] + f * (sorted[hi] - sorted[lo]);
}

BootstrapResult bca_bootstrap(int n, int p, const Statistic& statistic, const BootstrapOptions& options) {
  if (n <= 0) throw std::runtime_error("bootstrap of an empty sample");
  BootstrapResult res;
  res.estimate.resize(p);
  const std::vector<double> ones(static_cast<std::size_t>(n), 1.0);
  if (!statistic(ones, res.estimate)) throw std::runtime_error("the estimate fails on the full sample");

  const int b = std::max(options.replicates, 1);
  res.replicates = Eigen::MatrixXd::Constant(b, p, kNaN);
  const int threads = resolve_threads(options.threads);
#pragma omp parallel for schedule(static) num_threads(threads)
  for (int r = 0; r < b; ++r) {
    CounterStream rng(options.seed, options.stream, static_cast<std::uint64_t>(r));
    std::vector<double> w(static_cast<std::size_t>(n), 0.0);
    for (int i = 0; i < n; ++i) w[rng.below(static_cast<std::uint64_t>(n))] += 1.0;
    Eigen::VectorXd out(p);
    if (statistic(w, out) && out.allFinite()) res.replicates.row(r) = out.transpose();
  }

  // Grouped jackknife (delete one block of observations i with i mod m == j) for the acceleration.
  const int m = std::min(n, std::max(2, options.jackknife_max_blocks));
  Eigen::MatrixXd jack = Eigen::MatrixXd::Constant(m, p, kNaN);
#pragma omp parallel for schedule(static) num_threads(threads)
  for (int j = 0; j < m; ++j) {
    std::vector<double> w(static_cast<std::size_t>(n), 1.0);
    for (int i = j; i < n; i += m) w[static_cast<std::size_t>(i)] = 0.0;
    Eigen::VectorXd out(p);
    if (statistic(w, out) && out.allFinite()) jack.row(j) = out.transpose();
  }

  for (int r = 0; r < b; ++r) {
    if (!res.replicates.row(r).allFinite()) ++res.failures;
  }
  res.intervals.resize(static_cast<std::size_t>(p));
  res.standard_error = Eigen::VectorXd::Constant(p, kNaN);
  res.bias_correction = Eigen::VectorXd::Zero(p);
  res.acceleration = Eigen::VectorXd::Zero(p);
  const double level = options.confidence;
  const double z_lo = phi_inv((1.0 - level) / 2.0);
  const double z_hi = phi_inv((1.0 + level) / 2.0);
  for (int q = 0; q < p; ++q) {
    const double theta = res.estimate[q];
    std::vector<double> values;
    values.reserve(static_cast<std::size_t>(b));
    for (int r = 0; r < b; ++r) {
      if (res.replicates.row(r).allFinite()) values.push_back(res.replicates(r, q));
    }
    if (values.size() < 2) {
      res.intervals[static_cast<std::size_t>(q)] = {kNaN, kNaN};
      continue;
    }
    std::sort(values.begin(), values.end());
    const auto count = static_cast<double>(values.size());
    double mean = 0.0;
    for (double v : values) mean += v;
    mean /= count;
    double ss = 0.0;
    for (double v : values) ss += (v - mean) * (v - mean);
    res.standard_error[q] = std::sqrt(ss / (count - 1.0));
    if (values.front() == values.back()) {
      res.intervals[static_cast<std::size_t>(q)] = {values.front(), values.back()};
      continue;
    }
    // Ties with the estimate count half (discrete statistics, e.g. p0 = n0 / n).
    const auto below = static_cast<double>(std::lower_bound(values.begin(), values.end(), theta) - values.begin());
    const auto upto = static_cast<double>(std::upper_bound(values.begin(), values.end(), theta) - values.begin());
    const double frac = std::clamp((below + 0.5 * (upto - below)) / count, 0.5 / count, 1.0 - 0.5 / count);
    const double z0 = phi_inv(frac);
    double num = 0.0;
    double den = 0.0;
    int used = 0;
    double jmean = 0.0;
    for (int j = 0; j < m; ++j) {
      if (std::isfinite(jack(j, q))) {
        jmean += jack(j, q);
        ++used;
      }
    }
    double a = 0.0;
    if (used >= 2) {
      jmean /= used;
      for (int j = 0; j < m; ++j) {
        if (!std::isfinite(jack(j, q))) continue;
        const double d = jmean - jack(j, q);
        num += d * d * d;
        den += d * d;
      }
      if (den > 0.0) a = num / (6.0 * std::pow(den, 1.5));
    }
    res.bias_correction[q] = z0;
    res.acceleration[q] = a;
    auto adjusted = [&](double z) {
      const double s = z0 + z;
      const double d = 1.0 - a * s;
      // Beyond the pole of the BCa map the interval end goes to the extreme order statistic.
      if (d <= 0.0) return z > 0.0 ? 1.0 : 0.0;
      return phi(z0 + s / d);
    };
    res.intervals[static_cast<std::size_t>(q)] = {sorted_quantile(values, adjusted(z_lo)),
                                                  sorted_quantile(values, adjusted(z_hi))};
  }
  return res;
}

}  // namespace admix::fit

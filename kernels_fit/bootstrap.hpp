// SPDX-License-Identifier: MIT
// Nonparametric bootstrap with bias-corrected and accelerated (BCa) intervals (Efron 1987,
// JASA 82:171; Efron and Tibshirani 1993, An Introduction to the Bootstrap, ch. 14):
//   z0 = Phi^-1(#{theta* < theta_hat} / B),
//   a  = sum (theta_bar - theta_(i))^3 / (6 [sum (theta_bar - theta_(i))^2]^(3/2))  (jackknife),
//   interval = empirical quantiles of theta* at Phi(z0 + (z0 + z_q) / (1 - a (z0 + z_q))),
//   q = (1 - level) / 2 and (1 + level) / 2.
// A replicate is a vector of resampling multiplicities, drawn from a counter-based stream keyed by
// (seed, stream) and counter (replicate, draw), so results do not depend on the thread count.
// Large samples use a grouped (delete-block) jackknife for the acceleration.
#pragma once

#include "records/kernel_record.hpp"

#include <Eigen/Dense>

#include <cstdint>
#include <functional>
#include <vector>

namespace admix::fit {

// Statistics of a weighted sample; returns false where the estimate fails (the replicate is
// left out and counted).
using Statistic = std::function<bool(const std::vector<double>& weights, Eigen::VectorXd& out)>;

struct BootstrapOptions {
  int replicates = 999;
  double confidence = 0.95;
  int jackknife_max_blocks = 200;
  std::uint64_t seed = 1;
  std::uint64_t stream = 0;
  int threads = 0;  // 0: OpenMP default
};

struct BootstrapResult {
  Eigen::VectorXd estimate;
  std::vector<records::Interval> intervals;  // one per statistic
  Eigen::VectorXd standard_error;            // standard deviation of the replicates
  Eigen::VectorXd bias_correction;           // z0
  Eigen::VectorXd acceleration;              // a
  Eigen::MatrixXd replicates;                // B x p, NaN rows for failed replicates
  int failures = 0;
};

// `n` observations, `p` statistics. Throws std::runtime_error if the full-sample estimate fails.
BootstrapResult bca_bootstrap(int n, int p, const Statistic& statistic, const BootstrapOptions& options);

// Quantile of sorted values, linear interpolation between order statistics (Hyndman-Fan type 7).
double sorted_quantile(const std::vector<double>& sorted, double q);

int resolve_threads(int threads);

}  // namespace admix::fit

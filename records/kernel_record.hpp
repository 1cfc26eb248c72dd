// SPDX-License-Identifier: MIT
// Breakage and deposition kernels: what kernels_fit produces and pbm_macro consumes
// (DESIGN.md §7, §8). Plain data, no behaviour. Fields may be added (with defaults);
// existing ones keep their meaning.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace admix::records {

// Distribution families for an outcome in [0, 1] (capture ratio, largest-fragment fraction).
enum class BoundedFamily {
  Beta,                // density x^(a-1) (1-x)^(b-1) / B(a, b) on (0, 1)
  BetaBinomial,        // count k of n_trials with p ~ Beta(a, b); fraction = k / n_trials
  ZeroOneInflatedBeta  // P(0) = p0, P(1) = p1, else Beta(a, b)
};

struct Interval {
  double low = 0.0;
  double high = 0.0;
};

// A fitted bounded distribution with its uncertainty.
struct BoundedFit {
  BoundedFamily family = BoundedFamily::Beta;
  double alpha = 1.0;
  double beta = 1.0;
  double p0 = 0.0;      // zero/one inflation (ZeroOneInflatedBeta only)
  double p1 = 0.0;
  int n_trials = 0;     // BetaBinomial only: primaries per agglomerate N_0
  double mean = 0.0;    // of the fraction
  double variance = 0.0;
  Interval alpha_ci, beta_ci, mean_ci, variance_ci;  // bootstrap (BCa) intervals
  double confidence = 0.95;
  std::vector<double> covariance;  // row-major, over the family's free parameters
  double log_likelihood = 0.0;
  double aic = 0.0;
  double gof_p = 1.0;   // parametric-bootstrap goodness-of-fit p-value
  int n_samples = 0;
};

// Sizes of the fragments other than the largest, as fractions x = n / N_0 of the agglomerate.
// Stored as a discrete distribution on bins (edges in x), plus the mean number of such fragments.
struct FragmentSizeFit {
  std::vector<double> bin_edges;    // in (0, 1], ascending
  std::vector<double> probability;  // per bin, sums to 1 when any fragments were seen
  double mean_count = 0.0;          // mean number of secondary fragments per impact
  double mean_mass_fraction = 0.0;  // mean of sum(secondary sizes) / N_0
};

// One condition: a carrier and an impact speed.
struct KernelGroup {
  int carrier_id = 0;
  std::string carrier_name;
  double speed_m_s = 0.0;
  double collision_number = 0.0;
  double gamma_ratio = 1.0;
  std::vector<double> carrier_descriptors;
  int n_primaries = 0;
  BoundedFit capture;
  BoundedFit largest_fragment;
  FragmentSizeFit fragments;
};

// Parameters as smooth functions of the conditions:
// logit(mean) = sum_k c_mean[k] z_k, log(precision) = sum_k c_prec[k] z_k,
// with predictors z = (1, log Delta (or log V), log Gamma ratio, descriptors...).
struct ParameterRegression {
  std::vector<std::string> predictor_names;
  std::vector<double> mean_coefficients;       // logit of the mean
  std::vector<double> precision_coefficients;  // log of a + b
  std::vector<double> covariance;              // row-major over (mean..., precision...)
  double residual_deviance = 0.0;
};

struct KernelSet {
  std::string name;
  BoundedFamily family = BoundedFamily::BetaBinomial;  // family chosen for the set
  std::vector<KernelGroup> groups;
  ParameterRegression capture_model;
  ParameterRegression largest_fragment_model;
  std::vector<std::string> source_files;
  std::vector<std::string> source_hashes;  // one per source file
  std::uint64_t seed = 0;
};

}  // namespace admix::records

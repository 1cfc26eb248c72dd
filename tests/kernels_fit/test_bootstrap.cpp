// SPDX-License-Identifier: MIT
// Interval estimates of the bounded fits: coverage of the 95 % intervals over repeated synthetic
// samples (profile likelihood for a plain Beta's shapes, mean and variance; BCa bootstrap for the
// moments of the other families),
// agreement of the profile interval with the Wald interval where the likelihood is quadratic,
// determinism for a seed, and independence of the thread count.
//
// Sizes chosen for speed: 400 samples of n = 30 and of n = 100 from Beta(2, 5), B = 999 replicates
// each (below about 500 the Monte Carlo error of the interval ends adds to the coverage error), a
// full jackknife (n refits) for the acceleration. Only the coverage matters here, so the GoF is
// off. The binomial standard error of a coverage over 400 samples is 1.1 %.
#include "fit_support.hpp"
#include "kernels_fit/bootstrap.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace admix::fit {
namespace {

struct Coverage {
  double alpha = 0.0, beta = 0.0, mean = 0.0, variance = 0.0;
};

Coverage coverage(int n, int reps, std::uint64_t seed) {
  const FamilyParams truth{BoundedFamily::Beta, 2.0, 5.0, 0.0, 0.0, 0};
  const double true_mean = family_mean(truth);
  const double true_var = family_variance(truth);
  FitOptions o;
  o.families = {BoundedFamily::Beta};
  o.bootstrap_replicates = 999;
  o.gof_replicates = 0;
  int ca = 0, cb = 0, cm = 0, cv = 0;
  for (int r = 0; r < reps; ++r) {
    const Sample s = testing::synthetic_sample(truth, n, seed, static_cast<std::uint64_t>(r));
    const records::BoundedFit f = fit_bounded(s, BoundedFamily::Beta, o, static_cast<std::uint64_t>(r));
    ca += f.alpha_ci.low <= 2.0 && 2.0 <= f.alpha_ci.high;
    cb += f.beta_ci.low <= 5.0 && 5.0 <= f.beta_ci.high;
    cm += f.mean_ci.low <= true_mean && true_mean <= f.mean_ci.high;
    cv += f.variance_ci.low <= true_var && true_var <= f.variance_ci.high;
  }
  const double d = reps;
  const Coverage c{ca / d, cb / d, cm / d, cv / d};
  std::printf("coverage over %d samples of n = %d: alpha %.4f, beta %.4f, mean %.4f, variance %.4f\n", reps, n,
              c.alpha, c.beta, c.mean, c.variance);
  return c;
}

TEST(Bootstrap, CoverageOfNinetyFivePercentIntervalsAtThirtyImpacts) {
  // The shape a of a Beta MLE from 30 points is skewed and biased upwards (Cordeiro et al. 1997,
  // J. Stat. Comput. Simul. 58:21); BCa covered it only 90 % here, the profile-likelihood
  // interval keeps the nominal level. BCa also gave the variance only 90-92 % (two seeds).
  const Coverage c = coverage(30, 400, 2024);
  for (double v : {c.alpha, c.beta, c.mean, c.variance}) {
    EXPECT_GE(v, 0.91);
    EXPECT_LE(v, 0.98);
  }
}

TEST(Bootstrap, CoverageOfNinetyFivePercentIntervalsAtHundredImpacts) {
  const Coverage c = coverage(100, 400, 2025);
  for (double v : {c.alpha, c.beta, c.mean, c.variance}) {
    EXPECT_GE(v, 0.91);
    EXPECT_LE(v, 0.98);
  }
}

TEST(Bootstrap, IntervalOfTheMeanShrinksLikeOneOverRootN) {
  // Width ratio between n = 3000 and n = 30 near sqrt(30 / 3000) = 0.1.
  const FamilyParams truth{BoundedFamily::Beta, 2.0, 5.0, 0.0, 0.0, 0};
  FitOptions o;
  o.families = {BoundedFamily::Beta};
  o.bootstrap_replicates = 499;
  o.gof_replicates = 0;
  const records::BoundedFit small = fit_bounded(testing::synthetic_sample(truth, 30, 9), BoundedFamily::Beta, o, 1);
  const records::BoundedFit large = fit_bounded(testing::synthetic_sample(truth, 3000, 9), BoundedFamily::Beta, o, 1);
  const double ratio = (large.mean_ci.high - large.mean_ci.low) / (small.mean_ci.high - small.mean_ci.low);
  EXPECT_GT(ratio, 0.06);
  EXPECT_LT(ratio, 0.16);
  EXPECT_LE(large.mean_ci.low, family_mean(truth));
  EXPECT_GE(large.mean_ci.high, family_mean(truth));
}

TEST(Bootstrap, DeterministicForASeedAndIndependentOfThreads) {
  const FamilyParams truth{BoundedFamily::BetaBinomial, 1.5, 2.5, 0.0, 0.0, 40};
  const Sample s = testing::synthetic_sample(truth, 60, 77);
  FitOptions o;
  o.bootstrap_replicates = 299;
  o.gof_replicates = 99;
  o.threads = 1;
  const records::BoundedFit one = fit_bounded(s, BoundedFamily::BetaBinomial, o, 42);
  o.threads = 2;
  const records::BoundedFit two = fit_bounded(s, BoundedFamily::BetaBinomial, o, 42);
  o.threads = 3;
  const records::BoundedFit three = fit_bounded(s, BoundedFamily::BetaBinomial, o, 42);
  for (const auto* f : {&two, &three}) {
    EXPECT_EQ(one.alpha, f->alpha);
    EXPECT_EQ(one.alpha_ci.low, f->alpha_ci.low);
    EXPECT_EQ(one.alpha_ci.high, f->alpha_ci.high);
    EXPECT_EQ(one.mean_ci.low, f->mean_ci.low);
    EXPECT_EQ(one.variance_ci.high, f->variance_ci.high);
    EXPECT_EQ(one.gof_p, f->gof_p);
    EXPECT_EQ(one.logit_mean_se, f->logit_mean_se);
  }
  // Another seed moves the intervals (so the equality above is not vacuous).
  o.seed = 2;
  const records::BoundedFit other = fit_bounded(s, BoundedFamily::BetaBinomial, o, 42);
  EXPECT_EQ(one.alpha, other.alpha);
  EXPECT_EQ(one.mean_ci_method, records::IntervalMethod::Bca);
  EXPECT_NE(one.mean_ci.low, other.mean_ci.low);
  // The shapes' profile-likelihood intervals use no random numbers: the seed leaves them alone.
  EXPECT_EQ(one.alpha_ci_method, records::IntervalMethod::ProfileLikelihood);
  EXPECT_EQ(one.alpha_ci.low, other.alpha_ci.low);
  EXPECT_EQ(one.beta_ci.high, other.beta_ci.high);
}

// The mean's and the variance's intervals come from the profile likelihood and contain them.
void expect_moment_profile_intervals(const records::BoundedFit& f) {
  EXPECT_EQ(f.mean_ci_method, records::IntervalMethod::ProfileLikelihood);
  EXPECT_EQ(f.variance_ci_method, records::IntervalMethod::ProfileLikelihood);
  EXPECT_LT(f.mean_ci.low, f.mean);
  EXPECT_GT(f.mean_ci.high, f.mean);
  EXPECT_LT(f.variance_ci.low, f.variance);
  EXPECT_GT(f.variance_ci.high, f.variance);
}

TEST(Bootstrap, ProfileIntervalOfTheShapesIsTheWaldIntervalAtLargeN) {
  // At n = 3000 the log-likelihood is close to quadratic in (a, b): the likelihood-ratio interval
  // approaches a_hat -/+ 1.96 se with se from the observed information. Tolerance: 3 % of the
  // half-width on each side (the residual skewness is of order 1 / sqrt(n)).
  const FamilyParams truth{BoundedFamily::Beta, 2.0, 5.0, 0.0, 0.0, 0};
  FitOptions o;
  o.families = {BoundedFamily::Beta};
  o.bootstrap_replicates = 99;
  o.gof_replicates = 0;
  const Sample s = testing::synthetic_sample(truth, 3000, 31);
  const records::BoundedFit f = fit_bounded(s, BoundedFamily::Beta, o, 1);
  ASSERT_EQ(f.alpha_ci_method, records::IntervalMethod::ProfileLikelihood);
  ASSERT_EQ(f.beta_ci_method, records::IntervalMethod::ProfileLikelihood);
  expect_moment_profile_intervals(f);
  const double z = 1.959963984540054;
  const double values[2] = {f.alpha, f.beta};
  const records::Interval cis[2] = {f.alpha_ci, f.beta_ci};
  for (int i = 0; i < 2; ++i) {
    const double half = z * std::sqrt(f.covariance[static_cast<std::size_t>(3 * i)]);
    EXPECT_NEAR(values[i] - cis[i].low, half, 0.03 * half);
    EXPECT_NEAR(cis[i].high - values[i], half, 0.03 * half);
  }
  // At n = 30 the same interval is markedly asymmetric, longer above the estimate.
  const records::BoundedFit g = fit_bounded(testing::synthetic_sample(truth, 30, 31), BoundedFamily::Beta, o, 1);
  EXPECT_GT(g.alpha_ci.high - g.alpha, 1.2 * (g.alpha - g.alpha_ci.low));
}

TEST(Bootstrap, ProfileIntervalsOfATightSample) {
  // Capture ratios of 30 impacts at 6 m/s on one carrier (precision a + b ~ 240): profiling the
  // variance over the mean on (0, 1) once stopped 240 log units below the maximum, and the
  // interval search then failed the whole fit. Every interval must now come from the profile and
  // contain its estimate.
  Sample s;
  s.x = {0.32, 0.32, 0.27, 0.29666666666666669, 0.29666666666666669, 0.38333333333333336, 0.28, 0.30333333333333334,
         0.27, 0.3, 0.29333333333333333, 0.31666666666666665, 0.33, 0.28666666666666668, 0.26666666666666666,
         0.32333333333333331, 0.27666666666666667, 0.26, 0.35666666666666669, 0.32333333333333331, 0.26333333333333331,
         0.28666666666666668, 0.26666666666666666, 0.29666666666666669, 0.26666666666666666, 0.24666666666666667,
         0.29666666666666669, 0.33, 0.30666666666666664, 0.27333333333333332};
  FitOptions o;
  o.families = {BoundedFamily::Beta};
  o.bootstrap_replicates = 99;
  o.gof_replicates = 0;
  const records::BoundedFit f = fit_bounded(s, BoundedFamily::Beta, o, 1);
  EXPECT_GT(f.alpha + f.beta, 150.0);
  EXPECT_EQ(f.alpha_ci_method, records::IntervalMethod::ProfileLikelihood);
  EXPECT_EQ(f.beta_ci_method, records::IntervalMethod::ProfileLikelihood);
  expect_moment_profile_intervals(f);
  // The mean's interval is close to mean -/+ 1.96 sd / sqrt(n) here (sd 0.03, n 30): +-0.011.
  EXPECT_NEAR(f.mean_ci.high - f.mean_ci.low, 2 * 1.96 * std::sqrt(f.variance / 30.0), 0.15 * 2 * 1.96 * std::sqrt(f.variance / 30.0));
}

TEST(Bootstrap, EveryFamilyGetsProfileIntervalsContainingTheEstimate) {
  FitOptions o;
  o.bootstrap_replicates = 99;
  o.gof_replicates = 0;
  const FamilyParams bb{BoundedFamily::BetaBinomial, 1.5, 2.5, 0.0, 0.0, 40};
  const FamilyParams zoib{BoundedFamily::ZeroOneInflatedBeta, 2.0, 3.0, 0.1, 0.05, 0};
  for (const FamilyParams& p : {bb, zoib}) {
    const records::BoundedFit f = fit_bounded(testing::synthetic_sample(p, 80, 5), p.family, o, 3);
    EXPECT_EQ(f.alpha_ci_method, records::IntervalMethod::ProfileLikelihood) << family_name(p.family);
    EXPECT_EQ(f.beta_ci_method, records::IntervalMethod::ProfileLikelihood) << family_name(p.family);
    EXPECT_LT(f.alpha_ci.low, f.alpha);
    EXPECT_GT(f.alpha_ci.high, f.alpha);
    EXPECT_LT(f.beta_ci.low, f.beta);
    EXPECT_GT(f.beta_ci.high, f.beta);
  }
}

TEST(Bootstrap, WholeKernelSetIndependentOfThreads) {
  testing::SyntheticGroup a;
  a.speed_m_s = 1.0;
  testing::SyntheticGroup b = a;
  b.speed_m_s = 2.0;
  b.collision_number = 4.0;
  const ImpactTable t = testing::synthetic_table({a, b});
  FitOptions o;
  o.bootstrap_replicates = 199;
  o.gof_replicates = 49;
  o.threads = 1;
  const records::KernelSet s1 = fit_kernels({t}, o);
  o.threads = 2;
  const records::KernelSet s2 = fit_kernels({t}, o);
  ASSERT_EQ(s1.groups.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(s1.groups[i].capture.mean_ci.low, s2.groups[i].capture.mean_ci.low);
    EXPECT_EQ(s1.groups[i].largest_fragment.beta_ci.high, s2.groups[i].largest_fragment.beta_ci.high);
    EXPECT_EQ(s1.groups[i].fragments.power_law_exponent_ci.low, s2.groups[i].fragments.power_law_exponent_ci.low);
    EXPECT_EQ(s1.groups[i].capture.gof_p, s2.groups[i].capture.gof_p);
  }
  EXPECT_EQ(s1.capture_model.mean_coefficients, s2.capture_model.mean_coefficients);
}

TEST(Bootstrap, SortedQuantileInterpolates) {
  const std::vector<double> v{1.0, 2.0, 4.0};
  EXPECT_DOUBLE_EQ(sorted_quantile(v, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(sorted_quantile(v, 0.75), 3.0);
  EXPECT_DOUBLE_EQ(sorted_quantile(v, 1.0), 4.0);
}

}  // namespace
}  // namespace admix::fit

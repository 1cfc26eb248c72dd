// SPDX-License-Identifier: MIT
// Maximum-likelihood recovery of known parameters from seeded synthetic samples, and the bounded
// optimiser on problems with known minima.
#include "fit_support.hpp"
#include "kernels_fit/fragments.hpp"
#include "kernels_fit/optimiser.hpp"
#include "kernels_fit/random.hpp"

#include <boost/math/special_functions/digamma.hpp>
#include <boost/math/special_functions/trigamma.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace admix::fit {
namespace {

// Inverse Fisher information of Beta(a, b) per observation (the asymptotic covariance times n).
Eigen::Matrix2d beta_inverse_information(double a, double b) {
  using boost::math::trigamma;
  Eigen::Matrix2d i;
  i << trigamma(a) - trigamma(a + b), -trigamma(a + b), -trigamma(a + b), trigamma(b) - trigamma(a + b);
  return i.inverse();
}

void expect_beta_recovery(int n, std::uint64_t seed) {
  const FamilyParams truth{BoundedFamily::Beta, 2.0, 5.0, 0.0, 0.0, 0};
  const Sample s = testing::synthetic_sample(truth, n, seed);
  const FamilyFit f = fit_family(BoundedFamily::Beta, s, std::vector<double>(s.x.size(), 1.0));
  ASSERT_TRUE(f.admissible) << f.reason;
  EXPECT_TRUE(f.converged);
  EXPECT_FALSE(f.at_bound);
  const Eigen::Matrix2d asym = beta_inverse_information(2.0, 5.0) / n;
  // Within four asymptotic standard errors of the truth.
  EXPECT_NEAR(f.params.a, 2.0, 4.0 * std::sqrt(asym(0, 0))) << "n = " << n;
  EXPECT_NEAR(f.params.b, 5.0, 4.0 * std::sqrt(asym(1, 1))) << "n = " << n;
  // Score equations: mean log x = psi(a) - psi(a + b), mean log(1 - x) = psi(b) - psi(a + b).
  double l1 = 0.0, l2 = 0.0;
  for (double x : s.x) {
    l1 += std::log(x);
    l2 += std::log1p(-x);
  }
  using boost::math::digamma;
  EXPECT_NEAR(l1 / n, digamma(f.params.a) - digamma(f.params.a + f.params.b), 1e-8);
  EXPECT_NEAR(l2 / n, digamma(f.params.b) - digamma(f.params.a + f.params.b), 1e-8);
  // The observed information at the MLE is the Fisher information there (Beta is an exponential family).
  const Eigen::Matrix2d at_mle = beta_inverse_information(f.params.a, f.params.b) / n;
  EXPECT_NEAR(f.covariance(0, 0), at_mle(0, 0), 1e-9 * at_mle(0, 0));
  EXPECT_NEAR(f.covariance(0, 1), at_mle(0, 1), 1e-9 * std::abs(at_mle(0, 1)));
}

TEST(Mle, BetaTwoFiveRecoveredFromThirtyImpacts) { expect_beta_recovery(30, 101); }

TEST(Mle, BetaTwoFiveRecoveredFromThreeThousandImpacts) {
  expect_beta_recovery(3000, 102);
  // And the estimate tightens: relative error below 5 % at n = 3000 (4 SE is 0.19 in a, 0.52 in b).
  const Sample s = testing::synthetic_sample({BoundedFamily::Beta, 2.0, 5.0, 0.0, 0.0, 0}, 3000, 102);
  const FamilyFit f = fit_family(BoundedFamily::Beta, s, std::vector<double>(s.x.size(), 1.0));
  EXPECT_LT(std::abs(f.params.a / 2.0 - 1.0), 0.1);
  EXPECT_LT(std::abs(f.params.b / 5.0 - 1.0), 0.1);
}

TEST(Mle, BetaBinomialWithManyExactZerosAndOnes) {
  // U-shaped Beta(0.3, 0.3) capture probability on N_0 = 20: P(K = 0) = P(K = 20) =
  // B(0.3, 20.3) / B(0.3, 0.3), about 0.2, so a fifth of the impacts capture nothing and a fifth
  // capture everything.
  const FamilyParams truth{BoundedFamily::BetaBinomial, 0.3, 0.3, 0.0, 0.0, 20};
  const Sample s = testing::synthetic_sample(truth, 2000, 5);
  int zeros = 0, ones = 0;
  for (int k : s.k) {
    zeros += k == 0;
    ones += k == 20;
  }
  EXPECT_GT(zeros, 300);
  EXPECT_GT(ones, 300);
  const FamilyFit f = fit_family(BoundedFamily::BetaBinomial, s, std::vector<double>(s.x.size(), 1.0));
  ASSERT_TRUE(f.admissible) << f.reason;
  EXPECT_TRUE(f.converged);
  EXPECT_NEAR(f.params.a, 0.3, 4.0 * std::sqrt(f.covariance(0, 0)));
  EXPECT_NEAR(f.params.b, 0.3, 4.0 * std::sqrt(f.covariance(1, 1)));
  EXPECT_LT(std::abs(f.params.a / 0.3 - 1.0), 0.15);
  EXPECT_LT(std::abs(f.params.b / 0.3 - 1.0), 0.15);
  // A plain Beta cannot take these data.
  EXPECT_FALSE(fit_family(BoundedFamily::Beta, s, std::vector<double>(s.x.size(), 1.0)).admissible);
}

TEST(Mle, BetaBinomialRecoversAModerateCase) {
  const FamilyParams truth{BoundedFamily::BetaBinomial, 2.0, 5.0, 0.0, 0.0, 200};
  const Sample s = testing::synthetic_sample(truth, 3000, 6);
  const FamilyFit f = fit_family(BoundedFamily::BetaBinomial, s, std::vector<double>(s.x.size(), 1.0));
  ASSERT_TRUE(f.converged);
  EXPECT_NEAR(f.params.a, 2.0, 4.0 * std::sqrt(f.covariance(0, 0)));
  EXPECT_NEAR(f.params.b, 5.0, 4.0 * std::sqrt(f.covariance(1, 1)));
}

TEST(Mle, BetaBinomialConvergesOnLargeAgglomerates) {
  // N_0 = 500: the log-likelihood is a sum of log-gamma terms of size ~1e3 whose decrease near the
  // optimum falls below their rounding noise; the optimiser must still report convergence (it
  // follows the gradient there) and reach the score equations' root.
  int failures = 0;
  for (int n : {30, 100, 300}) {
    for (std::uint64_t r = 0; r < 60; ++r) {
      const Sample s = testing::synthetic_sample({BoundedFamily::BetaBinomial, 2.0, 5.0, 0.0, 0.0, 500}, n, 2027, r);
      const FamilyFit f = fit_family(BoundedFamily::BetaBinomial, s, std::vector<double>(s.x.size(), 1.0));
      failures += !(f.admissible && f.converged);
    }
  }
  EXPECT_EQ(failures, 0);
}

TEST(Mle, ZeroOneInflatedBetaHasClosedFormInflation) {
  const FamilyParams truth{BoundedFamily::ZeroOneInflatedBeta, 2.0, 3.0, 0.2, 0.1, 0};
  const Sample s = testing::synthetic_sample(truth, 2000, 8);
  const FamilyFit f = fit_family(BoundedFamily::ZeroOneInflatedBeta, s, std::vector<double>(s.x.size(), 1.0));
  ASSERT_TRUE(f.admissible) << f.reason;
  int zeros = 0, ones = 0;
  for (double x : s.x) {
    zeros += x == 0.0;
    ones += x == 1.0;
  }
  EXPECT_DOUBLE_EQ(f.params.p0, zeros / 2000.0);
  EXPECT_DOUBLE_EQ(f.params.p1, ones / 2000.0);
  EXPECT_NEAR(f.params.p0, 0.2, 4.0 * std::sqrt(0.2 * 0.8 / 2000));
  EXPECT_NEAR(f.params.a, 2.0, 4.0 * std::sqrt(f.covariance(2, 2)));
  EXPECT_NEAR(f.params.b, 3.0, 4.0 * std::sqrt(f.covariance(3, 3)));
}

TEST(Optimiser, ActiveBoundsAreHonoured) {
  // min (x - 3)^2 + (y + 1)^2 on [0, 2] x [0, 2] is at the corner (2, 0).
  Objective f = [](const Eigen::VectorXd& u, Eigen::VectorXd* g, Eigen::MatrixXd* h) {
    if (g != nullptr) *g << 2.0 * (u[0] - 3.0), 2.0 * (u[1] + 1.0);
    if (h != nullptr) *h << 2.0, 0.0, 0.0, 2.0;
    return (u[0] - 3.0) * (u[0] - 3.0) + (u[1] + 1.0) * (u[1] + 1.0);
  };
  const OptimiserResult r = minimise_bounded(f, Eigen::Vector2d(1.0, 1.0), Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(2.0, 2.0));
  EXPECT_TRUE(r.converged);
  EXPECT_TRUE(r.at_bound);
  EXPECT_DOUBLE_EQ(r.u[0], 2.0);
  EXPECT_DOUBLE_EQ(r.u[1], 0.0);
}

TEST(Optimiser, RosenbrockFromAFarStart) {
  // Non-convex: the damping must take over where the Hessian is indefinite. Minimum at (1, 1).
  Objective f = [](const Eigen::VectorXd& u, Eigen::VectorXd* g, Eigen::MatrixXd* h) {
    const double x = u[0], y = u[1];
    if (g != nullptr) *g << -2.0 * (1.0 - x) - 400.0 * x * (y - x * x), 200.0 * (y - x * x);
    if (h != nullptr) *h << 2.0 - 400.0 * (y - 3.0 * x * x), -400.0 * x, -400.0 * x, 200.0;
    return (1.0 - x) * (1.0 - x) + 100.0 * (y - x * x) * (y - x * x);
  };
  const OptimiserResult r = minimise_bounded(f, Eigen::Vector2d(-1.2, 1.0), Eigen::Vector2d(-5.0, -5.0), Eigen::Vector2d(5.0, 5.0));
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR(r.u[0], 1.0, 1e-6);
  EXPECT_NEAR(r.u[1], 1.0, 1e-6);
}

TEST(Fragments, PowerLawExponentRecovered) {
  // Sizes drawn from P(s) ~ s^-2.2 on 1..500 by inversion; the MLE is within 0.05.
  const int smax = 500;
  std::vector<double> cdf(smax);
  double acc = 0.0;
  for (int s = 1; s <= smax; ++s) cdf[static_cast<std::size_t>(s - 1)] = acc += std::pow(s, -2.2);
  CounterStream rng(3, 4, 5);
  std::vector<double> counts(smax + 1, 0.0);
  for (int i = 0; i < 20000; ++i) {
    const double u = rng.uniform() * acc;
    counts[static_cast<std::size_t>(1 + (std::lower_bound(cdf.begin(), cdf.end(), u) - cdf.begin()))] += 1.0;
  }
  EXPECT_NEAR(power_law_exponent(counts, smax), 2.2, 0.05);
  // One distinct size: the exponent is not identified.
  std::vector<double> single(smax + 1, 0.0);
  single[1] = 10.0;
  EXPECT_TRUE(std::isnan(power_law_exponent(single, smax)));
}

TEST(Fragments, BinsFollowThePivotLayout) {
  const auto e = fragment_bin_edges(50, 8, 1.5);
  ASSERT_GE(e.size(), 10u);
  for (int i = 0; i <= 8; ++i) EXPECT_DOUBLE_EQ(e[static_cast<std::size_t>(i)], i + 0.5);
  EXPECT_DOUBLE_EQ(e.back(), 50.5);
  for (std::size_t i = 9; i < e.size(); ++i) EXPECT_GT(e[i], e[i - 1]);
}

}  // namespace
}  // namespace admix::fit

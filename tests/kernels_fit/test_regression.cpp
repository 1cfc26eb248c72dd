// SPDX-License-Identifier: MIT
// Regression of the kernel parameters across conditions: exact recovery on noise-free data, slope
// recovery from synthetic impacts over speeds and shapes, prediction intervals, and the refit that
// adds a carrier without touching the others.
#include "fit_support.hpp"
#include "kernels_fit/regression.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace admix::fit {
namespace {

TEST(Regression, NoiseFreeDataGiveTheCoefficientsExactly) {
  Eigen::MatrixXd z(6, 3);
  Eigen::VectorXd y(6);
  for (int i = 0; i < 6; ++i) {
    z(i, 0) = 1.0;
    z(i, 1) = 0.3 * i;
    z(i, 2) = (i % 3) - 1.0;
    y[i] = 0.5 - 1.2 * z(i, 1) + 2.0 * z(i, 2);
  }
  const MetaRegression m = meta_regression(z, y, Eigen::VectorXd::Constant(6, 0.1));
  EXPECT_NEAR(m.coefficients[0], 0.5, 1e-12);
  EXPECT_NEAR(m.coefficients[1], -1.2, 1e-12);
  EXPECT_NEAR(m.coefficients[2], 2.0, 1e-12);
  EXPECT_EQ(m.tau2, 0.0);
  EXPECT_EQ(m.dof, 3);
}

TEST(Regression, BetweenGroupVarianceIsEstimated) {
  // Residual scatter of SD 0.5 around a line, tiny standard errors: tau^2 near 0.25.
  const int g = 200;
  Eigen::MatrixXd z(g, 2);
  Eigen::VectorXd y(g);
  for (int i = 0; i < g; ++i) {
    z(i, 0) = 1.0;
    z(i, 1) = i / 20.0;
    y[i] = 1.0 + 0.5 * z(i, 1) + 0.5 * ((i % 2 == 0) ? 1.0 : -1.0);
  }
  const MetaRegression m = meta_regression(z, y, Eigen::VectorXd::Constant(g, 1e-3));
  EXPECT_NEAR(m.tau2, 0.25, 0.01);
  EXPECT_NEAR(m.coefficients[1], 0.5, 0.02);
}

// Three carriers (descriptor "elongation") at four speeds; per group the beta-binomial capture
// has logit(mu) = 0.3 - 0.8 log Delta + 1.5 e and log(a + b) = 2.0 + 0.3 log Delta - 0.5 e.
std::vector<testing::SyntheticGroup> design(int n_impacts) {
  std::vector<testing::SyntheticGroup> out;
  const double elong[3] = {0.0, 0.4, 0.8};
  const double speeds[4] = {0.5, 1.0, 2.0, 4.0};
  for (int c = 0; c < 3; ++c) {
    for (double v : speeds) {
      testing::SyntheticGroup g;
      g.carrier_id = c;
      g.carrier_name = "carrier_" + std::to_string(c);
      g.speed_m_s = v;
      g.collision_number = 0.7 * v * v;
      g.descriptors = {elong[c]};
      g.descriptor_names = {"elongation"};
      g.n_impacts = n_impacts;
      g.n_primaries = 400;
      const double ld = std::log(g.collision_number);
      const double mu = 1.0 / (1.0 + std::exp(-(0.3 - 0.8 * ld + 1.5 * elong[c])));
      const double phi = std::exp(2.0 + 0.3 * ld - 0.5 * elong[c]);
      g.capture = {BoundedFamily::BetaBinomial, mu * phi, (1.0 - mu) * phi, 0.0, 0.0, 400};
      g.seed = 1000 + static_cast<std::uint64_t>(c);
      out.push_back(g);
    }
  }
  return out;
}

FitOptions quick() {
  FitOptions o;
  o.bootstrap_replicates = 199;
  o.gof_replicates = 0;
  o.families = {BoundedFamily::BetaBinomial, BoundedFamily::ZeroOneInflatedBeta};
  return o;
}

TEST(Regression, RecoversKnownSlopesAcrossSpeedsAndShapes) {
  const records::KernelSet set = fit_kernels({testing::synthetic_table(design(60))}, quick());
  const auto& m = set.capture_model;
  ASSERT_EQ(m.predictor_names, (std::vector<std::string>{"intercept", "log_collision_number", "descriptor:elongation"}));
  EXPECT_EQ(m.n_groups, 12);
  EXPECT_EQ(m.dof, 9);
  const std::size_t p = 3;
  const double truth_mean[3] = {0.3, -0.8, 1.5};
  const double truth_prec[3] = {2.0, 0.3, -0.5};
  for (std::size_t k = 0; k < p; ++k) {
    const double se_m = std::sqrt(m.covariance[k * 2 * p + k]);
    const double se_p = std::sqrt(m.covariance[(p + k) * 2 * p + p + k]);
    EXPECT_NEAR(m.mean_coefficients[k], truth_mean[k], 4.0 * se_m) << m.predictor_names[k];
    EXPECT_NEAR(m.precision_coefficients[k], truth_prec[k], 4.0 * se_p) << m.predictor_names[k];
    EXPECT_LT(se_m, 0.2);
    EXPECT_LT(se_p, 0.4);
  }
  // Prediction inside the fitted range: the interval holds the true mean; beyond it, flagged.
  Conditions c;
  c.collision_number = 0.7 * 1.5 * 1.5;
  c.descriptors = {0.6};
  c.descriptor_names = {"elongation"};
  const KernelPrediction pr = predict(m, c);
  const double ld = std::log(c.collision_number);
  const double mu = 1.0 / (1.0 + std::exp(-(0.3 - 0.8 * ld + 1.5 * 0.6)));
  EXPECT_FALSE(pr.extrapolated);
  EXPECT_LT(pr.mean_interval.low, mu);
  EXPECT_GT(pr.mean_interval.high, mu);
  EXPECT_NEAR(pr.alpha + pr.beta, pr.precision, 1e-12 * pr.precision);
  c.collision_number = 100.0;
  EXPECT_TRUE(predict(m, c).extrapolated);
}

TEST(Regression, AddingACarrierKeepsTheOthersAndEqualsAFullRefit) {
  const auto groups = design(30);
  std::vector<testing::SyntheticGroup> first(groups.begin(), groups.begin() + 8);
  std::vector<testing::SyntheticGroup> third(groups.begin() + 8, groups.end());
  const ImpactTable ta = testing::synthetic_table(first, "carriers_01.h5");
  const ImpactTable tb = testing::synthetic_table(third, "carrier_2.h5");
  const FitOptions o = quick();
  const records::KernelSet before = fit_kernels({ta}, o);
  const records::KernelSet added = add_carrier(before, {tb}, o);
  const records::KernelSet full = fit_kernels({ta, tb}, o);
  ASSERT_EQ(added.groups.size(), 12u);
  ASSERT_EQ(full.groups.size(), 12u);
  for (std::size_t i = 0; i < 12; ++i) {
    const auto& a = added.groups[i];
    const auto& f = full.groups[i];
    EXPECT_EQ(a.carrier_name, f.carrier_name);
    EXPECT_EQ(a.data_hash, f.data_hash);
    // Bit for bit: each group's streams depend on its identity, not on the other groups.
    EXPECT_EQ(a.capture.alpha, f.capture.alpha);
    EXPECT_EQ(a.capture.mean_ci.low, f.capture.mean_ci.low);
    EXPECT_EQ(a.capture.mean_ci.high, f.capture.mean_ci.high);
    EXPECT_EQ(a.largest_fragment.variance_ci.high, f.largest_fragment.variance_ci.high);
    if (i < 8) {
      EXPECT_EQ(a.capture.alpha_ci.low, before.groups[i].capture.alpha_ci.low);
    }
  }
  EXPECT_EQ(added.capture_model.mean_coefficients, full.capture_model.mean_coefficients);
  EXPECT_EQ(added.source_files, (std::vector<std::string>{"carriers_01.h5", "carrier_2.h5"}));
  // With two carriers only, elongation is already a predictor; the third adds degrees of freedom.
  EXPECT_EQ(before.capture_model.dof, 5);
  EXPECT_EQ(added.capture_model.dof, 9);
  // The same carrier again is refused, naming the group.
  try {
    add_carrier(added, {tb}, o);
    FAIL() << "adding a group twice must fail";
  } catch (const FitError& e) {
    EXPECT_NE(std::string(e.what()).find("carrier_2"), std::string::npos) << e.what();
  }
}

TEST(Regression, ConstantPredictorsAreDroppedWithANote) {
  auto groups = design(20);
  groups.resize(4);  // one carrier, four speeds: elongation and the Gamma ratio do not vary
  const records::KernelSet set = fit_kernels({testing::synthetic_table(groups)}, quick());
  EXPECT_EQ(set.capture_model.predictor_names, (std::vector<std::string>{"intercept", "log_collision_number"}));
  EXPECT_NE(set.capture_model.note.find("descriptor:elongation is the same in every group"), std::string::npos);
}

}  // namespace
}  // namespace admix::fit

// SPDX-License-Identifier: MIT
// Family selection by AIC and the parametric-bootstrap GoF p-value on clear cases.
#include "fit_support.hpp"
#include "kernels_fit/selection.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace admix::fit {
namespace {

const std::vector<BoundedFamily> kAll{BoundedFamily::Beta, BoundedFamily::BetaBinomial, BoundedFamily::ZeroOneInflatedBeta};

GofOptions gof(int b = 199) {
  GofOptions g;
  g.replicates = b;
  g.seed = 3;
  g.stream = 1;
  return g;
}

TEST(Selection, ContinuousBetaDataPickBeta) {
  // No counts, no exact 0 or 1: Beta and the inflated Beta reach the same likelihood, and the two
  // extra parameters cost the latter 4 in AIC.
  const Sample s = testing::synthetic_sample({BoundedFamily::Beta, 2.0, 5.0, 0.0, 0.0, 0}, 200, 21);
  const FamilyComparison c = compare_families(s, kAll, gof());
  ASSERT_TRUE(c.any_admissible);
  EXPECT_EQ(c.best, BoundedFamily::Beta);
  EXPECT_FALSE(c.fits[1].admissible);  // no counts
  EXPECT_NEAR(c.fits[2].aic - c.fits[0].aic, 4.0, 1e-9);
  EXPECT_GT(c.gof[0].p_value, 0.01);
}

TEST(Selection, DiscreteCountsOnSmallAgglomeratesPickBetaBinomial) {
  const Sample s = testing::synthetic_sample({BoundedFamily::BetaBinomial, 2.0, 3.0, 0.0, 0.0, 10}, 1000, 22);
  const FamilyComparison c = compare_families(s, kAll, gof());
  EXPECT_EQ(c.best, BoundedFamily::BetaBinomial);
  EXPECT_GT(c.gof[1].p_value, 0.01);
  // The zero/one-inflated Beta is admissible but behind by more than its two extra parameters.
  ASSERT_TRUE(c.fits[2].admissible);
  EXPECT_GT(c.fits[2].aic - c.fits[1].aic, 4.0);
}

TEST(Selection, ExcessZerosAndOnesPickTheInflatedBeta) {
  // 25 % impacts capture nothing, 15 % everything, the rest Beta(3, 2), on N_0 = 2000.
  const FamilyParams z{BoundedFamily::ZeroOneInflatedBeta, 3.0, 2.0, 0.25, 0.15, 0};
  Sample s = testing::synthetic_sample(z, 400, 23);
  s.n_trials = 2000;
  for (double& x : s.x) {
    const int k = static_cast<int>(std::lround(x * 2000));
    // Interior draws never round onto an end point here, so the inflation stays exact.
    s.k.push_back(x > 0.0 && x < 1.0 ? std::clamp(k, 1, 1999) : k);
    x = s.k.back() / 2000.0;
  }
  const FamilyComparison c = compare_families(s, kAll, gof());
  EXPECT_EQ(c.best, BoundedFamily::ZeroOneInflatedBeta);
  EXPECT_FALSE(c.fits[0].admissible);
  EXPECT_GT(c.fits[1].aic - c.fits[2].aic, 10.0);
  EXPECT_GT(c.gof[2].p_value, 0.01);
  EXPECT_LT(c.gof[1].p_value, 0.01);  // a beta-binomial cannot place 40 % of its mass on two points and keep the rest smooth
}

TEST(Selection, GofRejectsABimodalSampleUnderBeta) {
  Sample a = testing::synthetic_sample({BoundedFamily::Beta, 30.0, 70.0, 0.0, 0.0, 0}, 100, 24);
  const Sample b = testing::synthetic_sample({BoundedFamily::Beta, 70.0, 30.0, 0.0, 0.0, 0}, 100, 25);
  a.x.insert(a.x.end(), b.x.begin(), b.x.end());
  const FamilyComparison c = compare_families(a, {BoundedFamily::Beta}, gof());
  EXPECT_LT(c.gof[0].p_value, 0.01);
  EXPECT_EQ(c.gof[0].replicates_used, 199);
  // p = (1 + exceedances) / (1 + B): the smallest possible value is 1 / 200.
  EXPECT_GE(c.gof[0].p_value, 1.0 / 200.0);
}

TEST(Selection, GofPValueIsRoughlyUniformUnderTheNull) {
  // 40 samples from Beta(2, 5), each tested against its own fit: the fraction of p < 0.1 stays
  // near 0.1 (expected 4 of 40). Kolmogorov's p-value with estimated parameters would be far too
  // large (Lilliefors 1967) and give almost none.
  int below = 0;
  for (int r = 0; r < 40; ++r) {
    const Sample s = testing::synthetic_sample({BoundedFamily::Beta, 2.0, 5.0, 0.0, 0.0, 0}, 30, 31, static_cast<std::uint64_t>(r));
    GofOptions g = gof(99);
    g.stream = static_cast<std::uint64_t>(r);
    const FamilyComparison c = compare_families(s, {BoundedFamily::Beta}, g);
    below += c.gof[0].p_value < 0.1;
  }
  EXPECT_LE(below, 10);
  EXPECT_GE(below, 1);
}

TEST(Selection, KernelSetChoosesOneFamilyForAllGroups) {
  testing::SyntheticGroup g;
  g.n_primaries = 12;
  g.n_impacts = 80;
  g.capture = {BoundedFamily::BetaBinomial, 2.0, 3.0, 0.0, 0.0, 12};
  testing::SyntheticGroup h = g;
  h.speed_m_s = 3.0;
  h.collision_number = 9.0;
  FitOptions o;
  o.bootstrap_replicates = 99;
  o.gof_replicates = 49;
  const records::KernelSet set = fit_kernels({testing::synthetic_table({g, h})}, o);
  EXPECT_EQ(set.family, BoundedFamily::BetaBinomial);
  for (const auto& grp : set.groups) {
    EXPECT_EQ(grp.capture.family, BoundedFamily::BetaBinomial);
    EXPECT_EQ(grp.capture.n_trials, 12);
    ASSERT_EQ(grp.capture.candidate_aic.size(), 3u);
    EXPECT_LE(grp.capture.candidate_aic[1], grp.capture.candidate_aic[2]);
  }
}

}  // namespace
}  // namespace admix::fit

// SPDX-License-Identifier: MIT
// Tests of the counter-based scene random numbers: impact directions are unit vectors, uniform
// on the sphere (moments and a zonal-band chi-square against the exact cap areas), and a pure
// function of (master seed, impact index).
#include "dem_micro/scenes/seeded_random.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace admix::dem {
namespace {

TEST(SeededRandom, DirectionsAreUniformOnTheSphere) {
  const int n = 40000;
  const auto d = impact_directions(12345, n);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  for (const auto& u : d) {
    EXPECT_NEAR(u.norm(), 1.0, 1e-14);
    mean += u;
    second += u * u.transpose();
  }
  mean /= n;
  second /= n;
  // Each component has variance 1/3: the standard error of the mean is 1/sqrt(3n) = 0.0029;
  // 5 sigma bounds. The second moment is I/3 (standard error of x^2 about 0.0015).
  for (int k = 0; k < 3; ++k) {
    EXPECT_LT(std::abs(mean[k]), 0.015);
    EXPECT_NEAR(second(k, k), 1.0 / 3.0, 0.008);
    for (int l = 0; l < k; ++l) EXPECT_LT(std::abs(second(k, l)), 0.008);
  }
  // Equal-area test on 8 octants x 4 azimuthal bins: chi-square with 31 d.o.f.; its 99.99 %
  // quantile is 68.6.
  std::vector<int> bins(32, 0);
  for (const auto& u : d) {
    const int zb = static_cast<int>(std::floor((u.z() + 1.0) * 4.0 / 2.0));
    const double phi = std::atan2(u.y(), u.x()) + std::numbers::pi;
    const int pb = std::min(7, static_cast<int>(phi / (2.0 * std::numbers::pi) * 8.0));
    ++bins[static_cast<std::size_t>(std::min(3, zb) * 8 + pb)];
  }
  double chi2 = 0.0;
  const double expect = n / 32.0;
  for (int c : bins) chi2 += (c - expect) * (c - expect) / expect;
  EXPECT_LT(chi2, 68.6);
}

TEST(SeededRandom, PureFunctionOfMasterSeedAndIndex) {
  const auto a = impact_directions(7, 30);
  const auto b = impact_directions(7, 60);
  for (int k = 0; k < 30; ++k) EXPECT_EQ(a[static_cast<std::size_t>(k)], b[static_cast<std::size_t>(k)]);
  EXPECT_EQ(direction_from_seed(impact_seed(7, 12)), a[12]);
  const auto c = impact_directions(8, 30);
  int same = 0;
  for (int k = 0; k < 30; ++k) same += a[static_cast<std::size_t>(k)] == c[static_cast<std::size_t>(k)] ? 1 : 0;
  EXPECT_EQ(same, 0);
  EXPECT_NE(impact_seed(7, 0), impact_seed(7, 1));
  EXPECT_NE(impact_seed(7, 0), impact_seed(8, 0));
  EXPECT_THROW(impact_directions(7, -1), std::invalid_argument);
}

TEST(SeededRandom, StreamIsReproducibleAndInUnitInterval) {
  SeededStream s1(99, 3);
  SeededStream s2(99, 3);
  SeededStream other(99, 4);
  double sum = 0.0;
  int equal_other = 0;
  for (int k = 0; k < 10000; ++k) {
    const double u = s1.uniform();
    EXPECT_EQ(u, s2.uniform());
    EXPECT_GT(u, 0.0);
    EXPECT_LE(u, 1.0);
    equal_other += u == other.uniform() ? 1 : 0;
    sum += u;
  }
  EXPECT_NEAR(sum / 10000, 0.5, 0.015);  // standard error 0.0029
  EXPECT_EQ(equal_other, 0);
  EXPECT_EQ(s1.draws(), 10000u);
}

}  // namespace
}  // namespace admix::dem

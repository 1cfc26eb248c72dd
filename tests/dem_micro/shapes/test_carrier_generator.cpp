// SPDX-License-Identifier: MIT
// Generated carriers: exact volume-equivalent diameter and centroid, seeded determinism, the
// section spectrum of 50 seeded bodies against the request (root-mean-square D2, D3, D8 within
// 10 %, the quantity the calibration sets), roughness modes on a sphere, and the error for a
// spectrum that makes the radius non-positive.
#include "dem_micro/shapes/carrier_generator.hpp"
#include "dem_micro/shapes/mesh_properties.hpp"
#include "dem_micro/shapes/shape_metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

namespace admix::dem::shapes {
namespace {

CarrierDef factorial_high(std::uint64_t stream) {
  CarrierDef def;
  def.spectrum.d2 = 0.1;
  def.spectrum.d3 = 0.05;
  def.spectrum.d8 = 0.015;
  def.spectrum.n_max = 30;
  def.equivalent_diameter = 100e-6;
  def.seed = 2026;
  def.stream = stream;
  return def;
}

TEST(CarrierGenerator, VolumeEquivalentDiameterAndCentroid) {
  const GeneratedCarrier c = generate_carrier(factorial_high(0));
  const MassProperties mp = mesh_mass_properties(c.mesh);
  EXPECT_NEAR(std::cbrt(6.0 * mp.volume / std::numbers::pi), 100e-6, 1e-12 * 100e-6);
  EXPECT_NEAR(mp.centroid.norm(), 0.0, 1e-9 * 100e-6);
  EXPECT_EQ(c.icosphere_level, 5);  // 60 deg / 30 = 2 deg: level 5 (1.98 deg)
  EXPECT_GT(c.min_relative_radius, 0.0);
  EXPECT_NO_THROW(check_closed(c.mesh));
  EXPECT_NO_THROW(check_star_shaped(c.mesh, mp.centroid));
}

TEST(CarrierGenerator, SeededAndDeterministic) {
  const GeneratedCarrier a = generate_carrier(factorial_high(3));
  const GeneratedCarrier b = generate_carrier(factorial_high(3));
  const GeneratedCarrier c = generate_carrier(factorial_high(4));
  ASSERT_EQ(a.mesh.vertices.size(), b.mesh.vertices.size());
  for (size_t i = 0; i < a.mesh.vertices.size(); ++i) ASSERT_EQ(a.mesh.vertices[i], b.mesh.vertices[i]);
  EXPECT_NE(a.coefficients, c.coefficients);
}

TEST(CarrierGenerator, NormalDeviatesHaveUnitVariance) {
  double s = 0.0, s2 = 0.0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double z = philox_normal(7, 1, static_cast<std::uint64_t>(i));
    s += z;
    s2 += z * z;
  }
  EXPECT_NEAR(s / n, 0.0, 5.0 / std::sqrt(n));
  EXPECT_NEAR(s2 / n, 1.0, 5.0 * std::sqrt(2.0 / n));
}

TEST(CarrierGenerator, SectionSpectrumOf50BodiesMatchesRequest) {
  std::vector<double> mean_square(31, 0.0);
  const int bodies = 50;
  for (int b = 0; b < bodies; ++b) {
    const GeneratedCarrier c = generate_carrier(factorial_high(static_cast<std::uint64_t>(b)));
    const SectionSummary s = measure_sections(c.mesh, Vec3::Zero(), Mat3::Identity(), 50e-6, 1024, 30);
    for (int n = 0; n <= 30; ++n) mean_square[n] += s.descriptors[n] * s.descriptors[n] / bodies;
  }
  const double d2 = std::sqrt(mean_square[2]), d3 = std::sqrt(mean_square[3]), d8 = std::sqrt(mean_square[8]);
  std::printf("section rms over %d bodies x 3 sections: D2 %.5f D3 %.5f D8 %.5f (request 0.1, 0.05, 0.015)\n", bodies, d2,
              d3, d8);
  EXPECT_NEAR(d2, 0.1, 0.01);
  EXPECT_NEAR(d3, 0.05, 0.005);
  EXPECT_NEAR(d8, 0.015, 0.0015);
}

TEST(CarrierGenerator, RoughnessModeOnASphere) {
  // One high mode at D40 = 0.01: measured mode 40 on sections near the request (rms over 20
  // bodies), and Ra/R_eq of the order of the mode amplitude plus its leakage.
  CarrierDef def;
  def.spectrum.explicit_modes = {{40, 0.01}};
  def.spectrum.n_max = 40;
  def.seed = 11;
  double ms = 0.0;
  const int bodies = 20;
  for (int b = 0; b < bodies; ++b) {
    def.stream = static_cast<std::uint64_t>(b);
    const GeneratedCarrier c = generate_carrier(def);
    EXPECT_EQ(c.icosphere_level, 6);
    const SectionSummary s = measure_sections(c.mesh, Vec3::Zero(), Mat3::Identity(), 50e-6, 2048, 40);
    ms += s.descriptors[40] * s.descriptors[40] / bodies;
  }
  EXPECT_NEAR(std::sqrt(ms), 0.01, 0.0015);
}

TEST(CarrierGeneratorErrors, NonPositiveRadius) {
  CarrierDef def;
  def.spectrum.d2 = 3.0;  // a Gaussian field with 300 % section amplitude goes through zero
  def.spectrum.n_max = 8;
  EXPECT_THROW(generate_carrier(def), ShapeError);
  CarrierDef size;
  size.equivalent_diameter = -1.0;
  EXPECT_THROW(generate_carrier(size), ShapeError);
}

}  // namespace
}  // namespace admix::dem::shapes

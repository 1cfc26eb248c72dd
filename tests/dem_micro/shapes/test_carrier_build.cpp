// SPDX-License-Identifier: MIT
// The carrier build step end to end on the verification body of configs/verify/ellipsoid_2_1_1
// (semi-axes 100, 50, 50 um): volume 4/3 pi a b^2 = 1.0471976e-12 m^3, area 5.3696088e-08 m^2,
// sphericity 0.928739, Ra = 0.279367 b, rms = 0.328368 b; its ODEC body (largest sphere b,
// inscribed, union close to the mesh) and a template with the mesh mass; and a generated carrier
// built twice gives the same body.
#include "dem_micro/shapes/carrier_build.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace admix::dem::shapes {
namespace {

CarrierBuildDef ellipsoid_def() {
  CarrierBuildDef d;
  d.name = "ellipsoid_2_1_1";
  d.shape = CarrierShape::Ellipsoid;
  d.semi_axes = Vec3(100e-6, 50e-6, 50e-6);
  d.generation.icosphere_level = 6;
  d.odec.skip_distance = 1e-6;
  d.odec.min_radius = 2e-6;
  d.odec.max_spheres = 300;
  d.body.density = 1540.0;
  return d;
}

TEST(CarrierBuild, EllipsoidVerificationValues) {
  const CarrierBuild b = build_carrier(ellipsoid_def());
  const auto& m = b.metrics;
  EXPECT_NEAR(m.volume, 1.0471976e-12, 0.005 * 1.0471976e-12);
  EXPECT_NEAR(m.area, 5.3696088e-08, 0.002 * 5.3696088e-08);
  EXPECT_NEAR(m.sphericity, 0.928739, 0.002 * 0.928739);
  EXPECT_NEAR(m.ra, 0.279367 * 50e-6, 0.005 * 0.279367 * 50e-6);
  EXPECT_NEAR(m.rms, 0.328368 * 50e-6, 0.005 * 0.328368 * 50e-6);
  EXPECT_FALSE(b.spectrum.has_value());
  ASSERT_TRUE(b.body.has_value());
  const double largest = *std::max_element(b.body->radii.begin(), b.body->radii.end());
  EXPECT_NEAR(largest, 50e-6, 0.01 * 50e-6);
  EXPECT_GT(b.union_vs_mesh->dice, 0.98);
  EXPECT_LT(b.union_vs_mesh->volume_ratio, 1.01);
  EXPECT_NEAR(b.body->mass, 1540.0 * m.volume, 1e-12 * 1540.0 * m.volume);
}

TEST(CarrierBuild, GeneratedCarrierIsReproducible) {
  CarrierBuildDef d;
  d.generation.spectrum.d2 = 0.1;
  d.generation.spectrum.d8 = 0.015;
  d.generation.stream = 5;
  d.odec.max_spheres = 100;
  const CarrierBuild a = build_carrier(d), b = build_carrier(d);
  EXPECT_EQ(a.body->radii, b.body->radii);
  EXPECT_EQ(a.metrics.sphericity, b.metrics.sphericity);
  ASSERT_TRUE(a.spectrum.has_value());
  EXPECT_DOUBLE_EQ(a.spectrum->achievable[2], 0.1);
  EXPECT_LT(a.metrics.sphericity, 1.0);
}

TEST(CarrierBuild, BestOfSeveralRealisationsIsCloserToTheRequest) {
  CarrierBuildDef d;
  d.generation.spectrum.d2 = 0.1;
  d.generation.spectrum.d3 = 0.05;
  d.generation.spectrum.d8 = 0.015;
  d.generation.stream = 5;
  d.multisphere = false;
  d.metrics.convexity = false;
  const CarrierBuild one = build_carrier(d);
  d.realisations = 12;
  const CarrierBuild best = build_carrier(d);
  EXPECT_EQ(one.realisation, 0);
  EXPECT_EQ(one.stream, 5u);
  EXPECT_LE(best.realisation_score, one.realisation_score);
  EXPECT_GE(best.realisation, 0);
  EXPECT_LT(best.realisation, 12);
  EXPECT_EQ(best.stream, 5u + (static_cast<std::uint64_t>(best.realisation) << 32));
  // The score is the kept body's own: recompute it from its reported section descriptors.
  const auto& m = best.metrics.section_descriptors;
  const double score = std::pow(std::log(m[2] / 0.1), 2) + std::pow(std::log(m[3] / 0.05), 2) +
                       std::pow(std::log(m[8] / 0.015), 2);
  EXPECT_NEAR(score, best.realisation_score, 1e-9);
  // A sphere has nothing to score: one candidate.
  CarrierBuildDef sphere;
  sphere.realisations = 12;
  sphere.multisphere = false;
  EXPECT_EQ(build_carrier(sphere).realisation_score, 0.0);
}

TEST(CarrierBuildErrors, TooLargeMinimumRadius) {
  CarrierBuildDef d = ellipsoid_def();
  d.generation.icosphere_level = 3;
  d.odec.min_radius = 80e-6;  // larger than the largest inscribed sphere (50 um)
  EXPECT_THROW(build_carrier(d), ShapeError);
}

}  // namespace
}  // namespace admix::dem::shapes

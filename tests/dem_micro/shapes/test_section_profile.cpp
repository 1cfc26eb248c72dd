// SPDX-License-Identifier: MIT
// Section roughness and descriptors against closed forms: a profile r = 1 + eps cos(n theta)
// about R = 1 has Ra = 2 eps/pi and rms = eps/sqrt(2) and D_n = eps; the three central sections
// of a 2:1:1 spheroid (two 2:1 ellipses and a unit circle, uniform in polar angle) against
// R_eq = 2^(1/3) give Ra = 0.279367, rms = 0.328368 (numerical quadrature of the exact profiles).
#include "dem_micro/shapes/icosphere.hpp"
#include "dem_micro/shapes/section_profile.hpp"
#include "dem_micro/shapes/shape_metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace admix::dem::shapes {
namespace {

std::vector<double> cosine_profile(double eps, int n, int samples, double phase = 0.0) {
  std::vector<double> r(static_cast<size_t>(samples));
  for (int k = 0; k < samples; ++k) r[k] = 1.0 + eps * std::cos(n * 2.0 * std::numbers::pi * k / samples - phase);
  return r;
}

TEST(SectionProfile, CosineProfileRoughnessClosedForm) {
  for (int n : {2, 8, 30, 60}) {
    const double eps = 0.05;
    const auto r = cosine_profile(eps, n, 4096);
    const ProfileRoughness rough = profile_roughness(r, 1.0);
    EXPECT_NEAR(rough.ra, 2.0 * eps / std::numbers::pi, 1e-5) << "n = " << n;
    EXPECT_NEAR(rough.rms, eps / std::sqrt(2.0), 1e-12) << "n = " << n;
  }
}

TEST(SectionProfile, FourierDescriptorsRecoverAmplitudeWhateverThePhase) {
  auto r = cosine_profile(0.03, 5, 1024, 0.7);
  const auto extra = cosine_profile(0.01, 12, 1024, 2.1);
  for (size_t k = 0; k < r.size(); ++k) r[k] += extra[k] - 1.0;
  const auto d = fourier_descriptors(r, 20);
  EXPECT_NEAR(d[5], 0.03, 1e-12);
  EXPECT_NEAR(d[12], 0.01, 1e-12);
  EXPECT_NEAR(d[3], 0.0, 1e-12);
  EXPECT_NEAR(d[0], 1.0, 0.0);
}

TEST(SectionProfile, SphereSectionIsTheRadius) {
  const auto r = central_section_profile(make_icosphere(5), Vec3::Zero(), Vec3::UnitX(), Vec3::UnitY(), 720);
  for (double v : r) {
    EXPECT_LE(v, 1.0 + 1e-12);
    EXPECT_GT(v, 0.999);  // chords of a 2-degree mesh sag by at most 1 - cos(1 deg)
  }
}

TEST(SectionProfile, SpheroidSectionsRaAndRms) {
  // a = 2 along z; every coordinate plane is a principal plane.
  const TriangleMesh mesh = make_ellipsoid_mesh(1.0, 1.0, 2.0, 6);
  const SectionSummary s = measure_sections(mesh, Vec3::Zero(), Mat3::Identity(), std::cbrt(2.0), 4096, 8);
  EXPECT_NEAR(s.ra, 0.279367, 0.001 * 0.279367);
  EXPECT_NEAR(s.rms, 0.328368, 0.001 * 0.328368);
  // Through the metric code (R_eq from the mesh volume): within 0.5 %.
  const ShapeMetrics m = compute_shape_metrics(mesh);
  EXPECT_NEAR(m.ra, 0.279367, 0.005 * 0.279367);
  EXPECT_NEAR(m.rms, 0.328368, 0.005 * 0.328368);
}

TEST(SectionProfile, EllipseSectionDescriptorD2) {
  // r(theta) of an ellipse with small eccentricity: r ~ r0 (1 + D2 cos 2 theta) with
  // D2 = (a - b)/(a + b) to first order; for a/b = 1.02 the second-order error is < 1e-4.
  const TriangleMesh mesh = make_ellipsoid_mesh(1.02, 1.0, 1.0, 6);
  const auto r = central_section_profile(mesh, Vec3::Zero(), Vec3::UnitX(), Vec3::UnitY(), 2048);
  const auto d = fourier_descriptors(r, 4);
  EXPECT_NEAR(d[2], 0.02 / 2.02, 1e-4);
}

TEST(SectionProfileErrors, BadInputs) {
  EXPECT_THROW(profile_roughness({}, 1.0), ShapeError);
  EXPECT_THROW(fourier_descriptors(std::vector<double>(10, 1.0), 10), ShapeError);
  EXPECT_THROW(central_section_profile(make_icosphere(2), Vec3::Zero(), Vec3::UnitX(), Vec3::UnitY(), 4), ShapeError);
  // A centre outside the body: no ray finds the boundary in every direction.
  EXPECT_THROW(central_section_profile(make_icosphere(3), Vec3(3.0, 0.0, 0.0), Vec3::UnitX(), Vec3::UnitY(), 64),
               ShapeError);
}

}  // namespace
}  // namespace admix::dem::shapes

// SPDX-License-Identifier: MIT
// Tests of the carrier segment volume and the normalised peak size (DESIGN.md §4): a unit cube
// cut by oblique planes gives the exact half (1/2) and corner tetrahedron (1/48); an icosphere cut
// at depth h matches the spherical cap pi h^2 (3R - h) / 3 within the mesh's own volume error,
// so the normalised peak size of a spherical carrier mesh is 1; and the distribution summary
// (mean, sd, type-7 quantiles) against hand-computed values.
#include "dem_micro/scenes/metrics.hpp"
#include "dem_micro/scenes/peak_size.hpp"
#include "dem_micro/shapes/icosphere.hpp"
#include "dem_micro/shapes/mesh_properties.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

namespace admix::dem {
namespace {

using V3 = Eigen::Vector3d;

shapes::TriangleMesh unit_cube() {
  shapes::TriangleMesh m;
  for (int k = 0; k < 8; ++k) m.vertices.emplace_back(k & 1, (k >> 1) & 1, (k >> 2) & 1);
  // Outward, counter-clockwise seen from outside.
  m.faces = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
             {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return m;
}

shapes::TriangleMesh sphere_mesh(double radius, int level) {
  shapes::TriangleMesh m = shapes::make_icosphere(level);
  for (auto& v : m.vertices) v *= radius;
  return m;
}

TEST(PeakSize, CubeCutByObliquePlanesIsExact) {
  const shapes::TriangleMesh cube = unit_cube();
  ASSERT_NEAR(shapes::mesh_mass_properties(cube).volume, 1.0, 1e-14);
  const V3 u = V3(1, 1, 1);
  EXPECT_NEAR(mesh_segment_volume(cube, u, 1.5), 0.5, 1e-14);         // through the centre
  EXPECT_NEAR(mesh_segment_volume(cube, u, 2.5), 1.0 / 48.0, 1e-14);  // the corner (1,1,1): legs 1/2
  EXPECT_NEAR(mesh_segment_volume(cube, u, -1.0), 1.0, 1e-14);        // the whole body
  EXPECT_EQ(mesh_segment_volume(cube, u, 3.5), 0.0);
  // A plane parallel to faces: a slab of thickness 0.3.
  EXPECT_NEAR(mesh_segment_volume(cube, V3(0, 0, 1), 0.7), 0.3, 1e-14);
  // Both sides add up to the whole for any plane.
  const V3 w(0.3, -0.8, 0.2);
  EXPECT_NEAR(mesh_segment_volume(cube, w, 0.05) + mesh_segment_volume(cube, -w, -0.05), 1.0, 1e-14);
  EXPECT_THROW(mesh_segment_volume(cube, V3::Zero(), 0.0), std::invalid_argument);
}

TEST(PeakSize, IcosphereSegmentMatchesSphericalCap) {
  const double R = 50e-6;
  const shapes::TriangleMesh mesh = sphere_mesh(R, 5);  // 10242 vertices, about 2 degrees
  // The inscribed polyhedron's volume deficit bounds the error of any cap of it.
  const double v_mesh = shapes::mesh_mass_properties(mesh).volume;
  const double deficit = 1.0 - v_mesh / (4.0 / 3.0 * std::numbers::pi * R * R * R);
  ASSERT_GT(deficit, 0.0);
  ASSERT_LT(deficit, 1e-3);
  const V3 u = V3(0.3, -0.5, 0.81).normalized();
  for (double h_over_r : {0.2, 0.5, 1.0, 1.5, 1.9}) {
    const double h = h_over_r * R;
    const double cap = std::numbers::pi * h * h * (3.0 * R - h) / 3.0;
    EXPECT_NEAR(spherical_cap_volume(R, h), cap, 1e-15 * cap);
    EXPECT_NEAR(mesh_segment_volume(mesh, u, R - h) / cap, 1.0, 4.0 * deficit) << "h/R = " << h_over_r;
    // The peak size measures depth from the mesh's own extreme point, as the scene does.
    const double cut = mesh_extent(mesh, u) - h;
    EXPECT_NEAR(normalised_peak_size(mesh, u, cut, R), 1.0, 4.0 * deficit) << "h/R = " << h_over_r;
  }
  EXPECT_TRUE(std::isnan(normalised_peak_size(mesh, u, mesh_extent(mesh, u) + 1e-9, R)));
}

TEST(PeakSize, ProlateTipIsSmallerThanSphereAndSideLarger) {
  // A 2:1:1 spheroid of the same volume as a sphere R: hit on the tip the engaged segment is
  // narrower than the sphere's cap (peak size < 1), hit on the side it is wider (> 1). For a
  // spheroid (semi-axes a along u, b across) the segment of depth h is pi b^2 h^2 (3a - h) / (3 a^2).
  const double b = 1.0, a = 2.0;
  const double R = std::cbrt(a * b * b);
  shapes::TriangleMesh m = shapes::make_ellipsoid_mesh(a, b, b, 6);
  const double h = 0.2;
  const double tip = normalised_peak_size(m, V3(1, 0, 0), mesh_extent(m, V3(1, 0, 0)) - h, R);
  const double expected_tip = (std::numbers::pi * b * b * h * h * (3 * a - h) / (3 * a * a)) / spherical_cap_volume(R, h);
  EXPECT_NEAR(tip, expected_tip, 5e-3 * expected_tip);
  EXPECT_LT(tip, 1.0);
  const double side = normalised_peak_size(m, V3(0, 1, 0), mesh_extent(m, V3(0, 1, 0)) - h, R);
  EXPECT_GT(side, 1.0);
}

TEST(Distribution, MeanSdAndType7Quantiles) {
  const std::vector<double> v{4.0, 1.0, 3.0, 2.0, std::nan("")};
  const Distribution d = summarise(v);
  EXPECT_EQ(d.count, 4);
  EXPECT_DOUBLE_EQ(d.mean, 2.5);
  EXPECT_DOUBLE_EQ(d.sd, std::sqrt(5.0 / 3.0));  // sum of squares 5, n - 1 = 3
  EXPECT_DOUBLE_EQ(d.min, 1.0);
  EXPECT_DOUBLE_EQ(d.q25, 1.75);  // rank 0.75 between 1 and 2
  EXPECT_DOUBLE_EQ(d.median, 2.5);
  EXPECT_DOUBLE_EQ(d.q75, 3.25);
  EXPECT_DOUBLE_EQ(d.max, 4.0);
  const Distribution one = summarise(std::vector<double>{0.7});
  EXPECT_EQ(one.sd, 0.0);
  EXPECT_EQ(one.median, 0.7);
  EXPECT_TRUE(std::isnan(summarise(std::vector<double>{}).mean));
}

}  // namespace
}  // namespace admix::dem

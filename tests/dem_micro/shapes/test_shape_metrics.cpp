// SPDX-License-Identifier: MIT
// Shape metrics against analytic ellipsoids: Wadell sphericity (2:1:1 -> 0.928739, 3:2:1 ->
// 0.848842, from the exact ellipsoid areas), volume 4/3 pi abc and inertia V/5 (b^2 + c^2) per
// unit density, principal dimensions, convexity of a convex body, roundness of a sphere, and the
// mesh checks (closed, star-shaped).
#include "dem_micro/shapes/convex_hull.hpp"
#include "dem_micro/shapes/icosphere.hpp"
#include "dem_micro/shapes/mesh_properties.hpp"
#include "dem_micro/shapes/shape_metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace admix::dem::shapes {
namespace {

constexpr int kLevel = 6;  // 40962 vertices, about 1 degree spacing

TEST(ShapeMetrics, SphericityOfProlateSpheroid211) {
  const ShapeMetrics m = compute_shape_metrics(make_ellipsoid_mesh(2.0, 1.0, 1.0, kLevel));
  EXPECT_NEAR(m.sphericity, 0.928739, 0.002 * 0.928739);
}

TEST(ShapeMetrics, SphericityOfTriaxialEllipsoid321) {
  const ShapeMetrics m = compute_shape_metrics(make_ellipsoid_mesh(3.0, 2.0, 1.0, kLevel));
  EXPECT_NEAR(m.sphericity, 0.848842, 0.002 * 0.848842);
}

TEST(ShapeMetrics, VolumeAndInertiaOfEllipsoidMatchAnalytic) {
  const double a = 3.0, b = 2.0, c = 1.0;
  const MassProperties mp = mesh_mass_properties(make_ellipsoid_mesh(a, b, c, kLevel));
  const double v = 4.0 / 3.0 * std::numbers::pi * a * b * c;
  EXPECT_NEAR(mp.volume, v, 0.005 * v);
  EXPECT_NEAR(mp.inertia(0, 0), v / 5.0 * (b * b + c * c), 0.005 * v / 5.0 * (b * b + c * c));
  EXPECT_NEAR(mp.inertia(1, 1), v / 5.0 * (a * a + c * c), 0.005 * v / 5.0 * (a * a + c * c));
  EXPECT_NEAR(mp.inertia(2, 2), v / 5.0 * (a * a + b * b), 0.005 * v / 5.0 * (a * a + b * b));
  EXPECT_NEAR(mp.inertia(0, 1), 0.0, 1e-9 * v);
  EXPECT_NEAR(mp.centroid.norm(), 0.0, 1e-12);
}

TEST(ShapeMetrics, InertiaIsTranslationInvariantAboutTheCentroid) {
  TriangleMesh mesh = make_ellipsoid_mesh(2.0, 1.0, 0.5, 4);
  const MassProperties ref = mesh_mass_properties(mesh);
  for (auto& v : mesh.vertices) v += Vec3(5.0, -3.0, 7.0);
  const MassProperties moved = mesh_mass_properties(mesh);
  EXPECT_NEAR((moved.centroid - Vec3(5.0, -3.0, 7.0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((moved.inertia - ref.inertia).norm(), 0.0, 1e-10 * ref.inertia.norm());
}

TEST(ShapeMetrics, PrincipalDimensionsElongationFlatness) {
  // Long axis along z, where the icosphere has vertices; the others are spanned to < 0.1 %.
  const ShapeMetrics m = compute_shape_metrics(make_ellipsoid_mesh(1.0, 2.0, 4.0, kLevel));
  EXPECT_NEAR(m.length, 8.0, 1e-9);
  EXPECT_NEAR(m.width, 4.0, 0.004);
  EXPECT_NEAR(m.thickness, 2.0, 0.002);
  EXPECT_NEAR(m.elongation, 0.5, 0.001);
  EXPECT_NEAR(m.flatness, 0.5, 0.001);
  // The longest dimension belongs to the smallest principal moment, whose axis is z.
  EXPECT_NEAR(std::abs(m.principal.axes.col(0).z()), 1.0, 1e-9);
}

TEST(ShapeMetrics, ConvexBodyHasConvexityOneAndSphereRoundnessOne) {
  const ShapeMetrics e = compute_shape_metrics(make_ellipsoid_mesh(2.0, 1.0, 1.0, 5));
  EXPECT_NEAR(e.convexity, 1.0, 1e-9);
  EXPECT_NEAR(e.hull_volume, e.volume, 1e-9 * e.volume);
  const ShapeMetrics s = compute_shape_metrics(make_icosphere(5));
  EXPECT_NEAR(s.roundness, 1.0, 1e-3);
  EXPECT_NEAR(s.sphericity, 1.0, 1e-3);
  // A 2:1:1 spheroid has tangent spheres from b^2/a = 0.5 (tips) to 1 (equator): less round.
  EXPECT_LT(e.roundness, 0.95);
  EXPECT_GT(e.roundness, 0.5);
}

TEST(ShapeMetrics, DentedBodyHasConvexityBelowOne) {
  // Pull the +z cap of a sphere in: still star-shaped, no longer convex.
  TriangleMesh mesh = make_icosphere(4);
  for (auto& v : mesh.vertices) {
    if (v.z() > 0.8) v *= 0.85;
  }
  const ShapeMetrics m = compute_shape_metrics(mesh);
  EXPECT_LT(m.convexity, 0.999);
  EXPECT_GT(m.convexity, 0.9);
}

TEST(ShapeMetrics, HullVolumeDoesNotDependOnPointOrder) {
  // Bit-identical whatever the input order (the result must not change with thread scheduling).
  TriangleMesh mesh = make_ellipsoid_mesh(2.0, 1.3, 0.7, 4);
  for (size_t i = 0; i < mesh.vertices.size(); ++i) mesh.vertices[i] *= 1.0 + 0.05 * std::sin(7.0 * i);
  std::vector<Vec3> reversed(mesh.vertices.rbegin(), mesh.vertices.rend());
  EXPECT_EQ(convex_hull_volume(mesh.vertices), convex_hull_volume(reversed));
  EXPECT_LE(mesh_mass_properties(mesh).volume, convex_hull_volume(mesh.vertices));
}

TEST(ShapeMetricsErrors, OpenMeshIsRejected) {
  TriangleMesh mesh = make_icosphere(2);
  mesh.faces.pop_back();
  EXPECT_THROW(check_closed(mesh), ShapeError);
  EXPECT_THROW(compute_shape_metrics(mesh), ShapeError);
}

TEST(ShapeMetricsErrors, InvertedOrientationIsRejected) {
  TriangleMesh mesh = make_icosphere(2);
  for (auto& f : mesh.faces) std::swap(f[1], f[2]);
  EXPECT_THROW(check_closed(mesh), ShapeError);
}

TEST(ShapeMetricsErrors, NonStarShapedMeshIsRejected) {
  // Push one vertex through the centre: the mesh stays closed but its faces fold over.
  TriangleMesh mesh = make_icosphere(3);
  mesh.vertices[0] *= -0.5;
  EXPECT_NO_THROW(check_closed(mesh));
  EXPECT_THROW(check_star_shaped(mesh, mesh_mass_properties(mesh).centroid), ShapeError);
  EXPECT_THROW(compute_shape_metrics(mesh), ShapeError);
}

}  // namespace
}  // namespace admix::dem::shapes

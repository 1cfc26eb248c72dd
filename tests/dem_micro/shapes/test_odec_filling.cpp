// SPDX-License-Identifier: MIT
// ODEC filling (Ferellec & McDowell 2010) on a 2:1:1 prolate spheroid (a = 2, b = 1): the tangent
// sphere at the tip has the tip's radius of curvature b^2/a = 0.5, at the equator the sphere
// tangent there is the unit sphere (radius b = 1); a full filling stays inside the body, covers
// it closely, is seeded and deterministic; containment removal; errors.
#include "dem_micro/shapes/icosphere.hpp"
#include "dem_micro/shapes/mesh_properties.hpp"
#include "dem_micro/shapes/odec_filling.hpp"
#include "dem_micro/shapes/union_grid.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace admix::dem::shapes {
namespace {

// Long axis along z, where the icosphere has its poles; level-6 vertices also lie on z = 0.
TriangleMesh spheroid() { return make_ellipsoid_mesh(1.0, 1.0, 2.0, 6); }

int vertex_nearest(const TriangleMesh& mesh, const Vec3& p) {
  int best = 0;
  for (size_t i = 0; i < mesh.vertices.size(); ++i) {
    if ((mesh.vertices[i] - p).norm() < (mesh.vertices[best] - p).norm()) best = static_cast<int>(i);
  }
  return best;
}

TEST(OdecFilling, TipSphereHasTheTipCurvatureRadius) {
  const TriangleMesh mesh = spheroid();
  const auto normals = vertex_normals(mesh);
  const int tip = vertex_nearest(mesh, Vec3(0.0, 0.0, 2.0));
  ASSERT_NEAR(mesh.vertices[tip].z(), 2.0, 1e-12);
  EXPECT_NEAR(inscribed_tangent_radius(mesh.vertices, tip, -normals[tip]), 0.5, 0.005);
}

TEST(OdecFilling, EquatorSphereIsTheUnitSphere) {
  const TriangleMesh mesh = spheroid();
  const auto normals = vertex_normals(mesh);
  const int eq = vertex_nearest(mesh, Vec3(1.0, 0.0, 0.0));
  ASSERT_NEAR(mesh.vertices[eq].z(), 0.0, 1e-12);
  EXPECT_NEAR(inscribed_tangent_radius(mesh.vertices, eq, -normals[eq]), 1.0, 0.01);
}

TEST(OdecFilling, FillingStaysInsideAndCovers) {
  const TriangleMesh mesh = make_ellipsoid_mesh(1.0, 1.0, 2.0, 5);
  OdecDef def;
  def.skip_distance = 0.02;
  def.min_radius = 0.05;
  def.max_spheres = 400;
  def.seed = 5;
  const OdecResult r = odec_fill(mesh, def);
  ASSERT_FALSE(r.spheres.radii.empty());
  double largest = 0.0;
  for (size_t i = 0; i < r.spheres.radii.size(); ++i) {
    largest = std::max(largest, r.spheres.radii[i]);
    // Every sphere lies inside the spheroid: its centre is inside with clearance r (up to the
    // mesh's chord sag).
    const Vec3 c = r.spheres.centres[i];
    EXPECT_LT(c.x() * c.x() + c.y() * c.y() + c.z() * c.z() / 4.0, 1.0);
    EXPECT_LE(r.spheres.radii[i], 1.0 + 1e-3);
    EXPECT_GE(r.spheres.radii[i], def.min_radius);
  }
  EXPECT_NEAR(largest, 1.0, 0.01);
  const UnionComparison cmp = compare_union_with_mesh(r.spheres, mesh, 96);
  EXPECT_LT(cmp.volume_ratio, 1.01);
  EXPECT_GT(cmp.volume_ratio, 0.95);
  EXPECT_GT(cmp.dice, 0.97);
  EXPECT_LT(r.uncovered_area_fraction, 0.05);
  // Deterministic for a seed.
  const OdecResult again = odec_fill(mesh, def);
  EXPECT_EQ(again.spheres.radii, r.spheres.radii);
}

TEST(OdecFilling, BudgetAndAreaTargetStop) {
  const TriangleMesh mesh = make_ellipsoid_mesh(1.0, 1.0, 2.0, 4);
  OdecDef def;
  def.skip_distance = 0.01;
  def.min_radius = 0.05;
  def.max_spheres = 10;
  const OdecResult r = odec_fill(mesh, def);
  EXPECT_EQ(r.stop, OdecStop::SphereBudget);
  EXPECT_LE(static_cast<int>(r.spheres.radii.size()), 10);
  def.max_spheres = 1000;
  def.uncovered_area_target = 0.3;
  const OdecResult t = odec_fill(mesh, def);
  EXPECT_EQ(t.stop, OdecStop::CoveredArea);
  EXPECT_LE(t.uncovered_area_fraction, 0.3);
}

TEST(OdecFilling, ContainedSpheresAreRemoved) {
  SphereSet s;
  s.centres = {Vec3(0, 0, 0), Vec3(0.2, 0, 0), Vec3(1.5, 0, 0), Vec3(0, 0, 0)};
  s.radii = {1.0, 0.5, 0.6, 1.0};
  int removed = 0;
  const SphereSet out = remove_contained_spheres(s, 1e-9, &removed);
  EXPECT_EQ(removed, 2);  // the small inner sphere and the duplicate
  ASSERT_EQ(out.radii.size(), 2u);
  EXPECT_EQ(out.radii[0], 1.0);
  EXPECT_EQ(out.radii[1], 0.6);
}

TEST(OdecFillingErrors, EmptySphereSetAndBadControls) {
  const TriangleMesh mesh = make_ellipsoid_mesh(1.0, 1.0, 2.0, 3);
  OdecDef def;
  def.min_radius = 5.0;  // larger than any inscribed sphere
  EXPECT_THROW(odec_fill(mesh, def), ShapeError);
  OdecDef bad;
  bad.max_spheres = 0;
  EXPECT_THROW(odec_fill(mesh, bad), ShapeError);
  TriangleMesh open = mesh;
  open.faces.pop_back();
  EXPECT_THROW(odec_fill(open, OdecDef{}), ShapeError);
}

}  // namespace
}  // namespace admix::dem::shapes

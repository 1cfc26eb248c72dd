// SPDX-License-Identifier: MIT
// Grid integration of sphere unions and meshes. Two spheres R1 = 1 at the origin and R2 = 0.5 at
// (0, 0, 1): the lens formula gives V = 4.4996770 and centroid z = 0.0795455 (summing the sphere
// volumes would give 4.712); a single sphere has (8 pi/15) R^5 per unit density about each axis;
// a mesh voxelised on the same grid has its exact volume, and its Dice with itself is 1.
#include "dem_micro/shapes/icosphere.hpp"
#include "dem_micro/shapes/union_grid.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace admix::dem::shapes {
namespace {

TEST(UnionGrid, TwoOverlappingSpheres) {
  SphereSet s;
  s.centres = {Vec3::Zero(), Vec3(0.0, 0.0, 1.0)};
  s.radii = {1.0, 0.5};
  const MassProperties mp = sphere_union_mass_properties(s, 160);
  EXPECT_NEAR(mp.volume, 4.4996770, 0.005 * 4.4996770);
  EXPECT_NEAR(mp.centroid.z(), 0.0795455, 0.005 * 0.0795455);
  EXPECT_NEAR(mp.centroid.x(), 0.0, 1e-9);
}

TEST(UnionGrid, SingleSphereInertia) {
  SphereSet s;
  s.centres = {Vec3(0.3, -0.2, 0.1)};
  s.radii = {2.0};
  const MassProperties mp = sphere_union_mass_properties(s, 128);
  const double v = 4.0 / 3.0 * std::numbers::pi * 8.0;
  const double i = 8.0 * std::numbers::pi / 15.0 * 32.0;
  EXPECT_NEAR(mp.volume, v, 0.005 * v);
  EXPECT_NEAR((mp.centroid - s.centres[0]).norm(), 0.0, 1e-3);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(mp.inertia(k, k), i, 0.01 * i);
  EXPECT_NEAR(mp.inertia(0, 1), 0.0, 1e-3 * i);
}

TEST(UnionGrid, MeshVoxelisationVolumeAndSelfDice) {
  // Sphere mesh vs the sphere it approximates, and an ellipsoid against its own mesh volume.
  const TriangleMesh mesh = make_ellipsoid_mesh(1.0, 1.0, 1.0, 5);
  SphereSet s;
  s.centres = {Vec3::Zero()};
  s.radii = {1.0};
  const UnionComparison cmp = compare_union_with_mesh(s, mesh, 128);
  EXPECT_NEAR(cmp.mesh_grid_volume, cmp.mesh_volume, 0.005 * cmp.mesh_volume);
  EXPECT_NEAR(cmp.dice, 1.0, 0.01);
  EXPECT_NEAR(cmp.volume_ratio, 1.0, 0.01);
  const TriangleMesh ell = make_ellipsoid_mesh(2.0, 1.0, 0.7, 5);
  Vec3 lo = Vec3::Constant(-2.0), hi = Vec3::Constant(2.0);
  const GridBox box = grid_around(lo, hi, 128);
  const auto occ = voxelize_mesh(ell, box);
  const MassProperties g = grid_mass_properties(occ, box);
  const double v = 4.0 / 3.0 * std::numbers::pi * 2.0 * 0.7;
  EXPECT_NEAR(g.volume, v, 0.005 * v);
}

TEST(UnionGrid, GridAlignedVerticesAreCountedOnce) {
  // An octahedron whose vertices and edges lie exactly on cell-centre lines: the top-left rule
  // must keep the crossing count even. Volume 4/3 for unit half-diagonals.
  TriangleMesh oct;
  oct.vertices = {Vec3(1, 0, 0), Vec3(-1, 0, 0), Vec3(0, 1, 0), Vec3(0, -1, 0), Vec3(0, 0, 1), Vec3(0, 0, -1)};
  oct.faces = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  GridBox box;
  box.spacing = 0.05;
  box.nx = box.ny = box.nz = 50;
  // Column lines through multiples of 0.05 in x and y (through the vertices and along the
  // edges); along z the centres are offset by half a cell, so no surface passes through one.
  box.origin = Vec3(-1.275, -1.275, -1.25);
  const MassProperties g = grid_mass_properties(voxelize_mesh(oct, box), box);
  EXPECT_NEAR(g.volume, 4.0 / 3.0, 0.02);
  EXPECT_NEAR(g.centroid.norm(), 0.0, 1e-3);
}

TEST(UnionGridErrors, EmptySetAndBadGrid) {
  EXPECT_THROW(sphere_union_mass_properties(SphereSet{}, 64), ShapeError);
  SphereSet s;
  s.centres = {Vec3::Zero()};
  s.radii = {1.0};
  EXPECT_THROW(sphere_union_mass_properties(s, 2), ShapeError);
  s.radii = {-1.0};
  EXPECT_THROW(sphere_union_mass_properties(s, 64), ShapeError);
}

}  // namespace
}  // namespace admix::dem::shapes

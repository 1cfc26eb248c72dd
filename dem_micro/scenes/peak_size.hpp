// SPDX-License-Identifier: MIT
// Normalised peak size of an impact (DESIGN.md §4 "Shape metrics"): the volume of the carrier
// segment engaged in a collision, cut off by the plane at the agglomerate's deepest penetration
// (normal to the impact direction), divided by the volume of the cap that the same plane, at the
// same penetration depth h, cuts off a sphere of the carrier's volume-equivalent radius R_eq:
//   V_cap(h) = pi h^2 (3 R_eq - h) / 3   (0 <= h <= 2 R_eq; the whole sphere beyond).
// A blunt face (large engaged volume) gives > 1, a sharp peak or a tip < 1, a sphere 1.
#pragma once

#include "dem_micro/shapes/triangle_mesh.hpp"

namespace admix::dem {

// Volume of the part of a closed, outward-oriented triangle mesh on the side u.x >= offset of the
// plane u.x = offset (u need not be normalised: the plane is scaled with it). Divergence theorem
// on the clipped solid: its boundary is the clipped faces plus the cap polygon in the plane; with
// the reference point of the signed tetrahedra on the plane, the cap's flux x.n is zero, so only
// the clipped faces contribute and the cap polygon (possibly several loops, not convex) never has
// to be built. Exact for the polyhedron.
double mesh_segment_volume(const shapes::TriangleMesh& mesh, const Eigen::Vector3d& u, double offset);

// pi h^2 (3R - h) / 3 for h in [0, 2R]; 0 below, the sphere volume above. R > 0.
double spherical_cap_volume(double radius, double h);

// The extent of the mesh along the unit vector u: max over vertices of u.x.
double mesh_extent(const shapes::TriangleMesh& mesh, const Eigen::Vector3d& u);

// Normalised peak size for a carrier mesh (posed in the frame of u), the unit vector u pointing
// from the carrier towards where the agglomerate came from (minus its velocity direction), and
// the plane u.x = cut at the deepest penetration: the depth is h = mesh_extent(u) - cut, and the
// result is mesh_segment_volume(u, cut) / spherical_cap_volume(R_eq, h). NaN for h <= 0 (no
// engagement: 0/0).
double normalised_peak_size(const shapes::TriangleMesh& mesh, const Eigen::Vector3d& u, double cut,
                            double equivalent_radius);

}  // namespace admix::dem

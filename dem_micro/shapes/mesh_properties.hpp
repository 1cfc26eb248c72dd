// SPDX-License-Identifier: MIT
// Integral properties of a closed, outward-oriented triangle mesh and the checks that make them
// meaningful. Volume, centroid and second moments come from signed tetrahedra (origin, face):
// V_f = a.(b x c)/6 and  int x x^T dV = V_f/20 (a a^T + b b^T + c c^T + s s^T), s = a + b + c
// (the standard tetrahedron moment formula, e.g. Tonon 2004, J. Math. Stat. 1:8-11).
#pragma once

#include "dem_micro/shapes/triangle_mesh.hpp"

#include <vector>

namespace admix::dem::shapes {

// Volume (m^3), centroid, and the inertia tensor about the centroid per unit density (m^5;
// multiply by the density for kg m^2). Also used for grid-integrated sphere unions.
struct MassProperties {
  double volume = 0.0;
  Vec3 centroid = Vec3::Zero();
  Mat3 inertia = Mat3::Zero();
};

MassProperties mesh_mass_properties(const TriangleMesh& mesh);
double mesh_area(const TriangleMesh& mesh);

// Principal moments (ascending) and axes (columns, right-handed) of an inertia tensor.
struct PrincipalFrame {
  Vec3 moments = Vec3::Zero();
  Mat3 axes = Mat3::Identity();
};
PrincipalFrame principal_frame(const Mat3& inertia);

// ShapeError unless every edge is shared by exactly two faces traversed in opposite directions
// (closed, consistently oriented, manifold), indices are in range, and the volume is positive
// (outward normals).
void check_closed(const TriangleMesh& mesh);

// ShapeError unless every face faces away from `centre` ((a - centre).n_f > 0): together with
// closedness this makes the mesh star-shaped from `centre` (every ray from it leaves once).
void check_star_shaped(const TriangleMesh& mesh, const Vec3& centre);

// Outward unit normal (Max 1999 weights, exact on a sphere) and one third of the adjacent face
// area at each vertex.
std::vector<Vec3> vertex_normals(const TriangleMesh& mesh);
std::vector<double> vertex_areas(const TriangleMesh& mesh);

}  // namespace admix::dem::shapes

// SPDX-License-Identifier: MIT
// Signed-tetrahedron mass properties, area, principal frame and mesh validity checks.
#include "dem_micro/shapes/mesh_properties.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cstdint>
#include <string>
#include <unordered_map>

namespace admix::dem::shapes {

MassProperties mesh_mass_properties(const TriangleMesh& mesh) {
  // Accumulate about a reference point inside the bounding box so that large offsets of the
  // mesh from the origin do not cost precision.
  Vec3 ref = Vec3::Zero();
  for (const auto& v : mesh.vertices) ref += v;
  if (!mesh.vertices.empty()) ref /= static_cast<double>(mesh.vertices.size());
  double volume = 0.0;
  Vec3 first = Vec3::Zero();
  Mat3 second = Mat3::Zero();
  for (const auto& f : mesh.faces) {
    const Vec3 a = mesh.vertices[f[0]] - ref, b = mesh.vertices[f[1]] - ref, c = mesh.vertices[f[2]] - ref;
    const double v = a.dot(b.cross(c)) / 6.0;
    const Vec3 s = a + b + c;
    volume += v;
    first += v * s / 4.0;
    second += v / 20.0 * (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
  }
  MassProperties out;
  out.volume = volume;
  if (volume == 0.0) return out;
  const Vec3 c = first / volume;
  out.centroid = ref + c;
  const Mat3 central = second - volume * c * c.transpose();  // int (x-c)(x-c)^T dV
  out.inertia = central.trace() * Mat3::Identity() - central;
  return out;
}

double mesh_area(const TriangleMesh& mesh) {
  double area = 0.0;
  for (const auto& f : mesh.faces) {
    area += 0.5 * (mesh.vertices[f[1]] - mesh.vertices[f[0]]).cross(mesh.vertices[f[2]] - mesh.vertices[f[0]]).norm();
  }
  return area;
}

PrincipalFrame principal_frame(const Mat3& inertia) {
  Eigen::SelfAdjointEigenSolver<Mat3> solver(inertia);  // eigenvalues ascending
  PrincipalFrame out;
  out.moments = solver.eigenvalues();
  out.axes = solver.eigenvectors();
  if (out.axes.determinant() < 0.0) out.axes.col(2) = -out.axes.col(2);
  return out;
}

void check_closed(const TriangleMesh& mesh) {
  if (mesh.faces.size() < 4 || mesh.vertices.size() < 4) {
    throw ShapeError("mesh is not closed: " + std::to_string(mesh.faces.size()) + " faces, " +
                     std::to_string(mesh.vertices.size()) + " vertices (a closed mesh needs at least 4 of each)");
  }
  const auto nv = static_cast<std::int64_t>(mesh.vertices.size());
  // Directed edge (i -> j) counted +1, its reverse -1 under the undirected key; a closed,
  // consistently oriented mesh has every undirected edge used exactly once each way.
  struct Use {
    int forward = 0;
    int backward = 0;
  };
  std::unordered_map<std::uint64_t, Use> edges;
  edges.reserve(mesh.faces.size() * 2);
  for (size_t fi = 0; fi < mesh.faces.size(); ++fi) {
    const auto& f = mesh.faces[fi];
    for (int k = 0; k < 3; ++k) {
      const int i = f[k], j = f[(k + 1) % 3];
      if (i < 0 || j < 0 || i >= nv || j >= nv || i == j) {
        throw ShapeError("mesh face " + std::to_string(fi) + " has an invalid or repeated vertex index");
      }
      const std::uint64_t lo = static_cast<std::uint64_t>(std::min(i, j)), hi = static_cast<std::uint64_t>(std::max(i, j));
      Use& u = edges[(lo << 32) | hi];
      (i < j ? u.forward : u.backward) += 1;
    }
  }
  for (const auto& [key, use] : edges) {
    if (use.forward != 1 || use.backward != 1) {
      const auto i = static_cast<long long>(key >> 32), j = static_cast<long long>(key & 0xffffffffu);
      throw ShapeError("mesh is not closed: edge (" + std::to_string(i) + ", " + std::to_string(j) + ") is used by " +
                       std::to_string(use.forward + use.backward) +
                       " faces (a closed, consistently oriented mesh needs exactly two, in opposite directions)");
    }
  }
  const double volume = mesh_mass_properties(mesh).volume;
  if (!(volume > 0.0)) {
    throw ShapeError("mesh encloses a non-positive volume (" + std::to_string(volume) +
                     "): faces must be counter-clockwise seen from outside");
  }
}

void check_star_shaped(const TriangleMesh& mesh, const Vec3& centre) {
  for (size_t fi = 0; fi < mesh.faces.size(); ++fi) {
    const auto& f = mesh.faces[fi];
    const Vec3 a = mesh.vertices[f[0]] - centre, b = mesh.vertices[f[1]] - centre, c = mesh.vertices[f[2]] - centre;
    // Six times the signed volume of the cone from the centre; zero or negative means the face
    // is seen edge-on or from behind, so some ray from the centre crosses the surface 3 times.
    const double six_v = a.dot(b.cross(c));
    const double scale = a.norm() * b.norm() * c.norm();
    if (!(six_v > 1e-12 * scale)) {
      throw ShapeError("mesh is not star-shaped from its centroid: face " + std::to_string(fi) +
                       " is seen from behind or edge-on from (" + std::to_string(centre.x()) + ", " +
                       std::to_string(centre.y()) + ", " + std::to_string(centre.z()) + ")");
    }
  }
}

std::vector<Vec3> vertex_normals(const TriangleMesh& mesh) {
  // Max (1999), J. Graphics Tools 4(2):1-6: weight each face's corner by
  // sin(angle)/(|e1| |e2|), i.e. sum e1 x e2 / (|e1|^2 |e2|^2). Exact for vertices on a sphere,
  // which matters here: the ODEC radius at p is very sensitive to the tilt of the normal.
  std::vector<Vec3> n(mesh.vertices.size(), Vec3::Zero());
  for (const auto& f : mesh.faces) {
    for (int k = 0; k < 3; ++k) {
      const Vec3& p = mesh.vertices[f[k]];
      const Vec3 e1 = mesh.vertices[f[(k + 1) % 3]] - p, e2 = mesh.vertices[f[(k + 2) % 3]] - p;
      const double w = e1.squaredNorm() * e2.squaredNorm();
      if (w > 0.0) n[f[k]] += e1.cross(e2) / w;
    }
  }
  for (auto& v : n) {
    const double len = v.norm();
    if (len > 0.0) v /= len;
  }
  return n;
}

std::vector<double> vertex_areas(const TriangleMesh& mesh) {
  std::vector<double> a(mesh.vertices.size(), 0.0);
  for (const auto& f : mesh.faces) {
    const double fa = 0.5 * (mesh.vertices[f[1]] - mesh.vertices[f[0]]).cross(mesh.vertices[f[2]] - mesh.vertices[f[0]]).norm();
    for (int k = 0; k < 3; ++k) a[f[k]] += fa / 3.0;
  }
  return a;
}

}  // namespace admix::dem::shapes

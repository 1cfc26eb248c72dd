// SPDX-License-Identifier: MIT
// Geodesic icosphere by repeated 4:1 subdivision with projection onto the unit sphere.
#include "dem_micro/shapes/icosphere.hpp"

#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>
#include <unordered_map>

namespace admix::dem::shapes {
namespace {

// Orient a face so that its normal points away from the origin (all our spheres are centred).
std::array<int, 3> outward(const std::vector<Vec3>& v, std::array<int, 3> f) {
  const Vec3 n = (v[f[1]] - v[f[0]]).cross(v[f[2]] - v[f[0]]);
  if (n.dot(v[f[0]] + v[f[1]] + v[f[2]]) < 0.0) std::swap(f[1], f[2]);
  return f;
}

TriangleMesh icosahedron() {
  TriangleMesh m;
  const double z = 1.0 / std::sqrt(5.0);
  const double rho = 2.0 / std::sqrt(5.0);
  m.vertices.push_back(Vec3(0.0, 0.0, 1.0));  // 0: north pole
  for (int k = 0; k < 5; ++k) {               // 1..5: upper ring
    const double phi = 2.0 * std::numbers::pi * k / 5.0;
    m.vertices.push_back(Vec3(rho * std::cos(phi), rho * std::sin(phi), z));
  }
  for (int k = 0; k < 5; ++k) {  // 6..10: lower ring, turned by 36 deg
    const double phi = 2.0 * std::numbers::pi * k / 5.0 + std::numbers::pi / 5.0;
    m.vertices.push_back(Vec3(rho * std::cos(phi), rho * std::sin(phi), -z));
  }
  m.vertices.push_back(Vec3(0.0, 0.0, -1.0));  // 11: south pole
  for (int k = 0; k < 5; ++k) {
    const int u0 = 1 + k, u1 = 1 + (k + 1) % 5, l0 = 6 + k, l1 = 6 + (k + 1) % 5;
    m.faces.push_back(outward(m.vertices, {0, u0, u1}));
    m.faces.push_back(outward(m.vertices, {u0, l0, u1}));
    m.faces.push_back(outward(m.vertices, {u1, l0, l1}));
    m.faces.push_back(outward(m.vertices, {11, l1, l0}));
  }
  return m;
}

TriangleMesh subdivide(const TriangleMesh& in) {
  TriangleMesh out;
  out.vertices = in.vertices;
  out.faces.reserve(in.faces.size() * 4);
  std::unordered_map<std::uint64_t, int> midpoint;
  midpoint.reserve(in.faces.size() * 2);
  auto mid = [&](int i, int j) {
    const std::uint64_t lo = static_cast<std::uint64_t>(std::min(i, j));
    const std::uint64_t hi = static_cast<std::uint64_t>(std::max(i, j));
    const std::uint64_t key = (lo << 32) | hi;
    auto it = midpoint.find(key);
    if (it != midpoint.end()) return it->second;
    const int id = static_cast<int>(out.vertices.size());
    out.vertices.push_back((in.vertices[i] + in.vertices[j]).normalized());
    midpoint.emplace(key, id);
    return id;
  };
  for (const auto& f : in.faces) {
    const int a = mid(f[0], f[1]), b = mid(f[1], f[2]), c = mid(f[2], f[0]);
    // The four children keep the parent's orientation.
    out.faces.push_back({f[0], a, c});
    out.faces.push_back({f[1], b, a});
    out.faces.push_back({f[2], c, b});
    out.faces.push_back({a, b, c});
  }
  return out;
}

}  // namespace

TriangleMesh make_icosphere(int level) {
  if (level < 0 || level > 8) {
    throw ShapeError("icosphere level must be in [0, 8], got " + std::to_string(level));
  }
  TriangleMesh m = icosahedron();
  for (int l = 0; l < level; ++l) m = subdivide(m);
  return m;
}

double icosphere_spacing_deg(int level) {
  // Edge angle of the icosahedron: acos(1/sqrt(5)) = 63.435 deg.
  return std::acos(1.0 / std::sqrt(5.0)) * 180.0 / std::numbers::pi / std::ldexp(1.0, level);
}

int icosphere_level_for_degree(int n_max) {
  if (n_max < 1) throw ShapeError("highest spectral degree must be >= 1, got " + std::to_string(n_max));
  const double wanted = 60.0 / n_max;
  int level = 3;
  while (level < 7 && icosphere_spacing_deg(level) > wanted * 1.0001) ++level;
  return level;
}

TriangleMesh make_ellipsoid_mesh(double a, double b, double c, int level) {
  if (!(a > 0.0) || !(b > 0.0) || !(c > 0.0)) {
    throw ShapeError("ellipsoid semi-axes must be positive, got " + std::to_string(a) + ", " +
                     std::to_string(b) + ", " + std::to_string(c));
  }
  TriangleMesh m = make_icosphere(level);
  for (auto& v : m.vertices) v = Vec3(a * v.x(), b * v.y(), c * v.z());
  return m;
}

}  // namespace admix::dem::shapes

// SPDX-License-Identifier: MIT
// CGAL quickhull (convex_hull_3 into a Surface_mesh) and the hull's signed-tetrahedron volume.
#include "dem_micro/shapes/convex_hull.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/convex_hull_3.h>

#include <algorithm>
#include <array>
#include <string>

namespace admix::dem::shapes {

double convex_hull_volume(const std::vector<Vec3>& points) {
  using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
  using Point = Kernel::Point_3;
  using Mesh = CGAL::Surface_mesh<Point>;
  if (points.size() < 4) {
    throw ShapeError("convex hull needs at least 4 points, got " + std::to_string(points.size()));
  }
  std::vector<Point> pts;
  pts.reserve(points.size());
  Vec3 ref = Vec3::Zero();
  for (const auto& p : points) ref += p;
  ref /= static_cast<double>(points.size());
  for (const auto& p : points) pts.emplace_back(p.x() - ref.x(), p.y() - ref.y(), p.z() - ref.z());
  Mesh hull;
  CGAL::convex_hull_3(pts.begin(), pts.end(), hull);
  if (hull.number_of_faces() < 4) throw ShapeError("convex hull is degenerate (points are coplanar)");
  // CGAL's face order is not guaranteed to be the same from run to run; sum in a canonical order
  // (each face rotated to start at its lexicographically smallest vertex, faces sorted) so the
  // volume is bit-identical whenever the hull is.
  auto less = [](const Vec3& a, const Vec3& b) {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  };
  std::vector<std::array<Vec3, 3>> faces;
  faces.reserve(hull.number_of_faces());
  for (auto f : hull.faces()) {
    std::array<Vec3, 3> q;
    int k = 0;
    for (auto v : CGAL::vertices_around_face(hull.halfedge(f), hull)) {
      if (k < 3) q[k] = Vec3(hull.point(v).x(), hull.point(v).y(), hull.point(v).z());
      ++k;
    }
    if (k != 3) throw ShapeError("convex hull face is not a triangle");
    while (less(q[1], q[0]) || less(q[2], q[0])) std::rotate(q.begin(), q.begin() + 1, q.end());
    faces.push_back(q);
  }
  std::sort(faces.begin(), faces.end(), [&](const auto& a, const auto& b) {
    for (int i = 0; i < 3; ++i) {
      if (less(a[i], b[i])) return true;
      if (less(b[i], a[i])) return false;
    }
    return false;
  });
  double six_volume = 0.0;
  for (const auto& q : faces) six_volume += q[0].dot(q[1].cross(q[2]));
  return six_volume / 6.0;
}

}  // namespace admix::dem::shapes

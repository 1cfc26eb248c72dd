// SPDX-License-Identifier: MIT
// CGAL quickhull (convex_hull_3 into a Surface_mesh) and the hull's signed-tetrahedron volume.
#include "dem_micro/shapes/convex_hull.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/convex_hull_3.h>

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
  double six_volume = 0.0;
  for (auto f : hull.faces()) {
    Point q[3];
    int k = 0;
    for (auto v : CGAL::vertices_around_face(hull.halfedge(f), hull)) {
      if (k < 3) q[k] = hull.point(v);
      ++k;
    }
    if (k != 3) throw ShapeError("convex hull face is not a triangle");
    const Vec3 a(q[0].x(), q[0].y(), q[0].z()), b(q[1].x(), q[1].y(), q[1].z()), c(q[2].x(), q[2].y(), q[2].z());
    six_volume += a.dot(b.cross(c));
  }
  return six_volume / 6.0;
}

}  // namespace admix::dem::shapes

// SPDX-License-Identifier: MIT
// Cell-centre grid integration of sphere unions and scanline (parity) voxelisation of meshes.
#include "dem_micro/shapes/union_grid.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

namespace admix::dem::shapes {
namespace {

void check_cells(int cells) {
  if (cells < 8 || cells > 2048) throw ShapeError("grid cells along the longest side must be in [8, 2048], got " + std::to_string(cells));
}

void check_spheres(const SphereSet& s) {
  if (s.radii.empty()) throw ShapeError("empty sphere set: nothing to integrate");
  if (s.radii.size() != s.centres.size()) throw ShapeError("sphere set has different numbers of centres and radii");
  for (double r : s.radii) {
    if (!(r > 0.0) || !std::isfinite(r)) throw ShapeError("sphere radius must be positive and finite, got " + std::to_string(r));
  }
}

void sphere_bounds(const SphereSet& s, Vec3& lo, Vec3& hi) {
  lo = Vec3::Constant(1e300);
  hi = Vec3::Constant(-1e300);
  for (size_t i = 0; i < s.radii.size(); ++i) {
    lo = lo.cwiseMin(s.centres[i] - Vec3::Constant(s.radii[i]));
    hi = hi.cwiseMax(s.centres[i] + Vec3::Constant(s.radii[i]));
  }
}

// Top-left rule for a counter-clockwise triangle (x right, y up): a point on an edge belongs to
// the triangle only if the edge is a "left" edge (going down) or a "top" edge (horizontal,
// going left). Neighbours sharing the edge see it in the other direction and exclude it.
bool top_left(double dx, double dy) { return dy < 0.0 || (dy == 0.0 && dx < 0.0); }

}  // namespace

GridBox grid_around(const Vec3& lo, const Vec3& hi, int cells) {
  check_cells(cells);
  const Vec3 size = hi - lo;
  const double longest = size.maxCoeff();
  if (!(longest > 0.0)) throw ShapeError("grid around an empty box");
  GridBox box;
  box.spacing = longest / cells;
  box.nx = static_cast<int>(std::ceil(size.x() / box.spacing)) + 4;
  box.ny = static_cast<int>(std::ceil(size.y() / box.spacing)) + 4;
  box.nz = static_cast<int>(std::ceil(size.z() / box.spacing)) + 4;
  // Centre the grid on the box so that symmetric bodies are sampled symmetrically.
  const Vec3 extent(box.nx * box.spacing, box.ny * box.spacing, box.nz * box.spacing);
  box.origin = 0.5 * (lo + hi) - 0.5 * extent;
  return box;
}

std::vector<std::uint8_t> voxelize_spheres(const SphereSet& spheres, const GridBox& box) {
  check_spheres(spheres);
  std::vector<std::uint8_t> occ(box.size(), 0);
  const double h = box.spacing;
  for (size_t s = 0; s < spheres.radii.size(); ++s) {
    const Vec3 c = spheres.centres[s];
    const double r = spheres.radii[s], r2 = r * r;
    const int k0 = std::max(0, static_cast<int>(std::floor((c.z() - r - box.origin.z()) / h)));
    const int k1 = std::min(box.nz - 1, static_cast<int>(std::floor((c.z() + r - box.origin.z()) / h)));
    const int j0 = std::max(0, static_cast<int>(std::floor((c.y() - r - box.origin.y()) / h)));
    const int j1 = std::min(box.ny - 1, static_cast<int>(std::floor((c.y() + r - box.origin.y()) / h)));
    for (int k = k0; k <= k1; ++k) {
      const double dz = box.origin.z() + (k + 0.5) * h - c.z();
      for (int j = j0; j <= j1; ++j) {
        const double dy = box.origin.y() + (j + 0.5) * h - c.y();
        const double rest = r2 - dz * dz - dy * dy;
        if (rest < 0.0) continue;
        // Cells of this row whose centre lies within the sphere: |x - c.x| <= sqrt(rest).
        const double half = std::sqrt(rest);
        const int i0 = std::max(0, static_cast<int>(std::ceil((c.x() - half - box.origin.x()) / h - 0.5)));
        const int i1 = std::min(box.nx - 1, static_cast<int>(std::floor((c.x() + half - box.origin.x()) / h - 0.5)));
        for (int i = i0; i <= i1; ++i) occ[box.index(i, j, k)] = 1;
      }
    }
  }
  return occ;
}

std::vector<std::uint8_t> voxelize_mesh(const TriangleMesh& mesh, const GridBox& box) {
  const double h = box.spacing;
  // (column, z) of every crossing of a column line with the surface.
  std::vector<std::pair<size_t, double>> hits;
  hits.reserve(mesh.faces.size() * 4);
  for (const auto& f : mesh.faces) {
    Vec3 a = mesh.vertices[f[0]], b = mesh.vertices[f[1]], c = mesh.vertices[f[2]];
    double area2 = (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
    if (area2 == 0.0) continue;  // seen edge-on from above: no column crosses its interior
    if (area2 < 0.0) {
      std::swap(b, c);
      area2 = -area2;
    }
    const double xmin = std::min({a.x(), b.x(), c.x()}), xmax = std::max({a.x(), b.x(), c.x()});
    const double ymin = std::min({a.y(), b.y(), c.y()}), ymax = std::max({a.y(), b.y(), c.y()});
    const int i0 = std::max(0, static_cast<int>(std::ceil((xmin - box.origin.x()) / h - 0.5)));
    const int i1 = std::min(box.nx - 1, static_cast<int>(std::floor((xmax - box.origin.x()) / h - 0.5)));
    const int j0 = std::max(0, static_cast<int>(std::ceil((ymin - box.origin.y()) / h - 0.5)));
    const int j1 = std::min(box.ny - 1, static_cast<int>(std::floor((ymax - box.origin.y()) / h - 0.5)));
    const Vec3* v[3] = {&a, &b, &c};
    for (int j = j0; j <= j1; ++j) {
      const double py = box.origin.y() + (j + 0.5) * h;
      for (int i = i0; i <= i1; ++i) {
        const double px = box.origin.x() + (i + 0.5) * h;
        double w[3];
        bool inside = true;
        for (int e = 0; e < 3 && inside; ++e) {
          const Vec3& p0 = *v[(e + 1) % 3];
          const Vec3& p1 = *v[(e + 2) % 3];
          const double dx = p1.x() - p0.x(), dy = p1.y() - p0.y();
          w[e] = dx * (py - p0.y()) - dy * (px - p0.x());  // weight of the opposite vertex v[e]
          inside = w[e] > 0.0 || (w[e] == 0.0 && top_left(dx, dy));
        }
        if (!inside) continue;
        const double z = (w[0] * a.z() + w[1] * b.z() + w[2] * c.z()) / area2;
        hits.emplace_back(static_cast<size_t>(j) * static_cast<size_t>(box.nx) + static_cast<size_t>(i), z);
      }
    }
  }
  std::sort(hits.begin(), hits.end());
  std::vector<std::uint8_t> occ(box.size(), 0);
  const size_t column_stride = static_cast<size_t>(box.nx) * static_cast<size_t>(box.ny);
  for (size_t s = 0; s + 1 < hits.size();) {
    size_t e = s;
    while (e < hits.size() && hits[e].first == hits[s].first) ++e;
    // Pairs (entry, exit) along this column; an odd count would mean an open surface.
    for (size_t p = s; p + 1 < e; p += 2) {
      const double z0 = hits[p].second, z1 = hits[p + 1].second;
      const int k0 = std::max(0, static_cast<int>(std::ceil((z0 - box.origin.z()) / h - 0.5)));
      const int k1 = std::min(box.nz - 1, static_cast<int>(std::floor((z1 - box.origin.z()) / h - 0.5)));
      for (int k = k0; k <= k1; ++k) occ[static_cast<size_t>(k) * column_stride + hits[s].first] = 1;
    }
    s = e;
  }
  return occ;
}

MassProperties grid_mass_properties(const std::vector<std::uint8_t>& occupied, const GridBox& box) {
  const double h = box.spacing, cell = h * h * h;
  // Accumulate about the grid centre for precision.
  const Vec3 ref = box.origin + 0.5 * h * Vec3(box.nx, box.ny, box.nz);
  double count = 0.0;
  Vec3 first = Vec3::Zero();
  Mat3 second = Mat3::Zero();
  for (int k = 0; k < box.nz; ++k) {
    for (int j = 0; j < box.ny; ++j) {
      for (int i = 0; i < box.nx; ++i) {
        if (!occupied[box.index(i, j, k)]) continue;
        const Vec3 p = box.cell_centre(i, j, k) - ref;
        count += 1.0;
        first += p;
        second += p * p.transpose();
      }
    }
  }
  MassProperties out;
  out.volume = count * cell;
  if (count == 0.0) return out;
  const Vec3 c = first / count;
  out.centroid = ref + c;
  // A uniform cube of edge h has int x^2 dV = h^5/12 about its centre along each axis.
  Mat3 central = cell * (second - count * c * c.transpose()) + count * cell * h * h / 12.0 * Mat3::Identity();
  out.inertia = central.trace() * Mat3::Identity() - central;
  return out;
}

MassProperties sphere_union_mass_properties(const SphereSet& spheres, int cells) {
  check_spheres(spheres);
  Vec3 lo, hi;
  sphere_bounds(spheres, lo, hi);
  const GridBox box = grid_around(lo, hi, cells);
  return grid_mass_properties(voxelize_spheres(spheres, box), box);
}

UnionComparison compare_union_with_mesh(const SphereSet& spheres, const TriangleMesh& mesh, int cells) {
  check_spheres(spheres);
  check_cells(cells);
  Vec3 lo, hi;
  sphere_bounds(spheres, lo, hi);
  for (const auto& v : mesh.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const GridBox box = grid_around(lo, hi, cells);
  const auto u = voxelize_spheres(spheres, box);
  const auto m = voxelize_mesh(mesh, box);
  double nu = 0.0, nm = 0.0, both = 0.0;
  for (size_t i = 0; i < u.size(); ++i) {
    nu += u[i];
    nm += m[i];
    both += static_cast<double>(u[i] & m[i]);
  }
  UnionComparison out;
  out.union_properties = grid_mass_properties(u, box);
  out.mesh_volume = mesh_mass_properties(mesh).volume;
  const double cell = box.spacing * box.spacing * box.spacing;
  out.mesh_grid_volume = nm * cell;
  out.volume_ratio = out.union_properties.volume / out.mesh_volume;
  out.dice = (nu + nm) > 0.0 ? 2.0 * both / (nu + nm) : 0.0;
  return out;
}

}  // namespace admix::dem::shapes

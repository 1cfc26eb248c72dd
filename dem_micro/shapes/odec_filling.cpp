// SPDX-License-Identifier: MIT
// ODEC multisphere filling, Ferellec & McDowell (2010), Granular Matter 12:459-467.
#include "dem_micro/shapes/odec_filling.hpp"

#include "dem_micro/shapes/mesh_properties.hpp"

#include <Random123/philox.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

namespace admix::dem::shapes {

double inscribed_tangent_radius(const std::vector<Vec3>& vertices, int vertex, const Vec3& inward_normal) {
  const Vec3 p = vertices[static_cast<size_t>(vertex)];
  double best = std::numeric_limits<double>::infinity();
  for (size_t j = 0; j < vertices.size(); ++j) {
    const Vec3 d = vertices[j] - p;
    const double dn = d.dot(inward_normal);
    if (dn <= 0.0) continue;
    const double rho = d.squaredNorm() / (2.0 * dn);
    if (rho < best) best = rho;
  }
  return best;
}

SphereSet remove_contained_spheres(const SphereSet& in, double relative_tolerance, int* removed) {
  const size_t n = in.radii.size();
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), size_t{0});
  // Largest first, so a sphere is only ever tested against spheres that could contain it.
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return in.radii[a] > in.radii[b]; });
  std::vector<bool> keep(n, true);
  for (size_t oi = 0; oi < n; ++oi) {
    const size_t i = order[oi];
    for (size_t oj = 0; oj < oi; ++oj) {
      const size_t j = order[oj];
      if (!keep[j]) continue;
      const double gap = (in.centres[i] - in.centres[j]).norm() + in.radii[i] - in.radii[j];
      if (gap <= relative_tolerance * in.radii[i]) {
        keep[i] = false;
        break;
      }
    }
  }
  SphereSet out;
  int dropped = 0;
  for (size_t i = 0; i < n; ++i) {
    if (keep[i]) {
      out.centres.push_back(in.centres[i]);
      out.radii.push_back(in.radii[i]);
    } else {
      ++dropped;
    }
  }
  if (removed != nullptr) *removed = dropped;
  return out;
}

OdecResult odec_fill(const TriangleMesh& mesh, const OdecDef& def) {
  if (!(def.skip_distance >= 0.0) || !(def.min_radius > 0.0) || def.max_spheres < 1 ||
      !(def.uncovered_area_target >= 0.0 && def.uncovered_area_target < 1.0) || !(def.containment_tolerance >= 0.0)) {
    throw ShapeError("ODEC controls: need skip_distance >= 0, min_radius > 0, max_spheres >= 1, "
                     "uncovered_area_target in [0, 1), containment_tolerance >= 0 (got skip_distance = " +
                     std::to_string(def.skip_distance) + ", min_radius = " + std::to_string(def.min_radius) +
                     ", max_spheres = " + std::to_string(def.max_spheres) +
                     ", uncovered_area_target = " + std::to_string(def.uncovered_area_target) + ")");
  }
  check_closed(mesh);
  check_star_shaped(mesh, mesh_mass_properties(mesh).centroid);
  const auto normals = vertex_normals(mesh);
  const auto areas = vertex_areas(mesh);
  const int nv = static_cast<int>(mesh.vertices.size());
  const double total_area = std::accumulate(areas.begin(), areas.end(), 0.0);

  // Seeded visiting order: Fisher-Yates with philox draws (counter = position).
  std::vector<int> order(static_cast<size_t>(nv));
  std::iota(order.begin(), order.end(), 0);
  {
    r123::Philox4x64 rng;
    const r123::Philox4x64::key_type key{{def.seed, 0x6f6465632d6f7264ULL}};
    for (int i = nv - 1; i > 0; --i) {
      const r123::Philox4x64::ctr_type ctr{{static_cast<std::uint64_t>(i), 0, 0, 0}};
      const int j = static_cast<int>(rng(ctr, key)[0] % static_cast<std::uint64_t>(i + 1));
      std::swap(order[i], order[j]);
    }
  }

  // gap[i]: distance from vertex i to the nearest placed sphere surface.
  std::vector<double> gap(static_cast<size_t>(nv), std::numeric_limits<double>::infinity());
  double uncovered_area = total_area;
  OdecResult out;
  SphereSet placed;
  out.stop = OdecStop::VerticesVisited;
  for (int pos = 0; pos < nv; ++pos) {
    const int v = order[pos];
    ++out.visited;
    if (gap[v] < def.skip_distance) {
      ++out.skipped_covered;
      continue;
    }
    const Vec3 inward = -normals[v];
    const double rho = inscribed_tangent_radius(mesh.vertices, v, inward);
    if (!std::isfinite(rho) || rho < def.min_radius) {
      ++out.rejected_small;
      continue;
    }
    const Vec3 centre = mesh.vertices[v] + rho * inward;
    placed.centres.push_back(centre);
    placed.radii.push_back(rho);
    for (int i = 0; i < nv; ++i) {
      const double g = (mesh.vertices[i] - centre).norm() - rho;
      if (g < gap[i]) {
        if (gap[i] >= def.skip_distance && g < def.skip_distance) uncovered_area -= areas[i];
        gap[i] = g;
      }
    }
    if (static_cast<int>(placed.radii.size()) >= def.max_spheres) {
      out.stop = OdecStop::SphereBudget;
      break;
    }
    if (def.uncovered_area_target > 0.0 && uncovered_area <= def.uncovered_area_target * total_area) {
      out.stop = OdecStop::CoveredArea;
      break;
    }
  }
  // Recount rather than trust the running difference, which leaves round-off at full cover.
  double uncovered = 0.0;
  for (int i = 0; i < nv; ++i) {
    if (!(gap[i] < def.skip_distance)) uncovered += areas[i];
  }
  out.uncovered_area_fraction = uncovered / total_area;
  out.spheres = remove_contained_spheres(placed, def.containment_tolerance, &out.removed_contained);
  if (out.spheres.radii.empty()) {
    throw ShapeError("ODEC placed no sphere: every tangent sphere was below min_radius = " +
                     std::to_string(def.min_radius) + " m (the body is too small for it, or min_radius too large)");
  }
  return out;
}

}  // namespace admix::dem::shapes

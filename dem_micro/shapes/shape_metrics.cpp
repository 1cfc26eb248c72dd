// SPDX-License-Identifier: MIT
// Assembly of the carrier shape metrics; the formulas are stated in shape_metrics.hpp.
// Wadell (1935), J. Geol. 43:250-280 (sphericity, roundness); the 3D roundness uses the
// inscribed tangent sphere of Ferellec & McDowell (2010) as the local corner radius.
#include "dem_micro/shapes/shape_metrics.hpp"

#include "dem_micro/shapes/convex_hull.hpp"
#include "dem_micro/shapes/odec_filling.hpp"
#include "dem_micro/shapes/section_profile.hpp"

#include <Random123/philox.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

namespace admix::dem::shapes {
namespace {

// Seeded sample of vertex indices without replacement (partial Fisher-Yates on philox draws).
std::vector<int> sample_vertices(int count, int wanted, std::uint64_t seed) {
  std::vector<int> idx(static_cast<size_t>(count));
  std::iota(idx.begin(), idx.end(), 0);
  if (wanted >= count) return idx;
  r123::Philox4x64 rng;
  const r123::Philox4x64::key_type key{{seed, 0x726f756e646e6573ULL}};
  for (int i = 0; i < wanted; ++i) {
    const r123::Philox4x64::ctr_type ctr{{static_cast<std::uint64_t>(i), 0, 0, 0}};
    const auto out = rng(ctr, key);
    const auto span = static_cast<std::uint64_t>(count - i);
    const int j = i + static_cast<int>(out[0] % span);
    std::swap(idx[i], idx[j]);
  }
  idx.resize(static_cast<size_t>(wanted));
  return idx;
}

double roundness_of(const TriangleMesh& mesh, const MetricsDef& def) {
  const auto normals = vertex_normals(mesh);
  const auto areas = vertex_areas(mesh);
  const auto picked = sample_vertices(static_cast<int>(mesh.vertices.size()), def.roundness_samples, def.roundness_seed);
  double largest = 0.0, weighted = 0.0, weight = 0.0;
  for (int i : picked) {
    const double rho = inscribed_tangent_radius(mesh.vertices, i, -normals[i]);
    if (!std::isfinite(rho)) continue;
    largest = std::max(largest, rho);
    weighted += areas[i] * rho;
    weight += areas[i];
  }
  if (!(largest > 0.0) || !(weight > 0.0)) return 0.0;
  return weighted / weight / largest;
}

}  // namespace

SectionSummary measure_sections(const TriangleMesh& mesh, const Vec3& centre, const Mat3& frame,
                                double reference_radius, int samples, int descriptor_max) {
  SectionSummary out;
  out.descriptors.assign(static_cast<size_t>(descriptor_max) + 1, 0.0);
  double ra = 0.0, ms = 0.0;
  for (int s = 0; s < 3; ++s) {
    const Vec3 e1 = frame.col(s), e2 = frame.col((s + 1) % 3);
    const auto profile = central_section_profile(mesh, centre, e1, e2, samples);
    const auto rough = profile_roughness(profile, reference_radius);
    ra += rough.ra / 3.0;
    ms += rough.rms * rough.rms / 3.0;
    const auto d = fourier_descriptors(profile, descriptor_max);
    for (int n = 0; n <= descriptor_max; ++n) out.descriptors[n] += d[n] * d[n] / 3.0;
  }
  for (auto& d : out.descriptors) d = std::sqrt(d);
  out.ra = ra;
  out.rms = std::sqrt(ms);
  return out;
}

ShapeMetrics compute_shape_metrics(const TriangleMesh& mesh, const MetricsDef& def) {
  check_closed(mesh);
  ShapeMetrics m;
  const MassProperties mp = mesh_mass_properties(mesh);
  check_star_shaped(mesh, mp.centroid);
  m.volume = mp.volume;
  m.centroid = mp.centroid;
  m.inertia = mp.inertia;
  m.area = mesh_area(mesh);
  m.equivalent_diameter = std::cbrt(6.0 * m.volume / std::numbers::pi);
  m.sphericity = std::cbrt(std::numbers::pi) * std::pow(6.0 * m.volume, 2.0 / 3.0) / m.area;
  m.principal = principal_frame(m.inertia);

  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  for (const auto& v : mesh.vertices) {
    const Vec3 p = m.principal.axes.transpose() * (v - m.centroid);
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  std::array<double, 3> ext{hi.x() - lo.x(), hi.y() - lo.y(), hi.z() - lo.z()};
  std::sort(ext.begin(), ext.end(), std::greater<>());
  m.length = ext[0];
  m.width = ext[1];
  m.thickness = ext[2];
  m.elongation = m.width / m.length;
  m.flatness = m.thickness / m.width;

  if (def.convexity) {
    m.hull_volume = convex_hull_volume(mesh.vertices);
    m.convexity = m.volume / m.hull_volume;
  }
  m.roundness = roundness_of(mesh, def);

  const double r_eq = 0.5 * m.equivalent_diameter;
  const Mat3 frame = def.section_frame == SectionFrame::Mesh ? Mat3::Identity() : m.principal.axes;
  const SectionSummary sections = measure_sections(mesh, m.centroid, frame, r_eq, def.section_samples, def.descriptor_max);
  m.ra = sections.ra;
  m.rms = sections.rms;
  m.ra_relative = m.ra / r_eq;
  m.rms_relative = m.rms / r_eq;
  m.section_descriptors = sections.descriptors;
  return m;
}

}  // namespace admix::dem::shapes

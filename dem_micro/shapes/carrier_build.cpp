// SPDX-License-Identifier: MIT
// Carrier pipeline inside the DEM stage: surface -> metrics -> ODEC -> template, timed per step.
#include "dem_micro/shapes/carrier_build.hpp"

#include "dem_micro/shapes/icosphere.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace admix::dem::shapes {
namespace {

// The modes a realisation is scored on: the explicitly requested ones, or d2/d3/d8 where > 0.
std::vector<int> scored_modes(const SpectrumDef& sp) {
  std::vector<int> modes;
  if (!sp.explicit_modes.empty()) {
    for (const auto& m : sp.explicit_modes) {
      if (m.d > 0.0) modes.push_back(m.n);
    }
  } else {
    if (sp.d2 > 0.0) modes.push_back(2);
    if (sp.d3 > 0.0) modes.push_back(3);
    if (sp.d8 > 0.0 && sp.n_max >= 8) modes.push_back(8);
  }
  std::sort(modes.begin(), modes.end());
  return modes;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

CarrierBuild build_carrier(const CarrierBuildDef& def) {
  CarrierBuild out;
  out.name = def.name;
  auto t0 = std::chrono::steady_clock::now();
  if (def.shape == CarrierShape::Ellipsoid) {
    const int level = def.generation.icosphere_level > 0 ? def.generation.icosphere_level : 6;
    out.mesh = make_ellipsoid_mesh(def.semi_axes.x(), def.semi_axes.y(), def.semi_axes.z(), level);
  } else {
    if (def.realisations < 1) throw ShapeError("carrier realisations must be >= 1, got " + std::to_string(def.realisations));
    const std::vector<int> modes = scored_modes(def.generation.spectrum);
    const int candidates = modes.empty() ? 1 : def.realisations;
    double best = std::numeric_limits<double>::infinity();
    for (int k = 0; k < candidates; ++k) {
      CarrierDef cand = def.generation;
      cand.stream = def.generation.stream + (static_cast<std::uint64_t>(k) << 32);
      GeneratedCarrier g = generate_carrier(cand);
      double score = 0.0;
      if (!modes.empty()) {
        const SectionSummary s = measure_sections(g.mesh, Vec3::Zero(), Mat3::Identity(), 1.0,
                                                  def.metrics.section_samples, modes.back());
        for (int n : modes) {
          const double e = std::log(std::max(s.descriptors[n], 1e-300) / g.spectrum.requested[n]);
          score += e * e;
        }
      }
      if (score < best) {
        best = score;
        out.mesh = std::move(g.mesh);
        out.spectrum = std::move(g.spectrum);
        out.stream = cand.stream;
        out.realisation = k;
        out.realisation_score = score;
      }
    }
  }
  out.generation_s = seconds_since(t0);

  t0 = std::chrono::steady_clock::now();
  out.metrics = compute_shape_metrics(out.mesh, def.metrics);
  out.metrics_s = seconds_since(t0);

  if (def.multisphere) {
    t0 = std::chrono::steady_clock::now();
    out.odec = odec_fill(out.mesh, def.odec);
    out.union_vs_mesh = compare_union_with_mesh(out.odec->spheres, out.mesh, def.dice_grid_cells);
    out.body = make_multisphere_template(out.mesh, out.odec->spheres, def.body);
    out.multisphere_s = seconds_since(t0);
  }
  return out;
}

}  // namespace admix::dem::shapes

// SPDX-License-Identifier: MIT
// Carrier pipeline inside the DEM stage: surface -> metrics -> ODEC -> template, timed per step.
#include "dem_micro/shapes/carrier_build.hpp"

#include "dem_micro/shapes/icosphere.hpp"

#include <chrono>

namespace admix::dem::shapes {
namespace {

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
    GeneratedCarrier g = generate_carrier(def.generation);
    out.mesh = std::move(g.mesh);
    out.spectrum = std::move(g.spectrum);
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

// SPDX-License-Identifier: MIT
// Multisphere template assembly: mass properties, principal body frame, per-site energies.
#include "dem_micro/shapes/multisphere_template.hpp"

#include "dem_micro/shapes/carrier_generator.hpp"
#include "dem_micro/shapes/mesh_properties.hpp"
#include "dem_micro/shapes/union_grid.hpp"

#include <cmath>
#include <string>

namespace admix::dem::shapes {

std::vector<double> lognormal_site_energies(int count, const SiteEnergyDef& def) {
  if (!(def.median > 0.0) || !std::isfinite(def.median)) {
    throw ShapeError("site surface energy median must be positive, got " + std::to_string(def.median) + " J/m^2");
  }
  if (!(def.geometric_sd >= 1.0) || !std::isfinite(def.geometric_sd)) {
    throw ShapeError("site surface energy geometric standard deviation must be >= 1, got " + std::to_string(def.geometric_sd));
  }
  if (count < 0) throw ShapeError("negative site count");
  std::vector<double> g(static_cast<size_t>(count));
  const double log_sd = std::log(def.geometric_sd);
  // Stream 0x5173 keeps these deviates apart from the shape coefficients of the same seed.
  for (int i = 0; i < count; ++i) {
    g[i] = def.median * std::exp(log_sd * philox_normal(def.seed, 0x5173ULL << 32, static_cast<std::uint64_t>(i)));
  }
  return g;
}

MultisphereTemplate make_multisphere_template(const TriangleMesh& mesh, const SphereSet& spheres, const TemplateDef& def) {
  if (spheres.radii.empty()) throw ShapeError("multisphere template from an empty sphere set");
  if (!(def.density > 0.0) || !std::isfinite(def.density)) {
    throw ShapeError("template density must be positive, got " + std::to_string(def.density) + " kg/m^3");
  }
  const MassProperties mp = def.mass_source == MassSource::Mesh ? mesh_mass_properties(mesh)
                                                                : sphere_union_mass_properties(spheres, def.grid_cells);
  const PrincipalFrame frame = principal_frame(mp.inertia);
  MultisphereTemplate t;
  t.density = def.density;
  t.volume = mp.volume;
  t.mass = def.density * mp.volume;
  t.principal_inertia = def.density * frame.moments;
  t.centre_of_mass = mp.centroid;
  t.orientation = Eigen::Quaterniond(frame.axes).normalized();
  t.mass_source = def.mass_source;
  t.radii = spheres.radii;
  t.offsets.reserve(spheres.centres.size());
  for (const auto& c : spheres.centres) t.offsets.push_back(frame.axes.transpose() * (c - mp.centroid));
  if (def.site_energy.enabled) {
    t.site_surface_energy = lognormal_site_energies(static_cast<int>(spheres.radii.size()), def.site_energy);
    t.site_energy_median = def.site_energy.median;
    t.site_energy_geometric_sd = def.site_energy.geometric_sd;
  }
  return t;
}

}  // namespace admix::dem::shapes

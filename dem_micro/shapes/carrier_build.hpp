// SPDX-License-Identifier: MIT
// One carrier from definition to DEM-ready body: the surface (generated from a spectrum, or an
// analytic ellipsoid/sphere for verification), its shape metrics, the ODEC multisphere filling
// with its union-versus-mesh scores, and the multisphere template. Shared by `admix carriers`,
// the shape benchmark and the scenes that load carriers; plain records in and out.
#pragma once

#include "dem_micro/shapes/carrier_generator.hpp"
#include "dem_micro/shapes/multisphere_template.hpp"
#include "dem_micro/shapes/odec_filling.hpp"
#include "dem_micro/shapes/shape_metrics.hpp"
#include "dem_micro/shapes/union_grid.hpp"

#include <cstdint>
#include <optional>
#include <string>

namespace admix::dem::shapes {

enum class CarrierShape {
  Spectrum,  // Mollon-Zhao field from generation.spectrum (all-zero spectrum: a sphere)
  Ellipsoid  // analytic ellipsoid with semi_axes along x, y, z (verification)
};

struct CarrierBuildDef {
  std::string name;
  CarrierShape shape = CarrierShape::Spectrum;
  CarrierDef generation;                 // spectrum, diameter, seed, stream, icosphere level
  // Candidate realisations of the random field (streams stream + k 2^32, k = 0..n-1; k = 0 is
  // the plain stream). One realisation's sections scatter about the requested spectrum (each
  // D_n is Rayleigh-distributed), so a factorial level may come out far from its request; the
  // candidate whose section descriptors at the requested modes have the smallest sum of
  // squared log errors, sum ln(D_measured / D_requested)^2, is kept.
  int realisations = 1;
  Vec3 semi_axes = Vec3::Constant(50e-6);  // m, Ellipsoid only (icosphere level from generation; 0 -> 6)
  MetricsDef metrics;
  bool multisphere = true;
  OdecDef odec;
  int dice_grid_cells = 96;              // grid for union volume, Dice and union mass properties
  TemplateDef body;
};

struct CarrierBuild {
  std::string name;
  TriangleMesh mesh;                     // m, centroid at the origin for generated carriers
  std::optional<CalibratedSpectrum> spectrum;  // for generated carriers
  std::uint64_t stream = 0;              // the stream of the kept realisation
  int realisation = 0;                   // its index k
  double realisation_score = 0.0;        // its sum of squared log errors (0: nothing scored)
  ShapeMetrics metrics;
  std::optional<OdecResult> odec;        // when multisphere
  std::optional<UnionComparison> union_vs_mesh;
  std::optional<MultisphereTemplate> body;
  double generation_s = 0.0;             // surface synthesis
  double metrics_s = 0.0;
  double multisphere_s = 0.0;            // ODEC + union grid + template
};

// ShapeError for bad definitions (unrealisable spectrum, empty sphere set, ...).
CarrierBuild build_carrier(const CarrierBuildDef& def);

}  // namespace admix::dem::shapes

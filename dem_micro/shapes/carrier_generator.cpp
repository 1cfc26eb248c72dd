// SPDX-License-Identifier: MIT
// Spherical-harmonic synthesis of the Mollon-Zhao random field on an icosphere.
#include "dem_micro/shapes/carrier_generator.hpp"

#include "dem_micro/shapes/icosphere.hpp"
#include "dem_micro/shapes/mesh_properties.hpp"
#include "dem_micro/shapes/spherical_harmonics.hpp"

#include <Random123/philox.h>

#include <cmath>
#include <numbers>
#include <string>

namespace admix::dem::shapes {
namespace {

// 53-bit uniform strictly inside (0, 1).
double to_open_unit(std::uint64_t x) { return (static_cast<double>(x >> 11) + 0.5) * 0x1.0p-53; }

}  // namespace

double philox_normal(std::uint64_t seed, std::uint64_t stream, std::uint64_t index) {
  r123::Philox4x64 rng;
  const r123::Philox4x64::key_type key{{seed, 0x63617272696572ULL}};
  const r123::Philox4x64::ctr_type ctr{{index, stream, 0, 0}};
  const auto out = rng(ctr, key);
  const double u1 = to_open_unit(out[0]), u2 = to_open_unit(out[1]);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

GeneratedCarrier generate_carrier(const CarrierDef& def) {
  if (!(def.equivalent_diameter > 0.0) || !std::isfinite(def.equivalent_diameter)) {
    throw ShapeError("carrier volume-equivalent diameter must be positive, got " + std::to_string(def.equivalent_diameter));
  }
  GeneratedCarrier out;
  out.spectrum = calibrate_spectrum(requested_descriptors(def.spectrum));
  const int n_max = static_cast<int>(out.spectrum.weights.size()) - 1;
  out.icosphere_level = def.icosphere_level > 0 ? def.icosphere_level : icosphere_level_for_degree(n_max);

  out.coefficients.assign(static_cast<size_t>(sh_count(n_max)), 0.0);
  for (int n = 2; n <= n_max; ++n) {
    const double sd = std::sqrt(4.0 * std::numbers::pi * out.spectrum.weights[n] / (2.0 * n + 1.0));
    if (sd == 0.0) continue;
    for (int m = -n; m <= n; ++m) {
      const int idx = sh_index(n, m);
      out.coefficients[idx] = sd * philox_normal(def.seed, def.stream, static_cast<std::uint64_t>(idx));
    }
  }

  TriangleMesh mesh = make_icosphere(out.icosphere_level);
  RealSphericalHarmonics harmonics(n_max);
  std::vector<double> y;
  double lo = 1e300, hi = -1e300;
  Vec3 worst = Vec3::UnitZ();
  for (size_t i = 0; i < mesh.vertices.size(); ++i) {
    harmonics.evaluate(mesh.vertices[i], y);
    double f = 1.0;
    // Degrees 0 and 1 are zero: start at index sh_index(2, -2) = 4.
    for (int idx = 4; idx < static_cast<int>(y.size()); ++idx) f += out.coefficients[idx] * y[idx];
    if (f < lo) {
      lo = f;
      worst = mesh.vertices[i];
    }
    hi = std::max(hi, f);
    mesh.vertices[i] *= f;
  }
  out.min_relative_radius = lo;
  out.max_relative_radius = hi;
  if (!(lo > 0.0)) {
    const Vec3 u = worst.normalized();
    throw ShapeError("spectrum makes the radius non-positive: 1 + sum a_nm Y_nm = " + std::to_string(lo) +
                     " in direction (" + std::to_string(u.x()) + ", " + std::to_string(u.y()) + ", " +
                     std::to_string(u.z()) + ") (seed " + std::to_string(def.seed) + ", stream " +
                     std::to_string(def.stream) + "); lower the descriptors");
  }
  const MassProperties mp = mesh_mass_properties(mesh);
  const double target = std::numbers::pi / 6.0 * std::pow(def.equivalent_diameter, 3);
  const double scale = std::cbrt(target / mp.volume);
  for (auto& v : mesh.vertices) v = scale * (v - mp.centroid);
  out.r0 = scale;
  out.mesh = std::move(mesh);
  return out;
}

}  // namespace admix::dem::shapes

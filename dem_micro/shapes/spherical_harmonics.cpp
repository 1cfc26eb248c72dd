// SPDX-License-Identifier: MIT
// Real spherical harmonics from gsl_sf_legendre_array_e (GSL_SF_LEGENDRE_SPHARM, csphase +1).
#include "dem_micro/shapes/spherical_harmonics.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_sf_legendre.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

namespace admix::dem::shapes {

RealSphericalHarmonics::RealSphericalHarmonics(int n_max) : n_max_(n_max) {
  if (n_max < 0 || n_max > 200) {
    throw ShapeError("spherical-harmonic degree must be in [0, 200], got " + std::to_string(n_max));
  }
  legendre_.resize(gsl_sf_legendre_array_n(static_cast<size_t>(n_max)));
}

void RealSphericalHarmonics::evaluate(const Vec3& direction, std::vector<double>& values) {
  const double len = direction.norm();
  if (!(len > 0.0)) throw ShapeError("spherical harmonics need a non-zero direction");
  const double x = std::clamp(direction.z() / len, -1.0, 1.0);
  const double phi = std::atan2(direction.y(), direction.x());
  const int status = gsl_sf_legendre_array_e(GSL_SF_LEGENDRE_SPHARM, static_cast<size_t>(n_max_), x, 1.0,
                                             legendre_.data());
  if (status != GSL_SUCCESS) throw ShapeError("gsl_sf_legendre_array_e failed: " + std::string(gsl_strerror(status)));
  values.resize(static_cast<size_t>(sh_count(n_max_)));
  const double sqrt2 = std::numbers::sqrt2;
  for (int m = 0; m <= n_max_; ++m) {
    // cos(m phi), sin(m phi) once per order; the harmonics of every degree share them.
    const double c = std::cos(m * phi), s = std::sin(m * phi);
    for (int n = m; n <= n_max_; ++n) {
      const double p = legendre_[gsl_sf_legendre_array_index(static_cast<size_t>(n), static_cast<size_t>(m))];
      if (m == 0) {
        values[sh_index(n, 0)] = p;
      } else {
        values[sh_index(n, m)] = sqrt2 * p * c;
        values[sh_index(n, -m)] = sqrt2 * p * s;
      }
    }
  }
}

}  // namespace admix::dem::shapes

// SPDX-License-Identifier: MIT
// Real orthonormal spherical harmonics: the addition theorem
// sum_m Y_nm(u) Y_nm(v) = (2n+1)/(4 pi) P_n(u.v) (P_n from GSL's gsl_sf_legendre_Pl) and
// orthonormality by quadrature on a fine icosphere (vertex areas as weights).
#include "dem_micro/shapes/icosphere.hpp"
#include "dem_micro/shapes/mesh_properties.hpp"
#include "dem_micro/shapes/spherical_harmonics.hpp"

#include <gsl/gsl_sf_legendre.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace admix::dem::shapes {
namespace {

TEST(SphericalHarmonics, AdditionTheorem) {
  const int n_max = 60;
  RealSphericalHarmonics sh(n_max);
  std::vector<double> yu, yv;
  const Vec3 u = Vec3(0.3, -0.5, 0.8).normalized();
  for (const Vec3& v : {Vec3(0.3, -0.5, 0.8), Vec3(-0.7, 0.2, 0.1), Vec3(0.0, 0.0, -1.0), Vec3(1.0, 1e-3, 0.0)}) {
    sh.evaluate(u, yu);
    sh.evaluate(v, yv);
    const double c = u.dot(v.normalized());
    for (int n : {0, 1, 2, 7, 31, 60}) {
      double s = 0.0;
      for (int m = -n; m <= n; ++m) s += yu[sh_index(n, m)] * yv[sh_index(n, m)];
      const double expected = (2.0 * n + 1.0) / (4.0 * std::numbers::pi) * gsl_sf_legendre_Pl(n, c);
      EXPECT_NEAR(s, expected, 1e-10 * (2.0 * n + 1.0)) << "n = " << n;
    }
  }
}

TEST(SphericalHarmonics, OrthonormalOnTheSphere) {
  const TriangleMesh mesh = make_icosphere(6);
  const auto w = vertex_areas(mesh);
  const int n_max = 6;
  RealSphericalHarmonics sh(n_max);
  const int count = sh_count(n_max);
  std::vector<double> gram(static_cast<size_t>(count * count), 0.0), y;
  for (size_t i = 0; i < mesh.vertices.size(); ++i) {
    sh.evaluate(mesh.vertices[i], y);
    for (int a = 0; a < count; ++a) {
      for (int b = 0; b < count; ++b) gram[a * count + b] += w[i] * y[a] * y[b];
    }
  }
  // The polyhedral quadrature carries an area error of about 1e-4 relative.
  for (int a = 0; a < count; ++a) {
    for (int b = 0; b < count; ++b) EXPECT_NEAR(gram[a * count + b], a == b ? 1.0 : 0.0, 2e-3) << a << "," << b;
  }
}

TEST(SphericalHarmonicsErrors, BadInput) {
  EXPECT_THROW(RealSphericalHarmonics(-1), ShapeError);
  RealSphericalHarmonics sh(4);
  std::vector<double> y;
  EXPECT_THROW(sh.evaluate(Vec3::Zero(), y), ShapeError);
}

}  // namespace
}  // namespace admix::dem::shapes

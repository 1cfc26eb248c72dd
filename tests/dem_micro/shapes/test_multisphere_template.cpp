// SPDX-License-Identifier: MIT
// Multisphere templates: body frame at the centre of mass along the principal axes (the inertia
// of a 3:2:1 ellipsoid, rho V/5 (b^2 + c^2) ..., is diagonal there and matches the analytic
// values), offsets consistent with the mesh frame, union-grid mass properties, and log-normal
// site energies whose log has mean ln(median) and standard deviation ln(gsd).
#include "dem_micro/shapes/icosphere.hpp"
#include "dem_micro/shapes/multisphere_template.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace admix::dem::shapes {
namespace {

TEST(MultisphereTemplate, MeshMassPropertiesInPrincipalFrame) {
  const double a = 3.0, b = 2.0, c = 1.0, rho = 1540.0;
  TriangleMesh mesh = make_ellipsoid_mesh(a, b, c, 5);
  // Rotate and shift the body so that the template has to find its frame.
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.7, Vec3(1.0, 2.0, -0.5).normalized()));
  const Vec3 shift(0.4, -1.0, 2.0);
  for (auto& v : mesh.vertices) v = q * v + shift;
  SphereSet s;
  s.centres = {shift + q * Vec3(1.0, 0.0, 0.0), shift};
  s.radii = {0.5, 0.9};
  TemplateDef def;
  def.density = rho;
  const MultisphereTemplate t = make_multisphere_template(mesh, s, def);
  const double v = 4.0 / 3.0 * std::numbers::pi * a * b * c;
  EXPECT_NEAR(t.mass, rho * v, 0.005 * rho * v);
  EXPECT_NEAR((t.centre_of_mass - shift).norm(), 0.0, 1e-9);
  // Ascending moments: the long axis a has the smallest, rho V/5 (b^2 + c^2).
  EXPECT_NEAR(t.principal_inertia.x(), rho * v / 5.0 * (b * b + c * c), 0.005 * rho * v / 5.0 * (b * b + c * c));
  EXPECT_NEAR(t.principal_inertia.y(), rho * v / 5.0 * (a * a + c * c), 0.005 * rho * v / 5.0 * (a * a + c * c));
  EXPECT_NEAR(t.principal_inertia.z(), rho * v / 5.0 * (a * a + b * b), 0.005 * rho * v / 5.0 * (a * a + b * b));
  // Offsets map back to the mesh-frame centres through the pose.
  for (size_t i = 0; i < s.radii.size(); ++i) {
    EXPECT_NEAR((t.orientation * t.offsets[i] + t.centre_of_mass - s.centres[i]).norm(), 0.0, 1e-9);
  }
  // The first sphere sits on the long axis, which is body axis 0.
  EXPECT_NEAR(std::abs(t.offsets[0].x()), 1.0, 1e-6);
  EXPECT_TRUE(t.site_surface_energy.empty());
}

TEST(MultisphereTemplate, UnionGridMassSource) {
  SphereSet s;
  s.centres = {Vec3::Zero(), Vec3(0.0, 0.0, 1.0)};
  s.radii = {1.0, 0.5};
  TemplateDef def;
  def.density = 1000.0;
  def.mass_source = MassSource::UnionGrid;
  def.grid_cells = 128;
  const MultisphereTemplate t = make_multisphere_template(make_icosphere(2), s, def);
  EXPECT_NEAR(t.volume, 4.4996770, 0.005 * 4.4996770);
  EXPECT_NEAR(t.centre_of_mass.z(), 0.0795455, 0.005 * 0.0795455);
  EXPECT_EQ(t.mass_source, MassSource::UnionGrid);
}

TEST(MultisphereTemplate, LogNormalSiteEnergies) {
  SiteEnergyDef def;
  def.enabled = true;
  def.median = 0.04;
  def.geometric_sd = 1.8;
  def.seed = 3;
  const int n = 20000;
  const auto g = lognormal_site_energies(n, def);
  double s = 0.0, s2 = 0.0;
  for (double x : g) {
    ASSERT_GT(x, 0.0);
    s += std::log(x);
    s2 += std::log(x) * std::log(x);
  }
  const double mean = s / n, sd = std::sqrt(s2 / n - mean * mean);
  EXPECT_NEAR(mean, std::log(0.04), 4.0 * std::log(1.8) / std::sqrt(n));
  EXPECT_NEAR(sd, std::log(1.8), 4.0 * std::log(1.8) / std::sqrt(2.0 * n));
  // Equal seeds, equal sites; a template carries one energy per sub-sphere.
  EXPECT_EQ(lognormal_site_energies(10, def), lognormal_site_energies(10, def));
  SphereSet spheres;
  spheres.centres = {Vec3::Zero(), Vec3(0.1, 0, 0)};
  spheres.radii = {0.5, 0.5};
  TemplateDef tdef;
  tdef.site_energy = def;
  const auto t = make_multisphere_template(make_icosphere(2), spheres, tdef);
  ASSERT_EQ(t.site_surface_energy.size(), 2u);
  EXPECT_DOUBLE_EQ(t.site_energy_median, 0.04);
}

TEST(MultisphereTemplateErrors, BadInput) {
  EXPECT_THROW(make_multisphere_template(make_icosphere(2), SphereSet{}, TemplateDef{}), ShapeError);
  SphereSet s;
  s.centres = {Vec3::Zero()};
  s.radii = {0.5};
  TemplateDef neg;
  neg.density = -1.0;
  EXPECT_THROW(make_multisphere_template(make_icosphere(2), s, neg), ShapeError);
  SiteEnergyDef bad;
  bad.median = 0.01;
  bad.geometric_sd = 0.5;
  EXPECT_THROW(lognormal_site_energies(4, bad), ShapeError);
  bad.geometric_sd = 2.0;
  bad.median = 0.0;
  EXPECT_THROW(lognormal_site_energies(4, bad), ShapeError);
}

}  // namespace
}  // namespace admix::dem::shapes

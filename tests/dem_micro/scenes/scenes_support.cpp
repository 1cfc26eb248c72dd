// SPDX-License-Identifier: MIT
// Helpers shared by the scene tests (see scenes_support.hpp).
#include "scenes_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace admix::dem::test {

Species impact_drug() {
  Species s;
  s.name = "drug";
  s.radius = 2.5e-6;
  s.density = 1500.0;
  s.material = Material{.youngs_modulus = 1e8, .poisson_ratio = 0.3, .restitution = 0.5, .sliding_friction = 0.5};
  s.work_of_adhesion = 0.02;
  return s;
}

const Agglomerate& small_lattice_agglomerate() {
  static const Agglomerate a = [] {
    AgglomerateDef d;
    d.primary = impact_drug();
    d.placement = AgglomeratePlacement::LatticeSphere;
    d.lattice_radius = 7.5e-6;
    d.pull_fraction = 0.0;
    d.relax_steps = 1000;
    d.settle = false;
    return build_agglomerate(d);
  }();
  return a;
}

std::string dispersion_error(const DispersionDef& d) {
  try {
    validate_dispersion(d);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "no error";
}

DispersionDef small_dispersion_def(int n_drug, double drug_rolling_friction) {
  DispersionDef d;
  d.drug.name = "drug";
  d.drug.radius = 1.5e-6;
  d.drug.density = 1500.0;
  d.drug.material = Material{.youngs_modulus = 1e8, .poisson_ratio = 0.3, .restitution = 0.5, .sliding_friction = 0.5};
  d.drug.material.rolling_friction = drug_rolling_friction;
  d.drug.work_of_adhesion = 0.004;
  d.carrier = d.drug;
  d.carrier.name = "carrier";
  d.carrier.radius = 20e-6;
  d.carrier.material.youngs_modulus = 1e9;
  d.wall_material = Material{.youngs_modulus = 1e10, .poisson_ratio = 0.3, .restitution = 0.5, .sliding_friction = 0.5};
  d.n_drug = n_drug;
  d.seed = 7;
  d.shell_thickness = 2e-6;
  d.pull_fraction = 0.02;
  return d;
}

double hand_work_of_separation(double gamma, double r_star, double e_star) {
  constexpr double kPi = std::numbers::pi;
  const double a0 = std::cbrt(9.0 * kPi * gamma * r_star * r_star / (2.0 * e_star));
  const double a_min = a0 / std::pow(6.0, 2.0 / 3.0);
  auto integrand = [&](double a) {
    const double force = 4.0 * e_star * a * a * a / (3.0 * r_star) - std::sqrt(8.0 * kPi * gamma * e_star * a * a * a);
    const double ddelta_da = 2.0 * a / r_star - 0.5 * std::sqrt(2.0 * kPi * gamma / (e_star * a));
    return force * ddelta_da;
  };
  const int n = 20000;
  const double h = (a0 - a_min) / n;
  double s = integrand(a_min) + integrand(a0);
  for (int k = 1; k < n; ++k) s += (k % 2 ? 4.0 : 2.0) * integrand(a_min + k * h);
  return -s * h / 3.0;
}

void expect_same_collision_stats(const records::CollisionStats& a, const records::CollisionStats& b) {
  EXPECT_EQ(a.carrier_carrier_rate_per_s, b.carrier_carrier_rate_per_s);
  EXPECT_EQ(a.carrier_wall_rate_per_s, b.carrier_wall_rate_per_s);
  EXPECT_EQ(a.agglomerate_carrier_rate_per_s, b.agglomerate_carrier_rate_per_s);
  EXPECT_EQ(a.carrier_carrier_contact_rate_per_s, b.carrier_carrier_contact_rate_per_s);
  EXPECT_EQ(a.carrier_wall_contact_rate_per_s, b.carrier_wall_contact_rate_per_s);
  EXPECT_EQ(a.agglomerate_carrier_contact_rate_per_s, b.agglomerate_carrier_contact_rate_per_s);
  EXPECT_EQ(a.cluster_carrier_rate_per_s, b.cluster_carrier_rate_per_s);
  EXPECT_EQ(a.cluster_carrier_contact_rate_per_s, b.cluster_carrier_contact_rate_per_s);
  EXPECT_EQ(a.free_clusters_per_carrier, b.free_clusters_per_carrier);
  EXPECT_EQ(a.speed_probability, b.speed_probability);
  ASSERT_EQ(a.speed_by_class.size(), b.speed_by_class.size());
  for (std::size_t k = 0; k < a.speed_by_class.size(); ++k) {
    EXPECT_EQ(a.speed_by_class[k].n_events, b.speed_by_class[k].n_events) << k;
    EXPECT_EQ(a.speed_by_class[k].n_contact_begins, b.speed_by_class[k].n_contact_begins) << k;
    EXPECT_EQ(a.speed_by_class[k].probability, b.speed_by_class[k].probability) << k;
    EXPECT_EQ(a.speed_by_class[k].contact_probability, b.speed_by_class[k].contact_probability) << k;
    EXPECT_EQ(a.speed_by_class[k].mean_m_s, b.speed_by_class[k].mean_m_s) << k;
  }
}

}  // namespace admix::dem::test

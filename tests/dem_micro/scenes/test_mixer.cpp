// SPDX-License-Identifier: MIT
// The mixer scene (mixer.hpp) on small loads: a Couette cell with carriers and agglomerates keeps
// every drug primary and carrier in the cell, gives the same bits for the same seed, samples on
// its interval, counts collisions, resumes from a checkpoint in the same bits; the carrier-only mode runs at a larger time step; multisphere
// carriers of one shape share their models; a vibrating cell drives its load; bad input is named.
#include "dem_micro/scenes/mixer.hpp"
#include "scenes_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace admix::dem {
namespace {

using V3 = Eigen::Vector3d;

Species soft(double radius, double E, double gamma) {
  Species s;
  s.radius = radius;
  s.density = 1500.0;
  s.material.youngs_modulus = E;
  s.material.restitution = 0.5;
  s.material.sliding_friction = 0.5;
  s.material.rolling_friction = 0.02;
  s.work_of_adhesion = gamma;
  return s;
}

// A 2x2x2 cube of touching primaries (a small dense agglomerate) about its centroid.
std::vector<V3> cube_agglomerate(double r) {
  std::vector<V3> p;
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b)
      for (int c = 0; c < 2; ++c) p.push_back(r * V3(2 * a - 1, 2 * b - 1, 2 * c - 1));
  return p;
}

MixerDef small_couette() {
  MixerDef d;
  d.kind = MixerKind::Couette;
  d.couette.inner_radius = 0.3e-3;
  d.couette.outer_radius = 0.42e-3;
  d.couette.height = 0.2e-3;
  d.couette.angular_velocity = 200.0;
  d.couette.spin_up_time = 0.5e-3;
  d.carrier = soft(25e-6, 5e6, 0.01);
  d.n_carriers = 20;
  d.drug = soft(4e-6, 5e6, 0.01);
  d.agglomerates = {cube_agglomerate(4e-6)};
  d.n_agglomerates = 6;
  d.n_free_drug = 4;
  d.gamma_drug_carrier = 0.02;
  d.wall_material = d.carrier.material;
  d.settle_time = 1e-3;
  d.mix_time = 3e-3;
  d.sample_interval = 0.5e-3;
  d.seed = 3;
  return d;
}

bool inside_couette(const MixerDef& d, const V3& x) {
  const double rho = x.head<2>().norm();
  return rho > d.couette.inner_radius && rho < d.couette.outer_radius && x.z() > 0.0 && x.z() < d.couette.height;
}

TEST(Mixer, CouetteKeepsItsLoadAndIsDeterministic) {
  const MixerDef d = small_couette();
  const MixerResult r = run_mixer(d);
  const int n_drug = d.n_agglomerates * 8 + d.n_free_drug;
  ASSERT_EQ(r.layout.n_particles, d.n_carriers + n_drug);
  // Samples: the start of the drive and every 0.5 ms of the 3 ms.
  ASSERT_EQ(r.samples.size(), 7u);
  EXPECT_NEAR(r.samples.back().time, d.mix_time, r.dt);
  for (const MixerSample& s : r.samples) {
    EXPECT_EQ(s.n_drug, n_drug);
    EXPECT_EQ(s.n_attached + static_cast<int>(std::lround(s.free_fraction * n_drug)), n_drug);
    int load = 0;
    for (int k : s.load) load += k;
    EXPECT_EQ(load, s.n_attached);
    EXPECT_GE(s.mixing_index, -1e-12);
    EXPECT_LE(s.mixing_index, 1.0 + 1e-12);
  }
  EXPECT_EQ(r.samples.front().damage_ratio, 0.0);
  EXPECT_GT(r.samples.front().drug_drug, 0);
  for (const V3& x : r.frames.back().position) EXPECT_TRUE(inside_couette(d, x)) << x.transpose();
  // Work done by the walls (the rotating cylinder on the carriers that touch it) is never negative
  // here: the load starts at rest (wall work itself: test_moving_walls.cpp).
  EXPECT_GE(r.samples.back().wall_work_J, 0.0);
  EXPECT_GT(r.samples.back().ke_translational[0], 0.0);
  // Collisions were counted during the drive.
  EXPECT_GT(r.stats.carrier_wall_rate_per_s, 0.0);
  EXPECT_EQ(r.stats.n_carriers, d.n_carriers);
  EXPECT_NEAR(r.stats.duration_s, d.mix_time, r.dt);
  ASSERT_EQ(r.stats.speed_by_class.size(), 3u);
  for (const auto& h : r.stats.speed_by_class) {
    double p = 0.0;
    for (double x : h.probability) p += x;
    if (h.n_events > 0) {
      EXPECT_NEAR(p, 1.0, 1e-12) << h.pair_class;
    }
  }
  // Same definition and seed: the same bits.
  const MixerResult again = run_mixer(d);
  ASSERT_EQ(again.frames.back().position.size(), r.frames.back().position.size());
  for (std::size_t k = 0; k < r.frames.back().position.size(); ++k)
    EXPECT_EQ(again.frames.back().position[k], r.frames.back().position[k]);
  EXPECT_EQ(again.samples.back().mixing_index, r.samples.back().mixing_index);
  EXPECT_EQ(again.stats.carrier_carrier_rate_per_s, r.stats.carrier_carrier_rate_per_s);
}

TEST(Mixer, ResumedFromACheckpointEndsInTheSameBits) {
  const MixerDef d = small_couette();
  const MixerResult straight = run_mixer(d);
  std::vector<std::vector<std::uint8_t>> saved;
  MixerCheckpoints every2;
  every2.every_samples = 2;
  every2.write = [&](const std::vector<std::uint8_t>& b) { saved.push_back(b); };
  const MixerResult with_checkpoints = run_mixer(d, {}, every2);
  ASSERT_EQ(saved.size(), 2u);  // after samples 2 and 4 of 6 (none after the last)
  EXPECT_EQ(with_checkpoints.frames.back().position, straight.frames.back().position);
  for (const auto& state : saved) {
    MixerCheckpoints resume;
    resume.resume = state;
    const MixerResult r = run_mixer(d, {}, resume);
    ASSERT_EQ(r.samples.size(), straight.samples.size());
    for (std::size_t k = 0; k < r.samples.size(); ++k) {
      EXPECT_EQ(r.samples[k].mixing_index, straight.samples[k].mixing_index) << "sample " << k;
      EXPECT_EQ(r.samples[k].wall_work_J, straight.samples[k].wall_work_J) << "sample " << k;
      EXPECT_EQ(r.samples[k].ke_translational, straight.samples[k].ke_translational) << "sample " << k;
    }
    EXPECT_EQ(r.frames.back().position, straight.frames.back().position);
    EXPECT_EQ(r.frames.back().velocity, straight.frames.back().velocity);
    EXPECT_EQ(r.steps, straight.steps);
    // The whole collision statistics: rates and contact begins of every class, f(V) per class,
    // the cluster-size rates and the exposure.
    test::expect_same_collision_stats(r.stats, straight.stats);
  }
  // A state of another definition, or a damaged one, is refused.
  MixerDef other = d;
  other.seed = 4;
  MixerCheckpoints resume;
  resume.resume = saved[0];
  EXPECT_THROW(run_mixer(other, {}, resume), std::invalid_argument);
  resume.resume.resize(resume.resume.size() / 2);
  EXPECT_THROW(run_mixer(d, {}, resume), std::invalid_argument);
}

TEST(Mixer, CarrierOnlyRunsAtTheCarriersTimeStep) {
  MixerDef full = small_couette();
  full.mix_time = 1e-3;
  full.sample_interval = 0.5e-3;
  MixerDef only = full;
  only.carrier_only = true;
  const MixerResult a = run_mixer(full);
  const MixerResult b = run_mixer(only);
  EXPECT_EQ(b.layout.n_particles, full.n_carriers + full.n_agglomerates);
  // The stand-in of 8 primaries at packing 0.5: R = r (16)^(1/3) = 2.52 r at half the density;
  // the Rayleigh time goes as R sqrt(rho), so dt grows by 2.52 sqrt(0.5).
  EXPECT_NEAR(b.dt / a.dt, std::cbrt(8.0 / 0.5) * std::sqrt(0.5), 1e-9);
  EXPECT_LT(b.steps, a.steps);
  EXPECT_EQ(b.stats.mode, "carrier-only");
  EXPECT_EQ(b.regime, "");
}

TEST(Mixer, MultisphereCarriersAndVibratingCell) {
  MixerDef d;
  d.kind = MixerKind::Vibrating;
  d.vibrating.size = V3(0.4e-3, 0.4e-3, 0.4e-3);
  d.vibrating.amplitude = V3(0.0, 0.0, 40e-6);
  d.vibrating.frequency = V3(0.0, 0.0, 200.0);
  d.carrier = soft(25e-6, 5e6, 0.01);
  d.wall_material = d.carrier.material;
  // A dumbbell carrier: two sub-spheres, mass and inertia of the pair.
  CarrierBody b;
  b.name = "dumbbell";
  const double r = 20e-6;
  b.offsets = {V3(-15e-6, 0, 0), V3(15e-6, 0, 0)};
  b.radii = {r, r};
  const double m1 = 1500.0 * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  b.mass = 2 * m1;
  b.principal_inertia = V3(0.8 * m1 * r * r, 0.8 * m1 * r * r + 2 * m1 * 15e-6 * 15e-6,
                           0.8 * m1 * r * r + 2 * m1 * 15e-6 * 15e-6);
  d.bodies = {b};
  d.n_carriers = 6;
  d.drug = soft(4e-6, 5e6, 0.01);
  d.n_free_drug = 20;
  d.settle_time = 1e-3;
  d.mix_time = 2e-3;
  d.sample_interval = 1e-3;
  const MixerResult res = run_mixer(d);
  EXPECT_EQ(res.layout.n_particles, 6 * 2 + 20);
  ASSERT_EQ(res.frames.back().body_position.size(), 6u);
  for (const V3& x : res.frames.back().body_position) {
    EXPECT_GT(x.minCoeff(), -40e-6);
    EXPECT_LT(x.maxCoeff(), 0.44e-3);
  }
  // The equivalent radius of a carrier is that of its volume at the carrier density.
  EXPECT_NEAR(res.layout.carrier_radius[0], std::cbrt(2.0) * r, 1e-12);
  EXPECT_GT(res.samples.back().wall_work_J, 0.0);
}

TEST(Mixer, BadInputIsNamed) {
  MixerDef d = small_couette();
  d.couette.outer_radius = d.couette.inner_radius;
  try {
    validate_mixer(d);
    FAIL() << "intersecting walls accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("walls intersect"), std::string::npos) << e.what();
  }
  d = small_couette();
  d.n_carriers = 800;
  try {
    validate_mixer(d);
    FAIL() << "overfull cell accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("too small for its load"), std::string::npos) << e.what();
  }
  d = small_couette();
  d.couette.angular_velocity = 0.0;
  EXPECT_THROW(validate_mixer(d), std::invalid_argument);
}

}  // namespace
}  // namespace admix::dem

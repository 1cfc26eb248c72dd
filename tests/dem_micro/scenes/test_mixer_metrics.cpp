// SPDX-License-Identifier: MIT
// Blend metrics of the mixers (mixer_metrics.hpp) on hand-built arrangements: M = 0 with no drug
// on any carrier, M = 1 with equal loads, the variance formula on unequal loads, SAC and layers of
// a hand-built coating, attachment through chains, lumps, and the regime rules on synthetic series.
#include "dem_micro/scenes/mixer_metrics.hpp"
#include "dem_micro/scenes/mixer_stats.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace admix::dem {
namespace {

using V3 = Eigen::Vector3d;

TEST(MixingIndex, ZeroSegregatedOneEqualLoads) {
  const std::vector<int> none{0, 0, 0, 0};
  EXPECT_DOUBLE_EQ(mixing_index(none, 40), 0.0);  // all 40 drug free: sigma = sigma_0
  const std::vector<int> all_on_one{40, 0, 0, 0};
  EXPECT_NEAR(mixing_index(all_on_one, 40), 1.0 - (3 * 100.0 + 900.0) / 3.0 / (4 * 100.0 / 3.0), 1e-15);
  const std::vector<int> equal{10, 10, 10, 10};
  EXPECT_DOUBLE_EQ(mixing_index(equal, 40), 1.0);
  // sigma^2 = ((12-10)^2 + (8-10)^2 + 0 + 0) / 3 = 8/3; sigma_0^2 = 4 * 100 / 3 -> M = 1 - 0.02.
  const std::vector<int> near{12, 8, 10, 10};
  EXPECT_NEAR(mixing_index(near, 40), 0.98, 1e-15);
}

// Two carrier spheres of radius R at +-x; drug of radius r placed by hand.
struct Arrangement {
  std::vector<V3> pos;
  std::vector<double> radius;
  std::vector<int> role, carrier_of;
  std::vector<IndexPair> touching;
  std::vector<double> carrier_radius;
  int add(const V3& x, double rr, Role ro, int carrier) {
    pos.push_back(x);
    radius.push_back(rr);
    role.push_back(static_cast<int>(ro));
    carrier_of.push_back(carrier);
    return static_cast<int>(pos.size()) - 1;
  }
  BlendInput input(double r) const { return BlendInput{pos, radius, role, carrier_of, touching, carrier_radius, r}; }
};

TEST(BlendMetrics, HandBuiltCoatingGivesSacLayersAndAttachment) {
  const double R = 50e-6, r = 2.5e-6;
  Arrangement a;
  a.carrier_radius = {R, R};
  const int c0 = a.add(V3(-200e-6, 0, 0), R, Role::Carrier, 0);
  const int c1 = a.add(V3(200e-6, 0, 0), R, Role::Carrier, 1);
  // Carrier 0: 6 drug in direct contact along the axes, one second-layer drug on top of the +z one.
  int top = -1;
  for (int k = 0; k < 6; ++k) {
    V3 d = V3::Zero();
    d[k / 2] = (k % 2 ? -1.0 : 1.0);
    const int id = a.add(a.pos[0] + (R + r) * d, r, Role::Drug, -1);
    a.touching.push_back({c0, id});
    if (k == 4) top = id;
  }
  const int second = a.add(a.pos[0] + (R + 3 * r) * V3::UnitZ(), r, Role::Drug, -1);
  a.touching.push_back({top, second});
  // Carrier 1: 2 direct drug; one free drug pair far away.
  for (int k = 0; k < 2; ++k) {
    const int id = a.add(a.pos[1] + (R + r) * (k ? V3(V3::UnitY()) : V3(-V3::UnitY())), r, Role::Drug, -1);
    a.touching.push_back({c1, id});
  }
  const int f1 = a.add(V3(0, 500e-6, 0), r, Role::Drug, -1);
  const int f2 = a.add(V3(0, 500e-6 + 2 * r, 0), r, Role::Drug, -1);
  a.touching.push_back({f1, f2});
  const MixerSample s = measure_blend(a.input(r), 2, 0);
  EXPECT_EQ(s.n_drug, 11);
  EXPECT_EQ(s.n_attached, 9);
  EXPECT_EQ(s.n_direct, 8);
  EXPECT_EQ(s.n_indirect, 1);
  EXPECT_NEAR(s.free_fraction, 2.0 / 11.0, 1e-15);
  ASSERT_EQ(s.load.size(), 2u);
  EXPECT_EQ(s.load[0], 7);
  EXPECT_EQ(s.load[1], 2);
  ASSERT_EQ(s.layer_counts.size(), 2u);
  EXPECT_EQ(s.layer_counts[0], 8);
  EXPECT_EQ(s.layer_counts[1], 1);
  // SAC = 8 pi r^2 / (2 x 4 pi R^2) x 100 %.
  EXPECT_NEAR(s.sac_percent, 100.0 * 8 * r * r / (8 * R * R), 1e-12);
  EXPECT_DOUBLE_EQ(s.coated_fraction, 1.0);
  EXPECT_EQ(s.drug_drug, 2);
  EXPECT_EQ(s.drug_carrier, 8);
  EXPECT_EQ(s.n_free_clusters, 1);
  EXPECT_EQ(s.largest_free_cluster, 2);
  EXPECT_EQ(s.n_lumps, 0);
  // M with n_bar = 11 / 2: sigma^2 = (1.5^2 + 3.5^2) / 1, sigma_0^2 = 2 x 5.5^2.
  EXPECT_NEAR(s.mixing_index, 1.0 - (1.5 * 1.5 + 3.5 * 3.5) / (2 * 5.5 * 5.5), 1e-12);
  // A drug bridging both carriers makes a lump of two; damage against 4 initial contacts.
  const int bridge = a.add(V3(0, 0, 0), r, Role::Drug, -1);
  a.touching.push_back({c0, bridge});
  a.touching.push_back({c1, bridge});
  const MixerSample t = measure_blend(a.input(r), 2, 4);
  EXPECT_EQ(t.n_lumps, 1);
  EXPECT_EQ(t.largest_lump, 2);
  EXPECT_NEAR(t.damage_ratio, (4.0 - 2.0) / 4.0, 1e-15);
}

TEST(BlendMetrics, FourthLayerIsNotCoated) {
  const double R = 50e-6, r = 2.5e-6;
  Arrangement a;
  a.carrier_radius = {R, R};
  const int c0 = a.add(V3::Zero(), R, Role::Carrier, 0);
  a.add(V3(1e-3, 0, 0), R, Role::Carrier, 1);
  int prev = c0;
  for (int l = 1; l <= 4; ++l) {
    const int id = a.add((R + (2 * l - 1) * r) * V3::UnitZ(), r, Role::Drug, -1);
    a.touching.push_back({prev, id});
    prev = id;
  }
  const MixerSample s = measure_blend(a.input(r), 2, 0);
  ASSERT_EQ(s.layer_counts.size(), 4u);
  for (int c : s.layer_counts) EXPECT_EQ(c, 1);
  EXPECT_DOUBLE_EQ(s.coated_fraction, 0.0);  // drug in four layers; carrier 1 has none
}

MixerSample series_point(double m, double free, double damage) {
  MixerSample s;
  s.n_drug = 100;
  s.mixing_index = m;
  s.free_fraction = free;
  s.damage_ratio = damage;
  return s;
}

TEST(RegimeRules, SyntheticSeriesGiveTheFourRegimes) {
  auto series = [](double m_end, double free_end, double dmg_end) {
    std::vector<MixerSample> v;
    for (int k = 0; k <= 20; ++k) {
      const double f = k / 20.0;
      v.push_back(series_point(f * m_end, f * free_end, f * dmg_end));
    }
    return v;
  };
  EXPECT_EQ(classify_regime(series(0.8, 0.05, 0.4), 0.5), "sufficient");
  EXPECT_EQ(classify_regime(series(0.7, 0.4, 0.6), 0.5), "excess");
  EXPECT_EQ(classify_regime(series(0.2, 0.05, 0.05), 2.0), "insufficient-coalescence");
  EXPECT_EQ(classify_regime(series(0.2, 0.05, 0.05), 0.5), "insufficient-jamming");
  // The plateau is the mean of the last 20 %: a late dip below the threshold changes the verdict.
  auto s = series(0.8, 0.05, 0.4);
  for (std::size_t k = 17; k < s.size(); ++k) s[k].mixing_index = 0.3;
  EXPECT_EQ(classify_regime(s, 0.5), "insufficient-jamming");
  EXPECT_EQ(classify_regime({}, 0.5), "");
}

// Samples every 1 ms: M and free fraction ramp linearly until t_flat, then stay.
std::vector<MixerSample> ramp_then_flat(int n, int k_flat, double m_end, double free_end) {
  std::vector<MixerSample> v;
  for (int k = 0; k < n; ++k) {
    const double f = std::min(1.0, static_cast<double>(k) / k_flat);
    MixerSample s = series_point(f * m_end, 0.6 + f * (free_end - 0.6), 0.0);
    s.time = 1e-3 * k;
    v.push_back(s);
  }
  return v;
}

TEST(PlateauRules, RampThenFlatSettlesWhereTheRampEnds) {
  // 51 samples, flat from sample 20 (t = 20 ms): the settled stretch starts within the band, at
  // the ramp sample whose M and free fraction are within 0.05 / 0.02 of the end values.
  const auto s = ramp_then_flat(51, 20, 0.8, 0.1);
  const Plateau p = find_plateau(s);
  EXPECT_TRUE(p.reached);
  // M ramps 0.04 per sample, free drug 0.025 per sample: free drug enters its band at sample 20.
  EXPECT_NEAR(p.since_s, 20e-3, 1e-12);
  EXPECT_NEAR(p.settled_fraction, 31.0 / 51.0, 1e-12);
}

TEST(PlateauRules, ARampToTheEndOrALateStepIsNotAPlateau) {
  // Still ramping at the end (the regime would be read from a moving blend).
  EXPECT_FALSE(find_plateau(ramp_then_flat(51, 50, 0.8, 0.1)).reached);
  // Flat from sample 35 of 51: settled over 16/51 = 31 % < 40 % of the samples.
  const Plateau late = find_plateau(ramp_then_flat(51, 35, 0.8, 0.1));
  EXPECT_FALSE(late.reached);
  EXPECT_GT(late.settled_fraction, 0.2);
  // Flat from the start with noise inside the band: settled since t = 0.
  auto noisy = ramp_then_flat(41, 1, 0.5, 0.2);
  for (std::size_t k = 0; k < noisy.size(); ++k) noisy[k].mixing_index += (k % 2 ? 0.03 : -0.03);
  const Plateau p = find_plateau(noisy);
  EXPECT_TRUE(p.reached);
  EXPECT_NEAR(p.since_s, 1e-3, 1e-12);
  // A final jump out of the band: nothing settled.
  auto jump = ramp_then_flat(41, 5, 0.5, 0.2);
  jump.back().mixing_index = 0.9;
  EXPECT_FALSE(find_plateau(jump).reached);
  EXPECT_FALSE(find_plateau({}).reached);
}

TEST(CollisionCounter, OneCollisionPerTouchOfTwoBodiesAndHistogram) {
  MixerLayout L;
  // Carrier 0: particles 0, 1 (sub-spheres); carrier 1: 2, 3; particle 4 a free drug.
  L.carrier_of = {0, 0, 1, 1, -1};
  L.role = {0, 0, 0, 0, 1};
  L.agglomerate_of = {-1, -1, -1, -1, -1};
  L.radius = {50e-6, 50e-6, 50e-6, 50e-6, 2.5e-6};
  L.carrier_radius = {50e-6, 50e-6};
  // Steps of 1 ms: the carriers part for 5 ms before they touch again, a real separation.
  CollisionCounter cc(L, 2, {0.0, 0.1, 1.0}, {1, 2, 10}, 0, CollisionRule{1e-3, 0.01});
  Attachment att;
  att.owner = {0, 0, 1, 1, -1};
  att.free_cluster = {-1, -1, -1, -1, 0};
  att.free_cluster_size = {3};
  cc.set_clusters(att);
  const std::vector<ContactEvent> ev{
      {1, 0, 2, true, 0.05},  {2, 1, 3, true, 0.5},   // one collision (second pair while touching)
      {3, 0, 2, false, 0.0},  {4, 1, 3, false, 0.0},  // ends
      {9, 1, 2, true, 0.5},                            // a second collision
      {5, 0, -1, true, 0.3},  {6, 0, -1, false, 0.0}, // carrier 0 on wall 0
      {7, 4, 2, true, 0.2},   {8, 4, 3, true, 0.2},   // the free cluster hits carrier 1 once
  };
  cc.count(ev);
  const records::CollisionStats s = cc.finish(2.0, "full");
  EXPECT_DOUBLE_EQ(s.carrier_carrier_rate_per_s, 2.0 * 2 / (2 * 2.0));
  EXPECT_DOUBLE_EQ(s.carrier_wall_rate_per_s, 1.0 / (2 * 2.0));
  EXPECT_DOUBLE_EQ(s.agglomerate_carrier_rate_per_s, 1.0 / (2 * 2.0));
  ASSERT_EQ(s.cluster_carrier_rate_per_s.size(), 2u);
  EXPECT_DOUBLE_EQ(s.cluster_carrier_rate_per_s[1], 1.0 / (2 * 2.0));  // size 3 in [2, 10)
  ASSERT_EQ(s.speed_by_class.size(), 3u);
  EXPECT_EQ(s.speed_by_class[0].n_events, 2);
  EXPECT_DOUBLE_EQ(s.speed_by_class[0].probability[0], 0.5);  // 0.05 m/s
  EXPECT_DOUBLE_EQ(s.speed_by_class[0].probability[1], 0.5);  // 0.5 m/s
  EXPECT_DOUBLE_EQ(s.speed_by_class[0].mean_m_s, 0.275);
  // One sample opened an interval that no later sample closed: no exposure yet.
  EXPECT_TRUE(s.free_clusters_per_carrier.empty());
}

// The exposure behind the impact rates: free clusters per carrier and size bin, averaged over
// the closed sample intervals; stand-ins (carrier-only mode) count as N_0 clusters throughout.
TEST(CollisionCounter, ExposureIsTheMeanOfTheFreeClustersOpeningEachInterval) {
  MixerLayout L;
  L.carrier_of = {0, 1, -1, -1, -1, -1};
  L.role = {0, 0, 1, 1, 1, 3};
  L.agglomerate_of = {-1, -1, 0, 0, 0, 1};
  L.radius = {50e-6, 50e-6, 2.5e-6, 2.5e-6, 2.5e-6, 10e-6};
  L.carrier_radius = {50e-6, 50e-6};
  CollisionCounter cc(L, 2, {0.0, 1.0}, {1, 2, 10}, 8, CollisionRule{1e-7, 0.01});
  Attachment a;
  a.owner = {0, 1, -1, -1, -1, -1};
  a.free_cluster = {-1, -1, 0, 0, 1, -1};
  a.free_cluster_size = {2, 1};  // a pair and a single
  cc.set_clusters(a);            // opens interval 1
  a.owner = {0, 1, 0, 0, -1, -1};
  a.free_cluster = {-1, -1, -1, -1, 0, -1};
  a.free_cluster_size = {1};     // the pair attached
  cc.set_clusters(a);            // closes 1, opens 2
  cc.set_clusters(a);            // closes 2, opens 3 (never closed)
  const records::CollisionStats s = cc.finish(1.0, "full");
  ASSERT_EQ(s.free_clusters_per_carrier.size(), 2u);
  // Bin [1, 2): singles 1 and 1 over two intervals and two carriers; bin [2, 10): the pair once,
  // the stand-in (size 8) in both.
  EXPECT_DOUBLE_EQ(s.free_clusters_per_carrier[0], (1.0 + 1.0) / (2 * 2));
  EXPECT_DOUBLE_EQ(s.free_clusters_per_carrier[1], (2.0 + 1.0) / (2 * 2));
}

}  // namespace
}  // namespace admix::dem

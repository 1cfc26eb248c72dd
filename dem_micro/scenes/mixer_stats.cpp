// SPDX-License-Identifier: MIT
// Collision statistics of a mixer from contact events (mixer_stats.hpp).
#include "dem_micro/scenes/mixer_stats.hpp"

#include <algorithm>
#include <cmath>
#include <map>

namespace admix::dem {
namespace {
std::size_t uz(int k) { return static_cast<std::size_t>(k); }
}  // namespace

CollisionCounter::CollisionCounter(const MixerLayout& layout, int n_carriers, std::vector<double> speed_edges,
                                   std::vector<int> cluster_edges, int stand_in_size, CollisionRule rule)
    : layout_(layout),
      n_carriers_(n_carriers),
      speed_edges_(std::move(speed_edges)),
      cluster_edges_(std::move(cluster_edges)),
      stand_in_size_(stand_in_size),
      rule_(rule),
      ac_by_size_(cluster_edges_.size() - 1, 0),
      ac_begins_by_size_(cluster_edges_.size() - 1, 0),
      open_by_size_(cluster_edges_.size() - 1, 0),
      exposure_by_size_(cluster_edges_.size() - 1, 0) {
  // A stand-in's size in the gap rule: the volume-equivalent radius of its spheres (the sphere
  // itself for an equivalent sphere, not one primary of a rigid clump).
  std::map<int, double> r3;
  for (std::size_t p = 0; p < layout_.role.size(); ++p)
    if (layout_.role[p] == static_cast<int>(Role::StandIn)) r3[layout_.agglomerate_of[p]] += std::pow(layout_.radius[p], 3);
  n_stand_ins_ = static_cast<int>(r3.size());
  for (const auto& [a, v] : r3) stand_in_radius_[a] = std::cbrt(v);
}

std::size_t CollisionCounter::size_bin(int size) const {
  const auto it = std::upper_bound(cluster_edges_.begin(), cluster_edges_.end(), size);
  return static_cast<std::size_t>(std::clamp<std::ptrdiff_t>(it - cluster_edges_.begin() - 1, 0,
                                                             static_cast<std::ptrdiff_t>(ac_by_size_.size()) - 1));
}

void CollisionCounter::set_clusters(const Attachment& a) {
  owner_ = a.owner;
  free_cluster_ = a.free_cluster;
  free_cluster_size_ = a.free_cluster_size;
  seen_this_interval_.clear();
  hit_this_interval_.clear();
  // The interval the previous sample opened is closed: its clusters were exposed during it.
  if (opened_) {
    for (std::size_t b = 0; b < open_by_size_.size(); ++b) exposure_by_size_[b] += open_by_size_[b];
    ++intervals_;
  }
  std::fill(open_by_size_.begin(), open_by_size_.end(), 0);
  for (int size : free_cluster_size_) ++open_by_size_[size_bin(size)];
  if (n_stand_ins_ > 0) open_by_size_[size_bin(stand_in_size_)] += n_stand_ins_;
  opened_ = true;
}

CollisionCounter::Begin CollisionCounter::touch(TouchMap& m, std::pair<int, int> key, const ContactEvent& e,
                                                double radius) {
  Touch& t = m[key];
  if (!e.begin) {
    // A contact that was touching before the drive may end in it (its count starts at 0).
    t.touching = std::max(0, t.touching - 1);
    if (t.touching == 0) {
      t.end_step = e.step;
      t.end_speed = e.normal_speed;
    }
    return Begin::None;
  }
  if (++t.touching != 1) return Begin::None;
  // The last sub-sphere pair let go in this very step and another took over (a multisphere touch
  // moving from one pair to the next): the same touch, whatever the order of the two events.
  if (t.end_step == e.step) return Begin::None;
  if (t.end_step < 0) return Begin::Collision;
  // The gap opened since the last touch ended: a flight under constant relative normal
  // acceleration that leaves and returns at the mean u of the two normal speeds peaks at
  // u dt / 4 (the ballistic apex (u / 2) (dt / 2)).
  const double u = 0.5 * (std::max(0.0, -t.end_speed) + std::max(0.0, e.normal_speed));
  const double gap = 0.25 * u * static_cast<double>(e.step - t.end_step) * rule_.dt;
  return gap > rule_.merge_gap_fraction * radius ? Begin::Collision : Begin::Contact;
}

void CollisionCounter::count(std::span<const ContactEvent> events) {
  for (const ContactEvent& e : events) handle(e, true);
}

void CollisionCounter::prime(std::span<const ContactEvent> touching) {
  for (const ContactEvent& e : touching) handle(e, false);
}

void CollisionCounter::handle(const ContactEvent& e, bool tally) {
  const auto& carrier_of = layout_.carrier_of;
  const auto& carrier_r = layout_.carrier_radius;
  // One more contact begin of a class and, when it is a collision, one more collision.
  auto add = [&](Begin b, std::vector<double>& begins, std::vector<double>& collisions) {
    if (b == Begin::None || !tally) return;
    begins.push_back(std::abs(e.normal_speed));
    if (b == Begin::Collision) collisions.push_back(std::abs(e.normal_speed));
  };
  // An impact of a cluster of `size` on a carrier: a contact begin and, maybe, a collision.
  auto add_impact = [&](bool begin, bool collision, int size) {
    if (begin) {
      ac_begin_speed_.push_back(std::abs(e.normal_speed));
      ++ac_begins_by_size_[size_bin(size)];
    }
    if (collision) {
      ac_speed_.push_back(std::abs(e.normal_speed));
      ++ac_by_size_[size_bin(size)];
    }
  };
  const int ci = carrier_of[uz(e.i)];
  if (e.j < 0) {  // a wall
    if (ci >= 0) add(touch(cw_touching_, {ci, -1 - e.j}, e, carrier_r[uz(ci)]), cw_begin_speed_, cw_speed_);
    return;
  }
  const int cj = carrier_of[uz(e.j)];
  if (ci >= 0 && cj >= 0) {
    if (ci != cj)
      add(touch(cc_touching_, {std::min(ci, cj), std::max(ci, cj)}, e, std::min(carrier_r[uz(ci)], carrier_r[uz(cj)])),
          cc_begin_speed_, cc_speed_);
    return;
  }
  if (ci < 0 && cj < 0) return;
  const int carrier = ci >= 0 ? ci : cj;
  const int q = ci >= 0 ? e.j : e.i;
  if (layout_.role[uz(q)] == static_cast<int>(Role::StandIn)) {
    const int a = layout_.agglomerate_of[uz(q)];
    const Begin b = touch(sc_touching_, {a, carrier}, e, std::min(carrier_r[uz(carrier)], stand_in_radius_.at(a)));
    if (tally) add_impact(b != Begin::None, b == Begin::Collision, stand_in_size_);
    return;
  }
  // Drug and fines: every touch of a particle and a carrier is followed (its end opens the gap
  // test of the next), an impact only where the particle was free at the last sample, counted
  // once per cluster, carrier and interval.
  const Begin b = touch(fc_touching_, {q, carrier}, e, std::min(carrier_r[uz(carrier)], layout_.radius[uz(q)]));
  if (!tally || b == Begin::None || owner_.empty() || owner_[uz(q)] >= 0) return;
  const int label = free_cluster_[uz(q)];
  if (label < 0) return;
  const bool first_begin = seen_this_interval_.insert({label, carrier}).second;
  const bool first_hit = b == Begin::Collision && hit_this_interval_.insert({label, carrier}).second;
  add_impact(first_begin, first_hit, free_cluster_size_[uz(label)]);
}

records::SpeedHistogram speed_histogram(const std::string& pair_class, std::span<const double> speeds,
                                        std::span<const double> edges) {
  records::SpeedHistogram h;
  h.pair_class = pair_class;
  h.bin_edges_m_s.assign(edges.begin(), edges.end());
  h.probability.assign(edges.size() - 1, 0.0);
  double sum = 0.0;
  for (double v : speeds) {
    const auto it = std::upper_bound(edges.begin(), edges.end(), v);
    const auto bin = std::clamp<std::ptrdiff_t>(it - edges.begin() - 1, 0,
                                                static_cast<std::ptrdiff_t>(h.probability.size()) - 1);
    h.probability[static_cast<std::size_t>(bin)] += 1.0;
    sum += v;
  }
  h.n_events = static_cast<long long>(speeds.size());
  if (!speeds.empty()) {
    for (double& p : h.probability) p /= static_cast<double>(speeds.size());
    h.mean_m_s = sum / static_cast<double>(speeds.size());
  }
  return h;
}

records::CollisionStats CollisionCounter::finish(double duration_s, const std::string& mode) const {
  records::CollisionStats s;
  s.n_carriers = n_carriers_;
  s.duration_s = duration_s;
  s.mode = mode;
  s.collision_gap_fraction = rule_.merge_gap_fraction;
  const double per = n_carriers_ > 0 && duration_s > 0.0 ? 1.0 / (n_carriers_ * duration_s) : 0.0;
  auto n = [](const std::vector<double>& v) { return static_cast<double>(v.size()); };
  // Each carrier-carrier collision involves two carriers: it counts for both.
  s.carrier_carrier_rate_per_s = 2.0 * n(cc_speed_) * per;
  s.carrier_wall_rate_per_s = n(cw_speed_) * per;
  s.agglomerate_carrier_rate_per_s = n(ac_speed_) * per;
  s.carrier_carrier_contact_rate_per_s = 2.0 * n(cc_begin_speed_) * per;
  s.carrier_wall_contact_rate_per_s = n(cw_begin_speed_) * per;
  s.agglomerate_carrier_contact_rate_per_s = n(ac_begin_speed_) * per;
  auto histogram = [&](const std::string& pair_class, const std::vector<double>& collisions,
                       const std::vector<double>& begins) {
    records::SpeedHistogram h = speed_histogram(pair_class, collisions, speed_edges_);
    const records::SpeedHistogram b = speed_histogram(pair_class, begins, speed_edges_);
    h.n_contact_begins = b.n_events;
    h.contact_probability = b.probability;
    return h;
  };
  const auto ac = histogram("cluster-carrier", ac_speed_, ac_begin_speed_);
  // f(V) of the impacts the population balance uses: none when no impact was seen (its rate is 0).
  if (ac.n_events > 0) {
    s.speed_bin_edges_m_s = ac.bin_edges_m_s;
    s.speed_probability = ac.probability;
  }
  s.cluster_size_edges = cluster_edges_;
  for (long long c : ac_by_size_) s.cluster_carrier_rate_per_s.push_back(static_cast<double>(c) * per);
  for (long long c : ac_begins_by_size_) s.cluster_carrier_contact_rate_per_s.push_back(static_cast<double>(c) * per);
  if (intervals_ > 0 && n_carriers_ > 0)
    for (long long e : exposure_by_size_)
      s.free_clusters_per_carrier.push_back(static_cast<double>(e) / (static_cast<double>(intervals_) * n_carriers_));
  s.speed_by_class = {histogram("carrier-carrier", cc_speed_, cc_begin_speed_),
                      histogram("carrier-wall", cw_speed_, cw_begin_speed_), ac};
  return s;
}

namespace {
using Key = std::pair<int, int>;
template <class Map>
void put_map(ByteWriter& w, const Map& m) {
  std::vector<std::int64_t> flat;
  std::vector<double> speeds;
  for (const auto& [k, t] : m) {
    flat.insert(flat.end(), {k.first, k.second, t.touching, t.end_step});
    speeds.push_back(t.end_speed);
  }
  w.put(flat);
  w.put(speeds);
}
template <class Map>
void get_map(ByteReader& r, Map& m) {
  const auto flat = r.get<std::vector<std::int64_t>>();
  const auto speeds = r.get<std::vector<double>>();
  if (flat.size() != 4 * speeds.size()) throw std::invalid_argument("checkpoint: corrupt collision counter");
  m.clear();
  for (std::size_t k = 0; k < speeds.size(); ++k) {
    auto& t = m[Key{static_cast<int>(flat[4 * k]), static_cast<int>(flat[4 * k + 1])}];
    t.touching = static_cast<int>(flat[4 * k + 2]);
    t.end_step = flat[4 * k + 3];
    t.end_speed = speeds[k];
  }
}
void put_set(ByteWriter& w, const std::set<Key>& s) {
  std::vector<int> flat;
  for (const auto& [a, b] : s) flat.insert(flat.end(), {a, b});
  w.put(flat);
}
void get_set(ByteReader& r, std::set<Key>& s) {
  const auto flat = r.get<std::vector<int>>();
  s.clear();
  for (std::size_t k = 0; k + 1 < flat.size(); k += 2) s.insert({flat[k], flat[k + 1]});
}
}  // namespace

void CollisionCounter::save(ByteWriter& w) const {
  for (const TouchMap* m : {&cc_touching_, &cw_touching_, &sc_touching_, &fc_touching_}) put_map(w, *m);
  put_set(w, seen_this_interval_);
  put_set(w, hit_this_interval_);
  w.put(owner_);
  w.put(free_cluster_);
  w.put(free_cluster_size_);
  for (const auto* v : {&cc_speed_, &cw_speed_, &ac_speed_, &cc_begin_speed_, &cw_begin_speed_, &ac_begin_speed_}) w.put(*v);
  w.put(ac_by_size_);
  w.put(ac_begins_by_size_);
  w.put(open_by_size_);
  w.put(exposure_by_size_);
  w.put(std::vector<long long>{intervals_, opened_ ? 1 : 0});
}

void CollisionCounter::load(ByteReader& r) {
  for (TouchMap* m : {&cc_touching_, &cw_touching_, &sc_touching_, &fc_touching_}) get_map(r, *m);
  get_set(r, seen_this_interval_);
  get_set(r, hit_this_interval_);
  r.get(owner_);
  r.get(free_cluster_);
  r.get(free_cluster_size_);
  for (auto* v : {&cc_speed_, &cw_speed_, &ac_speed_, &cc_begin_speed_, &cw_begin_speed_, &ac_begin_speed_}) r.get(*v);
  r.get(ac_by_size_);
  r.get(ac_begins_by_size_);
  r.get(open_by_size_);
  r.get(exposure_by_size_);
  const auto counts = r.get<std::vector<long long>>();
  const std::size_t bins = cluster_edges_.size() - 1;
  if (counts.size() != 2 || ac_by_size_.size() != bins || ac_begins_by_size_.size() != bins ||
      open_by_size_.size() != bins || exposure_by_size_.size() != bins)
    throw std::invalid_argument("checkpoint: corrupt collision counter, or its cluster size bins differ from this definition");
  intervals_ = counts[0];
  opened_ = counts[1] != 0;
}

}  // namespace admix::dem

// SPDX-License-Identifier: MIT
// Collision statistics of a mixer from the engine's contact begin/end events (World::events).
// Contacts are grouped into touches of two objects (a carrier, a wall, a drug or fines particle, an
// agglomerate stand-in): a touch begins when the first sub-sphere pair between them touches (their
// touching-pair count goes 0 -> 1) and ends when the last lets go. Every touch is a contact begin;
// a touch is a collision only if the two had really separated since their previous touch:
//   the gap opened between the touches is estimated as that of a flight under a constant relative
//   normal acceleration leaving and returning at the mean u of the separation speed at the end of
//   the previous touch and the approach speed at this one, h = u dt / 4 over the time dt apart
//   (exact for a hop under gravity or a steady push; the sphere's ballistic apex e^2 v^2 / 2g);
//   a touch with h <= merge_gap_fraction x the smaller radius of the two (a stand-in's: its
//   volume-equivalent radius) is the previous
//   collision going on (sliding, rolling, resting contacts that flicker open and shut, bounces
//   too small to part the surfaces), the first touch of a pair in the drive is a collision;
//   touches present when the drive starts go on (prime), and a touch that passes from one
//   sub-sphere pair to another within a step stays one touch.
// The pair classes:
//   * carrier-carrier, carrier-wall: per pair of carriers, per carrier and wall;
//   * cluster-carrier: a drug or fines particle that was free at the last sample (attached to no
//     carrier) touching a carrier is an impact of its free cluster (its contact-graph component at
//     that sample), counted once per cluster, carrier and sample interval, with the cluster's size;
//     an agglomerate stand-in (carrier-only mode) touching a carrier is an impact of an N_0 cluster.
// The speed of a collision is the normal approach speed at its first touch. Rates are per carrier
// and second of drive, f(V) a histogram per pair class (records::CollisionStats), both for the
// collisions and for the raw contact begins. The exposure (free clusters per carrier and size bin)
// is the mean over the intervals of the clusters of the sample that opens each; in carrier-only
// mode the stand-ins are N_0 clusters throughout.
#pragma once

#include "dem_micro/dem.hpp"
#include "dem_micro/engine/byte_archive.hpp"
#include "dem_micro/scenes/mixer.hpp"
#include "dem_micro/scenes/mixer_metrics.hpp"
#include "records/collision_stats.hpp"

#include <cstdint>
#include <map>
#include <set>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace admix::dem {

// When a new touch of two objects is a collision (see above).
struct CollisionRule {
  double dt = 0.0;                   // s per engine step (event steps to time)
  double merge_gap_fraction = 0.0;   // MixerDef::collision_gap_fraction
};

class CollisionCounter {
 public:
  CollisionCounter(const MixerLayout& layout, int n_carriers, std::vector<double> speed_edges,
                   std::vector<int> cluster_edges, int stand_in_size, CollisionRule rule);
  // Free clusters at the sample that opens the next interval.
  void set_clusters(const Attachment& a);
  void count(std::span<const ContactEvent> events);
  // The touches present when the drive starts (as begin events): they go on, and are not counted.
  void prime(std::span<const ContactEvent> touching);
  [[nodiscard]] records::CollisionStats finish(double duration_s, const std::string& mode) const;
  // Checkpoints: everything counted so far.
  void save(ByteWriter& w) const;
  void load(ByteReader& r);

 private:
  // Two objects' touch: sub-sphere pairs touching now and the end of their last touch.
  struct Touch {
    int touching = 0;
    std::int64_t end_step = -1;  // -1: no touch has ended in the drive
    double end_speed = 0.0;      // approach speed at that end (< 0: separating)
  };
  using TouchMap = std::map<std::pair<int, int>, Touch>;
  enum class Begin { None, Contact, Collision };  // what an event starts
  Begin touch(TouchMap& m, std::pair<int, int> key, const ContactEvent& e, double radius);
  void handle(const ContactEvent& e, bool tally);  // one event; tally false: follow the touch only
  std::size_t size_bin(int size) const;  // the cluster-size bin of a size (clamped to the bins)
  const MixerLayout& layout_;
  int n_carriers_;
  std::vector<double> speed_edges_;
  std::vector<int> cluster_edges_;
  int stand_in_size_;
  CollisionRule rule_;
  TouchMap cc_touching_, cw_touching_, sc_touching_, fc_touching_;
  std::set<std::pair<int, int>> seen_this_interval_, hit_this_interval_;  // contact begins, collisions
  std::vector<int> owner_, free_cluster_, free_cluster_size_;
  // Normal speeds at first touch, per class: collisions and contact begins.
  std::vector<double> cc_speed_, cw_speed_, ac_speed_, cc_begin_speed_, cw_begin_speed_, ac_begin_speed_;
  std::vector<long long> ac_by_size_, ac_begins_by_size_;
  int n_stand_ins_ = 0;
  std::map<int, double> stand_in_radius_;   // per stand-in agglomerate, m
  std::vector<long long> open_by_size_;     // free clusters per size bin at the last sample
  std::vector<long long> exposure_by_size_; // their sum over the intervals closed so far
  long long intervals_ = 0;
  bool opened_ = false;                     // a sample has opened an interval
};

// Histogram of speeds on ascending edges (values below the first edge go to the first bin, above
// the last to the last bin), normalised to probabilities.
records::SpeedHistogram speed_histogram(const std::string& pair_class, std::span<const double> speeds,
                                        std::span<const double> edges);

}  // namespace admix::dem

// SPDX-License-Identifier: MIT
// Collision statistics of a mixer, measured by dem_micro's mixer scene from the engine's contact
// begin/end events and consumed by pbm_macro: rates per carrier and the normal impact speed at
// first touch f(V) per pair class. A collision is a touch of two objects that begins after they
// have really separated (the gap opened since their previous touch exceeded
// collision_gap_fraction of the smaller radius; dem_micro/scenes/mixer_stats.hpp); re-touches
// within it (sliding, resting contacts that flicker, tiny bounces) are the same collision. The raw
// contact begins (every touch) are kept beside them. Plain data, SI units, no behaviour. Fields
// may be added (with defaults); existing ones keep their meaning.
#pragma once

#include <string>
#include <vector>

namespace admix::records {

// A histogram of the normal approach speed at first touch, |v_rel . n| (m/s), of one pair class.
struct SpeedHistogram {
  std::string pair_class;                // "carrier-carrier", "carrier-wall", "cluster-carrier", ...
  std::vector<double> bin_edges_m_s;     // ascending, size = probability.size() + 1
  std::vector<double> probability;       // per bin, sums to 1 when n_events > 0
  long long n_events = 0;                // collisions counted
  double mean_m_s = 0.0;                 // mean speed of the counted collisions
  // Every contact begin of the class (collisions and their re-touches) and its f(V) on the same
  // edges; in results written before the rule, every begin was counted as a collision.
  long long n_contact_begins = 0;
  std::vector<double> contact_probability;
};

struct CollisionStats {
  int n_carriers = 0;
  double duration_s = 0.0;                  // simulated time the statistics cover
  double carrier_carrier_rate_per_s = 0.0;  // collisions per carrier per second (each collision counts for both)
  double carrier_wall_rate_per_s = 0.0;     // carrier-wall collisions per carrier per second
  double agglomerate_carrier_rate_per_s = 0.0;  // drug-cluster impacts on carriers, per carrier per second
  // The same counting every contact begin (re-touches of one collision included), and the rule's
  // gap fraction (0: every touch after any opening counts).
  double carrier_carrier_contact_rate_per_s = 0.0;
  double carrier_wall_contact_rate_per_s = 0.0;
  double agglomerate_carrier_contact_rate_per_s = 0.0;
  double collision_gap_fraction = 0.0;
  // Impact-speed distribution f(V) of the cluster-carrier impacts (the PBM's impact kernel input).
  std::vector<double> speed_bin_edges_m_s;
  std::vector<double> speed_probability;
  // Cluster-carrier impact rates by the size of the impacting free cluster (primary counts):
  // bin b holds clusters of size in [cluster_size_edges[b], cluster_size_edges[b + 1]).
  std::vector<int> cluster_size_edges;
  std::vector<double> cluster_carrier_rate_per_s;  // per carrier per second, per size bin
  std::vector<double> cluster_carrier_contact_rate_per_s;  // the same for every contact begin
  // The exposure behind those rates: free clusters per carrier in each size bin (same bins),
  // averaged over the sample intervals of the drive (the clusters of the sample that opens each
  // interval). rate / exposure is the impact rate per free cluster, the population balance's
  // k_imp s(x). Empty in results written before it was recorded.
  std::vector<double> free_clusters_per_carrier;
  // f(V) of every pair class that was counted (carrier-carrier, carrier-wall, cluster-carrier).
  std::vector<SpeedHistogram> speed_by_class;
  // Where the statistics came from: "full" (the mixer with its drug) or "carrier-only".
  std::string mode = "full";
};

}  // namespace admix::records

// SPDX-License-Identifier: MIT
// Collision statistics of a mixer run (records::CollisionStats) in HDF5, written by the mixer
// command and read by `admix pbm` ([collision_stats] file):
//   /observables/mix/collision_stats      attrs: layout_version, mode ("full" | "carrier-only"),
//                                         n_carriers, duration_s, carrier_carrier_rate_per_s,
//                                         carrier_wall_rate_per_s, agglomerate_carrier_rate_per_s (collisions),
//                                         carrier_carrier_contact_rate_per_s, carrier_wall_contact_rate_per_s,
//                                         agglomerate_carrier_contact_rate_per_s (every contact begin),
//                                         collision_gap_fraction (the rule that tells them apart)
//     speed_bin_edges_m_s                 double [n_bins + 1]  f(V) of the cluster-carrier impacts
//     speed_probability                   double [n_bins]      (unit "1")
//     cluster_size_edges                  int64 [n_sizes + 1]  primaries (unit "1")
//     cluster_carrier_rate_per_s          double [n_sizes]     per carrier per second, per size bin
//     cluster_carrier_contact_rate_per_s  double [n_sizes]     the same for every contact begin
//     pair_classes                        string [n_classes]   order of the per-class histograms
//     by_class/<pair class>/              attrs: n_events (collisions), mean_m_s, n_contact_begins
//       bin_edges_m_s, probability, contact_probability (f(V) of every contact begin)
// The contact-begin entries are absent in results written before collisions were told from
// contact begins; they are read as equal to the collision ones (every begin was counted).
// Every dataset has a `unit` attribute (H5MD units; "1" for pure numbers).
#pragma once

#include "pipeline/io/h5.hpp"
#include "records/collision_stats.hpp"

#include <filesystem>
#include <string>

namespace admix::pipeline::io {

inline constexpr const char* kCollisionStatsGroup = "/observables/mix/collision_stats";
inline constexpr int kCollisionStatsLayoutVersion = 1;

// Writes the statistics under `group` of the writer's file. Throws std::invalid_argument (naming
// the file) when a histogram's sizes disagree, its probabilities do not sum to 1, or a pair
// class cannot be a group name (empty, or with '/').
void write_collision_stats(H5Writer& w, const records::CollisionStats& stats,
                           const std::string& group = kCollisionStatsGroup);

// Reads them back. Throws std::invalid_argument naming the file and listing every problem at
// once: a missing group or dataset, another layout version, histograms whose edges do not
// ascend or whose probabilities do not sum to 1, negative rates.
records::CollisionStats read_collision_stats(const H5Reader& r, const std::string& group = kCollisionStatsGroup);
records::CollisionStats read_collision_stats(const std::filesystem::path& file,
                                             const std::string& group = kCollisionStatsGroup);

}  // namespace admix::pipeline::io

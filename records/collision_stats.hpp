// SPDX-License-Identifier: MIT
// Collision statistics of a mixer, measured by dem_micro and consumed by pbm_macro (DESIGN.md §5, §8).
#pragma once

#include <vector>

namespace admix::records {

struct CollisionStats {
  int n_carriers = 0;
  double duration_s = 0.0;                  // simulated time the statistics cover
  double carrier_carrier_rate_per_s = 0.0;  // collisions per carrier per second
  double carrier_wall_rate_per_s = 0.0;
  double agglomerate_carrier_rate_per_s = 0.0;
  // Impact-velocity distribution f(V): normal relative speeds at first touch, as a histogram.
  std::vector<double> speed_bin_edges_m_s;
  std::vector<double> speed_probability;
};

}  // namespace admix::records

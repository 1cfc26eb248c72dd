// SPDX-License-Identifier: MIT
// What one step of a World carries between its stages and its threads, and nothing else reads:
// the step context the stages share, the displacements the drift measures for the rebuild test,
// the split of the threaded step into particle ranges (ThreadPlan) and what each range collects
// in its pair loop and reduce (ThreadScratch). Plain data, rebuilt or overwritten by the step
// itself; none of it is part of a checkpoint (world_checkpoint.cpp), so it is kept apart from the
// state it is derived from.
#pragma once

#include "dem_micro/engine/world_def.hpp"

#include <cstddef>
#include <cstdint>
#include <exception>
#include <limits>
#include <vector>

namespace admix::dem {

// Everything the stages of one step share (no globals).
struct StepContext {
  double dt = 0.0;
  double time = 0.0;         // time at the end of the step
  std::int64_t step = 0;     // index of the step being taken (0-based)
  bool parallel = false;
  int threads = 1;
  double max_overlap = 0.0;  // over pairs and walls, this step
  double max_displacement2 = 0.0;  // largest squared displacement since the last rebuild (from the drift)
  double displacement_box2 = 0.0;  // squared diagonal of the box spanned by those displacements
  double displacement2_sum = 0.0;  // their sum: non-finite exactly when a position is
};

// Displacements since the last list build, for the rebuild test of stage_detect.
struct Displacements {
  double max2 = 0.0;
  double sum2 = 0.0;
  double lo[3] = {kInf, kInf, kInf};
  double hi[3] = {-kInf, -kInf, -kInf};
  void add(const Vec3& d) {
    const double d2 = d.squaredNorm();
    max2 = d2 > max2 ? d2 : max2;
    sum2 += d2;
    for (int a = 0; a < 3; ++a) {
      lo[a] = d[a] < lo[a] ? d[a] : lo[a];
      hi[a] = d[a] > hi[a] ? d[a] : hi[a];
    }
  }
  void merge(const Displacements& o) {
    max2 = o.max2 > max2 ? o.max2 : max2;
    sum2 += o.sum2;
    for (int a = 0; a < 3; ++a) {
      lo[a] = o.lo[a] < lo[a] ? o.lo[a] : lo[a];
      hi[a] = o.hi[a] > hi[a] ? o.hi[a] : hi[a];
    }
  }
  // Squared diagonal of the box the displacements span (infinite when there are none).
  [[nodiscard]] double box2() const {
    double b = 0.0;
    for (int a = 0; a < 3; ++a) b += (hi[a] - lo[a]) * (hi[a] - lo[a]);
    return b;
  }
  static constexpr double kInf = std::numeric_limits<double>::infinity();
};

// What one range of the threaded step collects (pair events in the pair loop, the rest in the
// reduce), in pair and particle order; aligned so that two ranges' vectors never share a cache line.
struct alignas(64) ThreadScratch {
  struct Walls {
    std::vector<std::vector<ContactEvent>> events;  // per wall
    std::vector<std::vector<int>> powered;          // per wall: particles whose wall power is nonzero
  };
  std::vector<ContactEvent> pair_events;
  Walls walls;       // of the particles that are not late (in the region)
  Walls late_walls;  // of the late ones (after it)
  std::size_t bad_pair = 0;    // the lowest bad pair of the range (the list size: none)
  double max_delta = 0.0;      // the largest overlap of its pairs and wall contacts
  std::exception_ptr error;    // the first error of its particles (walls), at particle error_at
  std::size_t error_at = 0;
};

// The split of the threaded step (world_threads.cpp, World::plan_threads), made again after each
// rebuild: range r holds particles [first[r], first[r+1]) and evaluates the pairs they own. A
// particle with a pair evaluated in another range ("late") is summed from stored wrenches after
// the pair loop; every other particle's sum is added in place by its own range.
struct ThreadPlan {
  static constexpr std::uint8_t kSumOwner = 1, kSumPartner = 2, kStoreWrench = 4;  // mode bits
  std::vector<std::size_t> first;       // ranges + 1 particle bounds
  std::vector<std::uint8_t> late;       // per particle
  std::vector<std::size_t> late_ids;    // the late particles, ascending (so by range)
  std::vector<std::size_t> late_first;  // ranges + 1 bounds into late_ids
  std::vector<std::uint8_t> mode;       // per pair: kSumOwner | kSumPartner | kStoreWrench
  std::size_t n_particles = 0;
  std::size_t n_pairs = 0;
  bool stale = true;
  [[nodiscard]] std::size_t ranges() const { return first.empty() ? 0 : first.size() - 1; }
};

}  // namespace admix::dem

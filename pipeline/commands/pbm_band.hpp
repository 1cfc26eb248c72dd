// SPDX-License-Identifier: MIT
// The population balance's band from the kernels' uncertainty: the mean field solved once per
// parameter draw of the fitted kernel set (fit::draw_kernel_set), and per output time the
// percentile band of M, SAC and the free fraction over the draws that solved.
#pragma once

#include "pbm_macro/pbm.hpp"

#include <cstdint>
#include <map>
#include <functional>
#include <string>
#include <vector>

namespace admix::pipeline {

struct KernelBand {
  int draws = 0;             // asked for
  int solved = 0;            // draws whose mean field solved (the band is over these)
  double confidence = 0.95;  // central probability of the band
  std::uint64_t seed = 0;
  std::vector<double> time;  // reference times, t = 0 first (as the mean field's samples)
  // Per quantity (mixing_index, sac_percent, free_fraction): percentiles (1 -+ confidence)/2 and
  // the median over the draws, per output time.
  std::map<std::string, std::vector<double>> low, median, high;
  int drawn_fits = 0, held_point_masses = 0, drawn_regressions = 0;  // of draw 0 (same for all)
  std::vector<std::string> failures;  // one line per draw that did not solve
  double wall_s = 0.0;
};

// The quantities the band covers, in report order.
const std::vector<std::string>& kernel_band_quantities();

// Percentile of sorted values with linear interpolation between order statistics
// (Hyndman and Fan 1996, definition 7). `sorted` must not be empty.
double percentile(const std::vector<double>& sorted, double p);

// `on_draw` (optional) is called with the number of draws solved so far, for progress.
KernelBand kernel_band(const pbm::Problem& problem, const pbm::SolverOptions& options, int draws, std::uint64_t seed,
                       double confidence, const std::function<void(int)>& on_draw = {});

}  // namespace admix::pipeline

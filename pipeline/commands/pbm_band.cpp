// SPDX-License-Identifier: MIT
// Kernel-uncertainty band of the mean field (pbm_band.hpp).
#include "pipeline/commands/pbm_band.hpp"

#include "kernels_fit/fit.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

namespace admix::pipeline {

const std::vector<std::string>& kernel_band_quantities() {
  static const std::vector<std::string> q{"mixing_index", "sac_percent", "free_fraction"};
  return q;
}

double percentile(const std::vector<double>& sorted, double p) {
  const double h = (static_cast<double>(sorted.size()) - 1.0) * std::clamp(p, 0.0, 1.0);
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

namespace {

double value(const pbm::Sample& s, const std::string& q) {
  if (q == "mixing_index") return s.mixing_index;
  if (q == "sac_percent") return s.sac_percent;
  return s.free_fraction;
}

}  // namespace

KernelBand kernel_band(const pbm::Problem& problem, const pbm::SolverOptions& options, int draws, std::uint64_t seed,
                       double confidence, const std::function<void(int)>& on_draw) {
  const auto t0 = std::chrono::steady_clock::now();
  KernelBand band;
  band.draws = draws;
  band.confidence = confidence;
  band.seed = seed;
  // values[q][t][d]: quantity q at output time t in solved draw d.
  std::map<std::string, std::vector<std::vector<double>>> values;
  for (int d = 0; d < draws; ++d) {
    if (on_draw && d > 0) on_draw(d);
    pbm::Problem p = problem;
    fit::DrawReport rep;
    p.kernels.set = fit::draw_kernel_set(problem.kernels.set, seed, d, &rep);
    if (d == 0) {
      band.drawn_fits = rep.drawn_fits;
      band.held_point_masses = rep.held_point_masses;
      band.drawn_regressions = rep.drawn_regressions;
    }
    pbm::MeanFieldResult r;
    try {
      r = pbm::solve_mean_field(p, options);
    } catch (const std::exception& e) {
      // A draw far in a tail may be a problem the solver cannot integrate (or kernels the model
      // refuses); it is reported and left out, never silently.
      band.failures.push_back("draw " + std::to_string(d) + ": " + e.what());
      continue;
    }
    if (band.time.empty())
      for (const auto& s : r.samples) band.time.push_back(s.time);
    for (const auto& q : kernel_band_quantities()) {
      auto& v = values[q];
      v.resize(r.samples.size());
      for (std::size_t t = 0; t < r.samples.size(); ++t) v[t].push_back(value(r.samples[t], q));
    }
    ++band.solved;
  }
  const double tail = 0.5 * (1.0 - confidence);
  for (const auto& q : kernel_band_quantities()) {
    for (auto& at_t : values[q]) {
      std::sort(at_t.begin(), at_t.end());
      band.low[q].push_back(percentile(at_t, tail));
      band.median[q].push_back(percentile(at_t, 0.5));
      band.high[q].push_back(percentile(at_t, 1.0 - tail));
    }
  }
  band.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return band;
}

}  // namespace admix::pipeline

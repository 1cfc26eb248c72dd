// SPDX-License-Identifier: MIT
// admix::fit, the kernel-fitting stage: from the
// per-impact table to breakage and deposition kernels with uncertainty.
//   1. Impacts are grouped by carrier and impact speed.
//   2. Per group, the capture ratio and the largest free fragment fraction are fitted by maximum
//      likelihood with the Beta, beta-binomial and zero/one-inflated Beta families; the families
//      are compared by AIC and a parametric-bootstrap goodness-of-fit p-value; one family per
//      quantity is chosen for the whole set (lowest total AIC). A quantity with the same end value
//      (0 or 1) in every impact of a group is that point mass, the limit p0 = 1 or p1 = 1 of the
//      zero/one-inflated family, with an exact Clopper-Pearson bound on the chance of any other
//      outcome; such groups take no part in the family choice or the regression.
//   3. Profile-likelihood intervals for the shapes a, b (profile.hpp) and, for a plain Beta, for
//      the mean and variance the PBM consumes; BCa bootstrap intervals for the other families'
//      moments and for the inflation probabilities.
//   4. The sizes of the other free fragments: binned distribution and a discrete power law.
//   5. Across groups: logit(mean) and log(precision) regressed on log Delta (or log V),
//      log(Gamma_fc / Gamma_ff) and the carrier's shape descriptors, with prediction intervals.
// Groups are independent and each draws random numbers from streams keyed by its own identity,
// so adding a carrier (add_carrier) leaves the fits of the others bit for bit unchanged; only the
// regression is recomputed. Same inputs and seed give the same numbers for any thread count.
#pragma once

#include "kernels_fit/likelihoods.hpp"
#include "records/impact_record.hpp"
#include "records/kernel_record.hpp"

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace admix::fit {

// One per-impact table as read from a file (or a shard of a sweep).
struct ImpactTable {
  int version = records::kImpactTableVersion;
  std::string source;  // file name, for messages and provenance
  std::string hash;    // content hash of the source, recorded with the kernels
  std::vector<records::ImpactRecord> impacts;
};

// Bad input; `where` names the group (or the table) it concerns.
class FitError : public std::runtime_error {
 public:
  FitError(const std::string& where, const std::string& message)
      : std::runtime_error(where + ": " + message), where_(where) {}
  const std::string& where() const { return where_; }

 private:
  std::string where_;
};

enum class SpeedVariable {
  Auto,             // log Delta where every group has Delta > 0, else log V
  CollisionNumber,  // log Delta
  Speed             // log V
};

// A group left out of the fit: one carrier (by name; empty: every carrier) at one speed.
struct GroupExclusion {
  std::string carrier;
  double speed_m_s = 0.0;
};

struct FitOptions {
  std::string name = "kernels";
  std::uint64_t seed = 1;
  int bootstrap_replicates = 999;  // BCa replicates per group and quantity
  int gof_replicates = 199;        // parametric-bootstrap GoF replicates per family
  double confidence = 0.95;
  int jackknife_max_blocks = 200;  // grouped jackknife above this sample size (BCa acceleration)
  int min_impacts = 5;
  std::vector<BoundedFamily> families{BoundedFamily::Beta, BoundedFamily::BetaBinomial,
                                      BoundedFamily::ZeroOneInflatedBeta};
  SpeedVariable speed_variable = SpeedVariable::Auto;
  int fragment_exact_bins = 8;       // fragment-size bins 1..8 primaries, then geometric
  double fragment_bin_ratio = 1.5;
  int threads = 0;                   // OpenMP threads; 0 = default. Results do not depend on it.
  // Left out before fitting; each must match a group of the tables (FitError "exclude_speeds"
  // or "exclude_groups.<i>" otherwise).
  std::vector<double> exclude_speeds;
  std::vector<GroupExclusion> exclude_groups;
  // Progress: called with (steps done, steps in all), a step being one group's family comparison
  // or its final fit (two per group). Optional.
  std::function<void(int, int)> on_step;
};

// Fits a kernel set to one or several tables. Throws FitError on bad input.
records::KernelSet fit_kernels(const std::vector<ImpactTable>& tables, const FitOptions& options);

// Adds the groups of new tables (a new carrier) to an existing set: the new groups are fitted in
// the set's families with the set's seed and bootstrap sizes, existing groups are kept as they
// are, the regressions are recomputed. A group already present is an error.
records::KernelSet add_carrier(const records::KernelSet& existing, const std::vector<ImpactTable>& tables,
                               const FitOptions& options);

// One bounded quantity of one group, fitted in a given family with BCa intervals and GoF
// (the building block of fit_kernels; `stream` keys its random numbers).
records::BoundedFit fit_bounded(const Sample& s, BoundedFamily family, const FitOptions& options,
                                std::uint64_t stream);

// Regressions of the chosen fits across the groups of a set (recomputed by add_carrier).
void fit_regressions(records::KernelSet& set, SpeedVariable speed_variable);

// Conditions at which to evaluate a regression.
struct Conditions {
  double speed_m_s = 0.0;
  double collision_number = 0.0;
  double gamma_ratio = 1.0;
  std::vector<double> descriptors;
  std::vector<std::string> descriptor_names;
};

struct KernelPrediction {
  double mean = 0.0;           // of the Beta part, a / (a + b)
  records::Interval mean_interval;       // prediction interval for a new condition
  double precision = 0.0;      // a + b
  records::Interval precision_interval;
  double alpha = 0.0;
  double beta = 0.0;
  bool extrapolated = false;   // a predictor lies outside the fitted range
};

KernelPrediction predict(const records::ParameterRegression& model, const Conditions& c,
                         double confidence = 0.95);

// What draw_kernel_set changed.
struct DrawReport {
  int drawn_fits = 0;          // bounded fits whose parameters were drawn
  int held_point_masses = 0;   // point-mass fits, held as fitted
  int drawn_regressions = 0;   // regressions whose coefficients were drawn
};

// Draw `draw` (0, 1, ...) of the set's parameters within their fitted uncertainty, for
// uncertainty bands downstream (parameter_draws.cpp says how each part is drawn). The same seed
// and draw give the same set.
records::KernelSet draw_kernel_set(const records::KernelSet& set, std::uint64_t seed, int draw,
                                   DrawReport* report = nullptr);

// Name of a group in messages: carrier 'name' (id k), V = ... m/s.
std::string group_label(int carrier_id, const std::string& carrier_name, double speed_m_s);

}  // namespace admix::fit

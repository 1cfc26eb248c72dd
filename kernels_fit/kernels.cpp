// SPDX-License-Identifier: MIT
// The kernel-fitting stage end to end (see fit.hpp): validation of the impact tables, grouping by
// carrier and speed, family comparison, BCa bootstrap of the chosen family, fragment sizes,
// regression across conditions, and the refit that adds a carrier.
#include "kernels_fit/fit.hpp"

#include "kernels_fit/bootstrap.hpp"
#include "kernels_fit/fragments.hpp"
#include "kernels_fit/profile.hpp"
#include "kernels_fit/random.hpp"
#include "kernels_fit/selection.hpp"

#include <boost/math/distributions/binomial.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <tuple>

namespace admix::fit {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string format_number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// Speeds from a config (with units) against speeds stored in a table: equal to 1e-9 relative.
bool same_speed(double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(std::abs(a), std::abs(b)); }

std::uint64_t bits_of(double v) {
  std::uint64_t b = 0;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

// Random streams of a group depend on its identity only, never on its position in the set.
std::uint64_t group_tag(int carrier_id, const std::string& name, double speed) {
  return mix64(fnv1a(name) ^ mix64(static_cast<std::uint64_t>(carrier_id)) ^ mix64(bits_of(speed) + 1));
}

enum Purpose : std::uint64_t { kCaptureBoot = 0x11, kCaptureGof = 0x12, kLargestBoot = 0x21, kLargestGof = 0x22, kFragments = 0x31 };

std::uint64_t stream_of(std::uint64_t tag, Purpose p) { return mix64(tag ^ (static_cast<std::uint64_t>(p) << 56)); }

using GroupKey = std::tuple<int, std::string, double>;

struct GroupData {
  GroupKey key;
  std::string label;
  std::vector<const records::ImpactRecord*> impacts;
  std::set<std::string> sources;
  int n_primaries = 0;
  Sample capture;
  Sample largest;
  bool capture_point = false;  // every impact gave the same end value (0 or 1)
  bool largest_point = false;
};

void check_tables(const std::vector<ImpactTable>& tables) {
  std::size_t total = 0;
  std::string names;
  for (const auto& t : tables) {
    if (t.version != records::kImpactTableVersion) {
      throw FitError(t.source.empty() ? "impact table" : t.source,
                     "impact table layout version " + std::to_string(t.version) + "; this build reads version " +
                         std::to_string(records::kImpactTableVersion) + " only (re-run the impact sweep or convert the file)");
    }
    total += t.impacts.size();
    names += (names.empty() ? "" : ", ") + (t.source.empty() ? std::string("impact table") : t.source);
  }
  if (total == 0) throw FitError(names.empty() ? "impact table" : names, "the impact table is empty: no impacts to fit");
}

// Checks one group and builds its two samples; every message names the group. The impact's
// bookkeeping must close: captured + free fragments = N_0, the largest free fragment first.
void prepare_group(GroupData& g, const FitOptions& options) {
  const auto n = static_cast<int>(g.impacts.size());
  if (n < options.min_impacts) {
    throw FitError(g.label, "has " + std::to_string(n) + " impacts; at least " + std::to_string(options.min_impacts) +
                                " are needed to fit a distribution (leave it out with exclude_speeds or exclude_groups)");
  }
  const records::ImpactRecord& first = *g.impacts.front();
  g.n_primaries = first.n_primaries;
  g.capture.x.reserve(g.impacts.size());
  std::set<std::uint64_t> seeds;
  bool counts = g.n_primaries > 0;
  for (std::size_t i = 0; i < g.impacts.size(); ++i) {
    const records::ImpactRecord& r = *g.impacts[i];
    const std::string which = "impact " + std::to_string(i) + " (seed " + std::to_string(r.seed) + ")";
    if (!seeds.insert(r.seed).second) {
      throw FitError(g.label, which + " appears twice (a shard merged twice?)");
    }
    if (r.n_primaries != g.n_primaries) {
      throw FitError(g.label, which + " has N_0 = " + std::to_string(r.n_primaries) + ", the group's first impact " +
                                  std::to_string(g.n_primaries) + "; one group needs one agglomerate size");
    }
    if (r.descriptor_names != first.descriptor_names || r.carrier_descriptors != first.carrier_descriptors) {
      throw FitError(g.label, which + " has other shape descriptors than the group's first impact");
    }
    for (const auto& [name, v] : {std::pair<const char*, double>{"capture ratio", r.capture_ratio},
                                  std::pair<const char*, double>{"largest free fragment fraction", r.largest_free_fragment_fraction}}) {
      if (!std::isfinite(v) || v < 0.0 || v > 1.0) {
        throw FitError(g.label, which + ": " + name + " = " + format_number(v) + " is not a number in [0, 1]");
      }
    }
    g.capture.x.push_back(r.capture_ratio);
    g.largest.x.push_back(r.largest_free_fragment_fraction);
    if (counts) {
      const double expected = r.capture_ratio * g.n_primaries;
      if (std::abs(expected - r.n_captured) > 0.5 || r.n_captured < 0 || r.n_captured > g.n_primaries) {
        throw FitError(g.label, which + ": n_captured = " + std::to_string(r.n_captured) + " disagrees with capture ratio x N_0 = " +
                                    format_number(expected));
      }
      long free_mass = 0;
      for (int s : r.free_fragment_sizes) {
        if (s < 1 || s > g.n_primaries) {
          throw FitError(g.label, which + ": free fragment of " + std::to_string(s) + " primaries outside 1..N_0 = " +
                                      std::to_string(g.n_primaries));
        }
        free_mass += s;
      }
      if (r.n_captured + free_mass != g.n_primaries) {
        throw FitError(g.label, which + ": " + std::to_string(r.n_captured) + " captured + " + std::to_string(free_mass) +
                                    " in free fragments = " + std::to_string(r.n_captured + free_mass) + ", not N_0 = " +
                                    std::to_string(g.n_primaries));
      }
      const int largest = r.free_fragment_sizes.empty() ? 0 : r.free_fragment_sizes.front();
      if (!std::is_sorted(r.free_fragment_sizes.begin(), r.free_fragment_sizes.end(), std::greater<>()) ||
          std::abs(r.largest_free_fragment_fraction * g.n_primaries - largest) > 0.5) {
        throw FitError(g.label, which + ": largest free fragment fraction " + format_number(r.largest_free_fragment_fraction) +
                                    " x N_0 is not the first (largest) of the free fragment sizes (" +
                                    std::to_string(largest) + ")");
      }
      g.capture.k.push_back(r.n_captured);
      g.largest.k.push_back(largest);
    }
  }
  if (counts) {
    g.capture.n_trials = g.n_primaries;
    g.largest.n_trials = g.n_primaries;
  }
  // Every impact at one end (full capture at low speed, nothing free): the point mass, fitted
  // as such. A constant inside (0, 1) is no limit of the families and stays an error.
  for (const auto& [name, s, point] :
       {std::tuple<const char*, const Sample*, bool*>{"capture ratio", &g.capture, &g.capture_point},
        std::tuple<const char*, const Sample*, bool*>{"largest free fragment fraction", &g.largest, &g.largest_point}}) {
    const auto [lo, hi] = std::minmax_element(s->x.begin(), s->x.end());
    if (*lo != *hi) continue;
    if (*lo == 0.0 || *lo == 1.0) {
      *point = true;
      continue;
    }
    throw FitError(g.label, std::string(name) + " is " + format_number(*lo) + " in all " + std::to_string(n) +
                                " impacts; a point mass inside (0, 1) is no limit of the bounded families (leave the "
                                "group out with exclude_speeds or exclude_groups)");
  }
}

std::vector<GroupData> collect_groups(const std::vector<ImpactTable>& tables, const FitOptions& options) {
  check_tables(tables);
  std::map<GroupKey, GroupData> by_key;
  for (const auto& t : tables) {
    for (const auto& r : t.impacts) {
      if (!std::isfinite(r.speed_m_s) || r.speed_m_s <= 0.0) {
        throw FitError(group_label(r.carrier_id, r.carrier_name, r.speed_m_s),
                       "impact (seed " + std::to_string(r.seed) + ") has no positive impact speed");
      }
      GroupKey key{r.carrier_id, r.carrier_name, r.speed_m_s};
      GroupData& g = by_key[key];
      g.key = key;
      g.label = group_label(r.carrier_id, r.carrier_name, r.speed_m_s);
      g.impacts.push_back(&r);
      g.sources.insert(t.source);
    }
  }
  // Left-out speeds and groups; each exclusion must match something, so that a typo is no silent
  // no-op.
  std::vector<char> speed_used(options.exclude_speeds.size(), 0), group_used(options.exclude_groups.size(), 0);
  for (auto it = by_key.begin(); it != by_key.end();) {
    const auto& [id, name, speed] = it->first;
    bool drop = false;
    for (std::size_t i = 0; i < options.exclude_speeds.size(); ++i)
      if (same_speed(speed, options.exclude_speeds[i])) {
        speed_used[i] = 1;
        drop = true;
      }
    for (std::size_t i = 0; i < options.exclude_groups.size(); ++i) {
      const GroupExclusion& x = options.exclude_groups[i];
      if ((x.carrier.empty() || x.carrier == name) && same_speed(speed, x.speed_m_s)) {
        group_used[i] = 1;
        drop = true;
      }
    }
    it = drop ? by_key.erase(it) : std::next(it);
  }
  for (std::size_t i = 0; i < speed_used.size(); ++i)
    if (!speed_used[i])
      throw FitError("exclude_speeds", "V = " + format_number(options.exclude_speeds[i]) + " m/s matches no impact speed of the tables");
  for (std::size_t i = 0; i < group_used.size(); ++i)
    if (!group_used[i])
      throw FitError("exclude_groups." + std::to_string(i), "carrier '" + options.exclude_groups[i].carrier + "' at V = " +
                                                              format_number(options.exclude_groups[i].speed_m_s) +
                                                              " m/s matches no group of the tables");
  if (by_key.empty()) throw FitError("exclude_speeds", "every group is left out; nothing to fit");
  std::vector<GroupData> groups;
  for (auto& [key, g] : by_key) {
    prepare_group(g, options);
    groups.push_back(std::move(g));
  }
  return groups;
}

std::string data_hash(const GroupData& g) {
  std::uint64_t h = 0xCBF29CE484222325ull;
  auto add = [&h](const void* p, std::size_t n) { h = fnv1a(std::string_view(static_cast<const char*>(p), n), h); };
  for (const records::ImpactRecord* r : g.impacts) {
    add(&r->seed, sizeof r->seed);
    add(&r->capture_ratio, sizeof r->capture_ratio);
    add(&r->largest_fragment_fraction, sizeof r->largest_fragment_fraction);
    add(&r->n_captured, sizeof r->n_captured);
    add(&r->largest_free_fragment_fraction, sizeof r->largest_free_fragment_fraction);
    add(r->fragment_sizes.data(), r->fragment_sizes.size() * sizeof(int));
    add(r->free_fragment_sizes.data(), r->free_fragment_sizes.size() * sizeof(int));
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

GofOptions gof_options(const FitOptions& o, std::uint64_t stream) {
  GofOptions g;
  g.replicates = o.gof_replicates;
  g.seed = o.seed;
  g.stream = stream;
  g.threads = o.threads;
  return g;
}

// The chosen family's fit with its BCa intervals, plus the comparison's diagnostics.
records::BoundedFit finish_fit(const Sample& s, const FamilyComparison& comparison, BoundedFamily family,
                               const FitOptions& options, std::uint64_t stream) {
  const FamilyFit& ff = comparison.fits[static_cast<std::size_t>(family)];
  if (!ff.admissible) throw std::runtime_error(std::string(family_name(family)) + " does not fit: " + ff.reason);
  records::BoundedFit out;
  out.family = family;
  out.alpha = ff.params.a;
  out.beta = ff.params.b;
  out.p0 = ff.params.p0;
  out.p1 = ff.params.p1;
  out.n_trials = family == BoundedFamily::BetaBinomial ? s.n_trials : 0;
  out.mean = family_mean(ff.params);
  out.variance = family_variance(ff.params);
  out.confidence = options.confidence;
  out.covariance.assign(ff.covariance.data(), ff.covariance.data() + ff.covariance.size());  // symmetric
  out.log_likelihood = ff.log_likelihood;
  out.aic = ff.aic;
  out.n_samples = static_cast<int>(s.x.size());
  out.converged = ff.converged;
  out.at_bound = ff.at_bound;
  const EndpointCounts ends = endpoint_counts(s, std::vector<double>(s.x.size(), 1.0));
  out.n_zeros = static_cast<int>(ends.zeros);
  out.n_ones = static_cast<int>(ends.ones);
  for (int f = 0; f < kFamilyCount; ++f) {
    out.candidate_aic.push_back(comparison.fits[static_cast<std::size_t>(f)].aic);
    const GofResult& g = comparison.gof[static_cast<std::size_t>(f)];
    out.candidate_gof_p.push_back(g.replicates_used > 0 ? g.p_value : std::numeric_limits<double>::quiet_NaN());
  }
  const GofResult& gof = comparison.gof[static_cast<std::size_t>(family)];
  out.gof_p = gof.replicates_used > 0 ? gof.p_value : std::numeric_limits<double>::quiet_NaN();
  out.gof_statistic = gof.statistic;
  out.gof_replicates = gof.replicates_used;

  // Statistics: a, b, mean, variance, logit(mu), log(a + b), p0, p1.
  Sample prepared = s;
  prepare_logs(prepared);
  const Statistic stat = [&prepared, family](const std::vector<double>& w, Eigen::VectorXd& v) {
    const FamilyFit f = fit_family(family, prepared, w, false);
    // An underdispersed sample (less spread than binomial) has its beta-binomial optimum at
    // infinite precision; the fit then stops on the shape bound, which is the binomial limit
    // to the bound's accuracy, and counts as an estimate.
    if (!f.admissible || !(f.converged || f.at_bound)) return false;
    const double mu = f.params.a / (f.params.a + f.params.b);
    v << f.params.a, f.params.b, family_mean(f.params), family_variance(f.params), std::log(mu / (1.0 - mu)),
        std::log(f.params.a + f.params.b), f.params.p0, f.params.p1;
    return true;
  };
  BootstrapOptions b;
  b.replicates = options.bootstrap_replicates;
  b.confidence = options.confidence;
  b.jackknife_max_blocks = options.jackknife_max_blocks;
  b.seed = options.seed;
  b.stream = stream;
  b.threads = options.threads;
  const BootstrapResult r = bca_bootstrap(static_cast<int>(s.x.size()), 8, stat, b);
  out.alpha_ci = r.intervals[0];
  out.beta_ci = r.intervals[1];
  out.mean_ci = r.intervals[2];
  out.variance_ci = r.intervals[3];
  // Shapes: profile-likelihood intervals (profile.hpp explains why not BCa); BCa stays where the
  // profile cannot be solved, and the record says which one each shape got.
  const int shape_index = family == BoundedFamily::ZeroOneInflatedBeta ? 2 : 0;
  const int np = static_cast<int>(ff.covariance.rows());
  for (int which = 0; which < 2; ++which) {
    const int i = shape_index + which;
    const double value = which == 0 ? ff.params.a : ff.params.b;
    const double se_log = i < np && ff.covariance(i, i) > 0.0 ? std::sqrt(ff.covariance(i, i)) / value : 0.5;
    const ProfileInterval pi = profile_shape_interval(ff.params, s, which, options.confidence, se_log);
    if (!pi.ok) continue;
    (which == 0 ? out.alpha_ci : out.beta_ci) = pi.interval;
    (which == 0 ? out.alpha_ci_method : out.beta_ci_method) = records::IntervalMethod::ProfileLikelihood;
  }
  // Mean and variance of a plain Beta: the same inversion in (mean, precision); BCa covered
  // the variance only 90-92 % at n = 30 there. Other families keep BCa (their moments mix
  // in the inflation probabilities or the binomial stage).
  for (int which = 0; which < 2; ++which) {
    const ProfileInterval pi = profile_moment_interval(ff.params, s, which, options.confidence);
    if (!pi.ok) continue;
    (which == 0 ? out.mean_ci : out.variance_ci) = pi.interval;
    (which == 0 ? out.mean_ci_method : out.variance_ci_method) = records::IntervalMethod::ProfileLikelihood;
  }
  out.p0_ci = r.intervals[6];
  out.p1_ci = r.intervals[7];
  out.logit_mean = r.estimate[4];
  out.logit_mean_se = r.standard_error[4];
  out.log_precision = r.estimate[5];
  out.log_precision_se = r.standard_error[5];
  out.bootstrap_replicates = options.bootstrap_replicates;
  out.bootstrap_failures = r.failures;
  return out;
}

// The point mass of a quantity that took the end value v (0 or 1) in all n impacts: p0 = 1 or
// p1 = 1 of the zero/one-inflated family. No impact showed another outcome, so its probability q
// is bounded by the exact one-sided Clopper-Pearson limit for 0 events in n trials,
// q <= 1 - (1 - confidence)^(1/n) (Clopper and Pearson 1934; 0.095 for n = 30 at 95 %, close
// to the rule of three 3/n). The mean then lies within q of v, and the variance of a fraction
// that leaves v with probability at most q <= 1/2 is at most q (1 - q).
records::BoundedFit point_mass_fit(const Sample& s, const FitOptions& options) {
  using boost::math::binomial_distribution;
  const auto n = static_cast<int>(s.x.size());
  const double v = s.x.front();
  const double q = binomial_distribution<double>::find_upper_bound_on_p(n, 0.0, 1.0 - options.confidence);
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  records::BoundedFit out;
  out.family = BoundedFamily::ZeroOneInflatedBeta;
  out.point_mass = true;
  out.other_outcome_bound = q;
  out.alpha = out.beta = 1.0;  // the Beta part carries no weight
  out.alpha_ci = out.beta_ci = {nan, nan};
  out.p0 = v == 0.0 ? 1.0 : 0.0;
  out.p1 = v == 1.0 ? 1.0 : 0.0;
  out.p0_ci = v == 0.0 ? records::Interval{1.0 - q, 1.0} : records::Interval{0.0, q};
  out.p1_ci = v == 1.0 ? records::Interval{1.0 - q, 1.0} : records::Interval{0.0, q};
  out.n_trials = s.n_trials;
  out.mean = v;
  out.variance = 0.0;
  out.mean_ci = v == 1.0 ? records::Interval{1.0 - q, 1.0} : records::Interval{0.0, q};
  out.variance_ci = {0.0, q * (1.0 - q)};
  out.mean_ci_method = out.variance_ci_method = records::IntervalMethod::ClopperPearson;
  out.confidence = options.confidence;
  out.log_likelihood = 0.0;  // the point mass gives every observation probability 1
  out.aic = 0.0;             // and has no free parameter
  out.gof_p = 1.0;
  out.gof_statistic = 0.0;
  out.n_samples = n;
  out.n_zeros = v == 0.0 ? n : 0;
  out.n_ones = v == 1.0 ? n : 0;
  out.candidate_aic.assign(kFamilyCount, nan);
  out.candidate_gof_p.assign(kFamilyCount, nan);
  out.logit_mean = v == 1.0 ? kInf : -kInf;
  out.logit_mean_se = nan;
  out.log_precision = kInf;
  out.log_precision_se = nan;
  return out;
}

records::KernelGroup fit_group(const GroupData& g, BoundedFamily capture_family, BoundedFamily largest_family,
                               const FamilyComparison& cap, const FamilyComparison& lar, const FitOptions& options) {
  const auto& [carrier_id, name, speed] = g.key;
  const std::uint64_t tag = group_tag(carrier_id, name, speed);
  records::KernelGroup out;
  out.carrier_id = carrier_id;
  out.carrier_name = name;
  out.speed_m_s = speed;
  double delta = 0.0;
  double gamma = 0.0;
  for (const auto* r : g.impacts) {
    delta += r->collision_number;
    gamma += r->gamma_ratio;
  }
  out.collision_number = delta / static_cast<double>(g.impacts.size());
  out.gamma_ratio = gamma / static_cast<double>(g.impacts.size());
  out.carrier_descriptors = g.impacts.front()->carrier_descriptors;
  out.descriptor_names = g.impacts.front()->descriptor_names;
  out.n_primaries = g.n_primaries;
  out.n_impacts = static_cast<int>(g.impacts.size());
  out.data_hash = data_hash(g);
  for (const auto& s : g.sources) out.source += (out.source.empty() ? "" : ", ") + s;
  try {
    out.capture = g.capture_point ? point_mass_fit(g.capture, options)
                                  : finish_fit(g.capture, cap, capture_family, options, stream_of(tag, kCaptureBoot));
  } catch (const std::runtime_error& e) {
    throw FitError(g.label, std::string("capture ratio: ") + e.what());
  }
  try {
    out.largest_fragment = g.largest_point ? point_mass_fit(g.largest, options)
                                           : finish_fit(g.largest, lar, largest_family, options, stream_of(tag, kLargestBoot));
  } catch (const std::runtime_error& e) {
    throw FitError(g.label, std::string("largest free fragment fraction: ") + e.what());
  }
  if (g.n_primaries > 0) {
    FragmentOptions fo;
    fo.exact_bins = options.fragment_exact_bins;
    fo.bin_ratio = options.fragment_bin_ratio;
    fo.bootstrap_replicates = options.bootstrap_replicates;
    fo.confidence = options.confidence;
    fo.jackknife_max_blocks = options.jackknife_max_blocks;
    fo.seed = options.seed;
    fo.stream = stream_of(tag, kFragments);
    fo.threads = options.threads;
    out.fragments = fit_fragment_sizes(g.impacts, g.n_primaries, fo);
  }
  return out;
}

struct Compared {
  FamilyComparison capture;
  FamilyComparison largest;
};

Compared compare_group(const GroupData& g, const FitOptions& options) {
  const auto& [carrier_id, name, speed] = g.key;
  const std::uint64_t tag = group_tag(carrier_id, name, speed);
  // A point mass is no sample to compare families on (fit_group gives it its own fit).
  Compared c;
  if (!g.capture_point)
    c.capture = compare_families(g.capture, options.families, gof_options(options, stream_of(tag, kCaptureGof)));
  if (!g.largest_point)
    c.largest = compare_families(g.largest, options.families, gof_options(options, stream_of(tag, kLargestGof)));
  return c;
}

// The family with the lowest total AIC over the groups among those admissible in every group.
BoundedFamily choose_family(const std::vector<GroupData>& groups, const std::vector<const FamilyComparison*>& comps,
                            const std::vector<BoundedFamily>& candidates, const char* quantity) {
  // Only point masses: they are the limit of the zero/one-inflated family.
  if (std::none_of(comps.begin(), comps.end(), [](const FamilyComparison* c) { return c != nullptr; }))
    return BoundedFamily::ZeroOneInflatedBeta;
  double best = kInf;
  BoundedFamily chosen = BoundedFamily::Beta;
  std::string why;
  for (BoundedFamily f : candidates) {
    double total = 0.0;
    for (std::size_t i = 0; i < comps.size(); ++i) {
      if (comps[i] == nullptr) continue;  // a point-mass group
      const FamilyFit& fit = comps[i]->fits[static_cast<std::size_t>(f)];
      if (!fit.admissible) {
        why += std::string(family_name(f)) + " fails in " + groups[i].label + " (" + fit.reason + "); ";
        total = kInf;
        break;
      }
      total += fit.aic;
    }
    if (total < best) {
      best = total;
      chosen = f;
    }
  }
  if (!std::isfinite(best)) throw FitError(groups.front().label, std::string("no candidate family describes the ") + quantity + " of every group: " + why);
  return chosen;
}

}  // namespace

std::string group_label(int carrier_id, const std::string& carrier_name, double speed_m_s) {
  return "group carrier '" + carrier_name + "' (id " + std::to_string(carrier_id) + "), V = " + format_number(speed_m_s) + " m/s";
}

records::BoundedFit fit_bounded(const Sample& s, BoundedFamily family, const FitOptions& options, std::uint64_t stream) {
  std::vector<BoundedFamily> candidates = options.families;
  if (std::find(candidates.begin(), candidates.end(), family) == candidates.end()) candidates.push_back(family);
  const FamilyComparison c = compare_families(s, candidates, gof_options(options, mix64(stream ^ 0x6F6Full)));
  return finish_fit(s, c, family, options, stream);
}

records::KernelSet fit_kernels(const std::vector<ImpactTable>& tables, const FitOptions& options) {
  const std::vector<GroupData> groups = collect_groups(tables, options);
  std::vector<Compared> compared;
  compared.reserve(groups.size());
  const int steps = 2 * static_cast<int>(groups.size());
  int done = 0;
  auto step = [&] {
    if (options.on_step) options.on_step(++done, steps);
  };
  for (const auto& g : groups) {
    compared.push_back(compare_group(g, options));
    step();
  }
  std::vector<const FamilyComparison*> cap, lar;
  for (std::size_t i = 0; i < compared.size(); ++i) {
    cap.push_back(groups[i].capture_point ? nullptr : &compared[i].capture);
    lar.push_back(groups[i].largest_point ? nullptr : &compared[i].largest);
  }
  records::KernelSet set;
  set.name = options.name;
  set.seed = options.seed;
  set.confidence = options.confidence;
  set.bootstrap_replicates = options.bootstrap_replicates;
  set.gof_replicates = options.gof_replicates;
  set.family = choose_family(groups, cap, options.families, "capture ratio");
  set.largest_fragment_family = choose_family(groups, lar, options.families, "largest free fragment fraction");
  for (std::size_t i = 0; i < groups.size(); ++i) {
    set.groups.push_back(fit_group(groups[i], set.family, set.largest_fragment_family, compared[i].capture,
                                   compared[i].largest, options));
    step();
  }
  for (const auto& t : tables) {
    set.source_files.push_back(t.source);
    set.source_hashes.push_back(t.hash);
  }
  fit_regressions(set, options.speed_variable);
  return set;
}

records::KernelSet add_carrier(const records::KernelSet& existing, const std::vector<ImpactTable>& tables,
                               const FitOptions& options) {
  // The new groups use the set's own seed, level and bootstrap sizes, so that they are what a
  // full refit of all the tables would have given them.
  FitOptions o = options;
  o.seed = existing.seed;
  o.confidence = existing.confidence;
  o.bootstrap_replicates = existing.bootstrap_replicates;
  o.gof_replicates = existing.gof_replicates;
  const std::vector<GroupData> groups = collect_groups(tables, o);
  records::KernelSet set = existing;
  int done = 0;
  for (const auto& g : groups) {
    const auto& [carrier_id, name, speed] = g.key;
    for (const auto& old : existing.groups) {
      if (old.carrier_id == carrier_id && old.carrier_name == name && old.speed_m_s == speed) {
        throw FitError(g.label, "is already in kernel set '" + existing.name + "' (from " + old.source +
                                    "); refit from all tables to replace it");
      }
    }
    const Compared c = compare_group(g, o);
    if (o.on_step) o.on_step(++done, 2 * static_cast<int>(groups.size()));
    set.groups.push_back(fit_group(g, existing.family, existing.largest_fragment_family, c.capture, c.largest, o));
    if (o.on_step) o.on_step(++done, 2 * static_cast<int>(groups.size()));
  }
  std::stable_sort(set.groups.begin(), set.groups.end(), [](const records::KernelGroup& a, const records::KernelGroup& b) {
    return std::tie(a.carrier_id, a.carrier_name, a.speed_m_s) < std::tie(b.carrier_id, b.carrier_name, b.speed_m_s);
  });
  for (const auto& t : tables) {
    set.source_files.push_back(t.source);
    set.source_hashes.push_back(t.hash);
  }
  SpeedVariable sv = options.speed_variable;
  const auto& names = existing.capture_model.predictor_names;
  if (sv == SpeedVariable::Auto && std::find(names.begin(), names.end(), "log_speed") != names.end()) sv = SpeedVariable::Speed;
  fit_regressions(set, sv);
  return set;
}

}  // namespace admix::fit

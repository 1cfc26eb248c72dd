// SPDX-License-Identifier: MIT
// `admix pbm CONFIG [--kmc N]`: the population-balance stage (pbm_macro).
// Reads the population, rates, kernels (parametric groups mapped onto records::KernelSet),
// impact-speed distribution, grids and solver options; integrates the mean-field model with
// CVODE; optionally runs N kinetic Monte Carlo replicates; writes /pbm/<case> (pbm_output.hpp)
// with provenance, and prints final_mixing_index, final_sac, final_free_fraction, sigma2_final,
// mass_drift, rhs_evaluations and wall_s with --json. Kernels come from [[kernels.groups]] or from
// a kernels_fit result (kernels.file). An optional [check] table compares final
// values with expected ones (the verification configs in configs/verify/pbm_*.toml); a failed
// check exits with code 1. Rates are frequencies (Hz) and times seconds; the model runs in
// reference times tau = f_ref t.
#include "pipeline/commands/registry.hpp"
#include "pipeline/commands/progress.hpp"
#include "pipeline/commands/validation.hpp"

#include "pipeline/commands/pbm_band.hpp"

#include "pbm_macro/pbm.hpp"
#include "pipeline/io/collision_stats_io.hpp"
#include "pipeline/io/h5.hpp"
#include "pipeline/io/kernel_io.hpp"
#include "pipeline/io/pbm_band_io.hpp"
#include "pipeline/io/pbm_output.hpp"
#include "pipeline/io/provenance.hpp"

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <chrono>
#include <cstdio>
#include <cmath>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace admix::pipeline {
namespace {

using config::Key;
using config::Schema;
using config::Type;


const std::vector<std::string> kFamilies = {"beta", "beta_binomial", "zero_one_inflated_beta"};
const std::vector<std::string> kChecks = {"cluster_m0", "cluster_m2", "mean_load", "second_moment",
                                          "variance_attached", "sigma2", "mixing_index", "sac_percent",
                                          "free_fraction"};

Key real(std::string path, std::string unit, double def, std::optional<double> min, std::string doc) {
  return Key{.path = std::move(path), .type = Type::Real, .unit = std::move(unit), .default_value = def, .min = min,
             .doc = std::move(doc)};
}
Key integer(std::string path, std::int64_t def, std::optional<double> min, std::string doc) {
  return Key{.path = std::move(path), .type = Type::Integer, .default_value = def, .min = min, .doc = std::move(doc)};
}

Schema pbm_schema() {
  Schema s("pbm");
  s.add(Key{.path = "output.file", .type = Type::String, .default_value = std::string("pbm.h5"), .doc = "result file (HDF5)"});
  s.add(Key{.path = "output.case", .type = Type::String, .default_value = std::string("case"),
            .doc = "results go to /pbm/<case>"});
  s.add(Key{.path = "output.times", .type = Type::RealList, .unit = "s", .min = 0.0, .min_exclusive = true,
            .doc = "output times (ascending, > 0)", .min_items = 1, .increasing = true});
  s.add(real("reference_frequency", "Hz", 1.0, 0.0, "reference collision frequency f_ref: model time tau = f_ref t"));
  // Population.
  s.add(real("population.n_carriers", "", 1e9, 2.0, "number of carriers N_c (M, finite-N_c corrections, KMC size)"));
  s.add(Key{.path = "population.finite_size_correction", .type = Type::Boolean, .default_value = true,
            .doc = "carrier-carrier partners exclude themselves (N_c/(N_c - 1) corrections)"});
  s.add(real("population.drug_radius", "m", 2.5e-6, 0.0, "drug primary radius R_f (SAC)"));
  s.add(integer("population.carriers.*.id", 0, 0.0, "carrier id matched with kernels.groups.[].carrier_id"));
  s.add(Key{.path = "population.carriers.*.kernel_carrier", .type = Type::String, .optional = true,
            .doc = "name of the fitted carrier whose kernels this type uses (absent: the kernel groups with this id)"});
  s.add(real("population.carriers.*.fraction", "", 1.0, 0.0, "number fraction of this carrier type"));
  s.add(real("population.carriers.*.radius", "m", 50e-6, 0.0, "carrier radius R_c (SAC, first-layer capacity)"));
  s.add(Key{.path = "population.carriers.*.initial_loads", .type = Type::RealList,
            .default_value = std::vector<double>{0.0}, .min = 0.0, .doc = "initial drug loads (particles per carrier)"});
  s.add(Key{.path = "population.carriers.*.initial_probability", .type = Type::RealList,
            .default_value = std::vector<double>{1.0}, .min = 0.0, .doc = "probabilities of the initial loads"});
  s.add(real("population.carriers.*.first_layer_capacity", "", 0.0, std::nullopt,
             "first-layer capacity; 0: random sequential adsorption limit 0.547*4 R_c^2/R_f^2; < 0: unlimited"));
  s.add(Key{.path = "population.clusters.sizes", .type = Type::IntegerList, .default_value = std::vector<std::int64_t>{},
            .min = 1.0, .doc = "free cluster (agglomerate) sizes at t = 0, in primaries"});
  s.add(Key{.path = "population.clusters.per_carrier", .type = Type::RealList, .default_value = std::vector<double>{},
            .min = 0.0, .doc = "their number per carrier"});
  // Rates.
  s.add(real("rates.impact", "Hz", 0.0, 0.0, "agglomerate-carrier impacts per cluster (beta_ac N_c)"));
  s.add(integer("rates.impact_min_size", 2, 1.0, "clusters from this size on impact carriers"));
  s.add(real("rates.selection_offset", "", 0.0, std::nullopt, "s(x) = ((x - offset)/scale)^exponent"));
  s.add(real("rates.selection_scale", "", 1.0, std::nullopt, "s(x) = ((x - offset)/scale)^exponent"));
  s.add(real("rates.selection_exponent", "", 0.0, std::nullopt, "s(x) = ((x - offset)/scale)^exponent"));
  s.add(real("rates.deposition", "Hz", 0.0, 0.0, "deposition (full capture) of small free clusters"));
  s.add(integer("rates.deposition_max_size", 1, 1.0, "clusters up to this size deposit"));
  s.add(real("rates.detachment", "Hz", 0.0, 0.0, "detachment per attached drug particle"));
  s.add(real("rates.redeposit_fraction", "", 0.0, std::nullopt, "fraction of detached drug landing at once on a random carrier"));
  s.add(real("rates.exchange", "Hz", 0.0, 0.0, "carrier-carrier collisions per carrier"));
  s.add(real("rates.exchange_transfer", "", 0.0, std::nullopt, "per collision: probability that a drug crosses"));
  s.add(real("rates.exchange_detach", "", 0.0, std::nullopt, "per collision: probability that a drug detaches to debris"));
  // Kernels (parametric groups, mapped onto records::KernelSet).
  s.add(Key{.path = "kernels.fragment_law", .type = Type::String, .default_value = std::string("kernel_set"),
            .choices = {"kernel_set", "binary_uniform"},
            .doc = "free mass: largest fragment + secondary pieces, or two uniform pieces (b = 2/y)"});
  s.add(integer("kernels.largest_fragment_points", 8, 1.0, "equal-probability classes of a continuous largest fraction"));
  s.add(Key{.path = "kernels.file", .type = Type::String, .optional = true,
            .doc = "kernel set from a kernels_fit result (HDF5, /kernels/<set>); takes precedence over kernels.groups"});
  s.add(Key{.path = "kernels.set", .type = Type::String, .optional = true,
            .doc = "name of the set in kernels.file (default: the only one)"});
  s.add(Key{.path = "kernels.speed_model", .type = Type::String, .default_value = std::string("auto"),
            .choices = {"auto", "regression", "groups"},
            .doc = "kernels over f(V): the fitted regression at each bin's speed, or the mixture of the fitted groups "
                   "around it (auto: regression where the set has one)"});
  s.add(Key{.path = "collision_stats.file", .type = Type::String, .optional = true,
            .doc = "mixer result (HDF5, /observables/mix/collision_stats): rates.impact, rates.exchange, f(V) and "
                   "population.n_carriers come from it, divided by reference_frequency"});
  s.add(integer("kernels.groups.[].carrier_id", 0, 0.0, "carrier type id"));
  s.add(real("kernels.groups.[].speed", "m/s", 0.0, 0.0, "impact speed of this group"));
  s.add(integer("kernels.groups.[].n_primaries", 0, 0.0, "agglomerate size N_0 the group was measured with"));
  for (const std::string part : {"capture", "largest"}) {
    s.add(Key{.path = "kernels.groups.[]." + part + "_family", .type = Type::String,
              .default_value = std::string(part == "capture" ? "beta_binomial" : "beta"), .choices = kFamilies,
              .doc = part + " fraction law"});
    s.add(real("kernels.groups.[]." + part + "_alpha", "", 1.0, std::nullopt, part + " Beta alpha"));
    s.add(real("kernels.groups.[]." + part + "_beta", "", 1.0, std::nullopt, part + " Beta beta"));
    s.add(real("kernels.groups.[]." + part + "_p0", "", 0.0, std::nullopt, part + " zero inflation P(0)"));
    s.add(real("kernels.groups.[]." + part + "_p1", "", 0.0, std::nullopt, part + " one inflation P(1)"));
  }
  s.add(real("kernels.groups.[].secondary_size_fraction", "", 0.0, 0.0,
             "mean secondary fragment size / N_0 (0: single-primary debris)"));
  s.add(Key{.path = "speeds.bin_edges", .type = Type::RealList, .unit = "m/s", .default_value = std::vector<double>{},
            .min = 0.0, .doc = "impact-speed histogram f(V): bin edges"});
  s.add(Key{.path = "speeds.probability", .type = Type::RealList, .default_value = std::vector<double>{}, .min = 0.0,
            .doc = "impact-speed histogram f(V): probability per bin"});
  // Grids and solver.
  for (const std::string g : {"clusters", "carriers"}) {
    s.add(integer("grid." + g + ".exact_up_to", g == "clusters" ? 8 : 16, 0.0, "integer pivots up to here"));
    s.add(Key{.path = "grid." + g + ".ratio", .type = Type::Real, .default_value = 1.25, .min = 1.0, .min_exclusive = true,
              .doc = "geometric ratio above the integer pivots"});
    s.add(integer("grid." + g + ".top", 0, 0.0, g == "clusters" ? "top pivot (0: the agglomerate size N_0)"
                                                                 : "top load pivot (0: automatic)"));
  }
  s.add(Key{.path = "solver.rtol", .type = Type::Real, .default_value = 1e-8, .min = 0.0, .min_exclusive = true,
            .doc = "CVODE relative tolerance (1e-8 production, 1e-10 tests)"});
  s.add(Key{.path = "solver.atol", .type = Type::Real, .default_value = 1e-12, .min = 0.0, .min_exclusive = true,
            .doc = "CVODE absolute tolerance on fractions (scaled for S2 and H)"});
  s.add(integer("solver.max_steps", 500000, 1.0, "CVODE step limit per output interval"));
  s.add(Key{.path = "solver.analytic_jacobian", .type = Type::Boolean, .default_value = true,
            .doc = "analytic Jacobian (false: difference quotients)"});
  s.add(Key{.path = "solver.constraints", .type = Type::Boolean, .default_value = true,
            .doc = "CVodeSetConstraints: states >= 0"});
  s.add(Key{.path = "solver.linear", .type = Type::String, .default_value = std::string("auto"),
            .choices = {"auto", "dense", "krylov"},
            .doc = "linear solve: dense LU of the full Jacobian, or GMRES on the factored model with a KLU "
                   "preconditioner; auto: krylov from solver.auto_krylov_states states up"});
  s.add(integer("solver.auto_krylov_states", 200, 1.0, "state count from which solver.linear = \"auto\" takes krylov"));
  // Kinetic Monte Carlo.
  s.add(integer("kmc.replicates", 0, 0.0, "kinetic Monte Carlo replicates (0: none; --kmc N overrides)"));
  s.add(integer("kmc.seed", 1, 0.0, "master seed (replicate r uses Philox key (seed, r))"));
  s.add(integer("kmc.n_carriers", 0, 0.0, "carriers in each replicate (0: population.n_carriers)"));
  s.add(integer("uncertainty.draws", 0, 0.0,
                "parameter draws of the fitted kernels (kernels.file), each solved by the mean field; the percentile "
                "band goes to /pbm/<case>/kernel_band (0: none; about 40 for a 95 % band)"));
  s.add(integer("uncertainty.seed", 1, 0.0, "seed of the kernel parameter draws"));
  s.add(Key{.path = "uncertainty.confidence", .type = Type::Real, .default_value = 0.95, .min = 0.0, .max = 1.0,
            .min_exclusive = true, .max_exclusive = true, .doc = "central probability of the band"});
  // Verification.
  s.add(Key{.path = "check.quantities", .type = Type::StringList, .default_value = std::vector<std::string>{},
            .choices = kChecks, .doc = "final-time values to compare with check.expected"});
  s.add(Key{.path = "check.expected", .type = Type::RealList, .default_value = std::vector<double>{},
            .doc = "expected values, one per quantity"});
  s.add(Key{.path = "check.rel_tol", .type = Type::Real, .default_value = 1e-6, .min = 0.0, .doc = "relative tolerance"});
  s.add(Key{.path = "check.moment_unit", .type = Type::Real, .default_value = 1.0, .min = 0.0, .min_exclusive = true,
            .doc = "size unit (primaries) of the cluster moments cluster_m0 / cluster_m2"});
  return s;
}

records::BoundedFamily family(const std::string& s) {
  if (s == "beta") return records::BoundedFamily::Beta;
  if (s == "beta_binomial") return records::BoundedFamily::BetaBinomial;
  return records::BoundedFamily::ZeroOneInflatedBeta;
}

// A fitted kernel set from kernels.file; relative paths are tried as given, then
// beside the config file.
// Where the kernels came from, so that an error in a group names the kernel file and group.
struct KernelSource {
  std::string file;
  std::string set;
};

records::KernelSet read_kernels_file(const config::Config& c, KernelSource& source) {
  std::filesystem::path file = c.string("kernels.file");
  if (file.is_relative() && !std::filesystem::exists(file))
    file = std::filesystem::path(c.source_path()).parent_path() / file;
  if (!std::filesystem::exists(file))
    throw config::InputError(c.error("kernels.file", "no such file: " + file.string()));
  const io::H5Reader r(file);
  const auto names = io::kernel_set_names(r);
  std::string name;
  if (c.has("kernels.set")) {
    name = c.string("kernels.set");
  } else if (names.size() == 1) {
    name = names.front();
  } else {
    throw config::InputError(c.error("kernels.file", fmt::format("{} holds {} kernel sets; choose one with kernels.set",
                                                                 file.string(), names.size())));
  }
  source = {file.string(), name};
  return io::read_kernel_set(r, name);
}

// A path from the config: as given, else beside the config file.
std::filesystem::path beside_config(const config::Config& c, const std::string& key) {
  std::filesystem::path file = c.string(key);
  if (file.is_relative() && !std::filesystem::exists(file))
    file = std::filesystem::path(c.source_path()).parent_path() / file;
  if (!std::filesystem::exists(file)) throw config::InputError(c.error(key, "no such file: " + file.string()));
  return file;
}

// Rates and f(V) from a mixer result; keys the statistics replace must not be typed as well.
void apply_stats_file(const config::Config& c, pbm::Problem& p) {
  const std::filesystem::path file = beside_config(c, "collision_stats.file");
  records::CollisionStats stats;
  try {
    stats = io::read_collision_stats(file);
  } catch (const std::invalid_argument& e) {
    throw config::InputError(c.error("collision_stats.file", e.what()));
  }
  std::vector<config::Diagnostic> bad;
  std::vector<const char*> taken{"rates.impact", "rates.exchange", "speeds.bin_edges", "speeds.probability"};
  if (pbm::deposition_rate_per_cluster(stats, static_cast<int>(c.integer("rates.deposition_max_size"))) >= 0.0)
    taken.push_back("rates.deposition");
  for (const char* k : taken)
    if (c.given(k))
      bad.push_back(c.error(k, std::string("is taken from collision_stats.file (") + file.string() + "); remove it here"));
  if (!bad.empty()) throw config::InputError(bad);
  pbm::apply_collision_stats(stats, c.real("reference_frequency"), p);
}

pbm::Problem read_problem(const config::Config& c, KernelSource& source) {
  pbm::Problem p;
  const double f = c.real("reference_frequency");
  auto& pop = p.population;
  pop.n_carriers = c.real("population.n_carriers");
  pop.finite_size_correction = c.boolean("population.finite_size_correction");
  pop.drug_radius_m = c.real("population.drug_radius");
  pop.types.clear();
  for (const auto& name : c.tables("population.carriers")) {
    const std::string k = "population.carriers." + name;
    pbm::CarrierType t;
    t.name = name;
    t.id = static_cast<int>(c.integer(k + ".id"));
    t.fraction = c.real(k + ".fraction");
    t.radius_m = c.real(k + ".radius");
    t.initial_loads = c.reals(k + ".initial_loads");
    t.initial_probability = c.reals(k + ".initial_probability");
    t.first_layer_capacity = c.real(k + ".first_layer_capacity");
    if (c.has(k + ".kernel_carrier")) t.kernel_carrier = c.string(k + ".kernel_carrier");
    pop.types.push_back(t);
  }
  for (auto v : c.integers("population.clusters.sizes")) pop.cluster_sizes.push_back(static_cast<int>(v));
  pop.cluster_per_carrier = c.reals("population.clusters.per_carrier");
  auto& r = p.rates;
  r.impact = c.real("rates.impact") / f;
  r.impact_min_size = static_cast<int>(c.integer("rates.impact_min_size"));
  r.selection_offset = c.real("rates.selection_offset");
  r.selection_scale = c.real("rates.selection_scale");
  r.selection_exponent = c.real("rates.selection_exponent");
  r.deposition = c.real("rates.deposition") / f;
  r.deposition_max_size = static_cast<int>(c.integer("rates.deposition_max_size"));
  r.detachment = c.real("rates.detachment") / f;
  r.redeposit_fraction = c.real("rates.redeposit_fraction");
  r.exchange = c.real("rates.exchange") / f;
  r.exchange_transfer = c.real("rates.exchange_transfer");
  r.exchange_detach = c.real("rates.exchange_detach");
  p.kernels.fragment_law = c.string("kernels.fragment_law") == "binary_uniform" ? pbm::FragmentLaw::BinaryUniform
                                                                               : pbm::FragmentLaw::KernelSet;
  p.kernels.largest_fragment_points = static_cast<int>(c.integer("kernels.largest_fragment_points"));
  std::vector<pbm::ParametricKernel> ks;
  for (std::size_t i = 0; i < c.array_size("kernels.groups"); ++i) {
    const std::string g = "kernels.groups." + std::to_string(i) + ".";
    pbm::ParametricKernel k;
    k.carrier_id = static_cast<int>(c.integer(g + "carrier_id"));
    k.speed_m_s = c.real(g + "speed");
    k.n_primaries = static_cast<int>(c.integer(g + "n_primaries"));
    k.capture_family = family(c.string(g + "capture_family"));
    k.capture_alpha = c.real(g + "capture_alpha");
    k.capture_beta = c.real(g + "capture_beta");
    k.capture_p0 = c.real(g + "capture_p0");
    k.capture_p1 = c.real(g + "capture_p1");
    k.largest_family = family(c.string(g + "largest_family"));
    k.largest_alpha = c.real(g + "largest_alpha");
    k.largest_beta = c.real(g + "largest_beta");
    k.largest_p0 = c.real(g + "largest_p0");
    k.largest_p1 = c.real(g + "largest_p1");
    k.secondary_size_fraction = c.real(g + "secondary_size_fraction");
    ks.push_back(k);
  }
  p.kernels.set = pbm::make_kernel_set(ks, c.source_path());
  if (c.has("kernels.file")) p.kernels.set = read_kernels_file(c, source);
  const std::string& sm = c.string("kernels.speed_model");
  p.kernels.speed_model = sm == "regression" ? pbm::SpeedModel::Regression
                          : sm == "groups"   ? pbm::SpeedModel::Groups
                                             : pbm::SpeedModel::Auto;
  p.speeds.bin_edges_m_s = c.reals("speeds.bin_edges");
  p.speeds.probability = c.reals("speeds.probability");
  for (const std::string g : {"clusters", "carriers"}) {
    pbm::GridDef d{static_cast<int>(c.integer("grid." + g + ".exact_up_to")), c.real("grid." + g + ".ratio"),
                   static_cast<long>(c.integer("grid." + g + ".top"))};
    (g == "clusters" ? p.cluster_grid : p.carrier_grid) = d;
  }
  p.output_times.clear();
  for (double t : c.reals("output.times")) p.output_times.push_back(t * f);
  if (c.has("collision_stats.file")) apply_stats_file(c, p);
  return p;
}

// A library InputError located at its config key where the item is one ("rates.impact").
config::Diagnostic located(const config::Config& c, const pbm::InputError& e, const KernelSource& source,
                           const pbm::Problem& problem) {
  std::string key = e.item();
  std::string message = e.what();
  if (message.rfind(e.item() + ": ", 0) == 0) message = message.substr(e.item().size() + 2);
  // A group of a kernel file is named by the file and its HDF5 group, not by the config.
  if (!source.file.empty() && key.rfind("kernels.groups[", 0) == 0) {
    const std::size_t close = key.find(']');
    const std::size_t index = std::stoul(key.substr(15, close - 15));
    std::string what = fmt::format("{}/groups/{:04d}", io::kernel_set_path(source.set), index);
    if (index < problem.kernels.set.groups.size()) {
      const auto& g = problem.kernels.set.groups[index];
      what += fmt::format(" (carrier '{}', id {}, V = {:g} m/s)", g.carrier_name, g.carrier_id, g.speed_m_s);
    }
    std::string rest = key.substr(close + 1);
    if (!rest.empty() && rest.front() == '.') rest = rest.substr(1);
    return config::Diagnostic{source.file, 0, 0, what + (rest.empty() ? "" : " " + rest), message};
  }
  // The library's grid items are the config's [grid.*] tables.
  for (const auto& [lib, cfg_name] : {std::pair<std::string, std::string>{"cluster_grid", "grid.clusters"},
                                      std::pair<std::string, std::string>{"carrier_grid", "grid.carriers"}})
    if (key.rfind(lib, 0) == 0) key = cfg_name + key.substr(lib.size());
  for (std::size_t i; (i = key.find('[')) != std::string::npos;) {
    const std::size_t j = key.find(']', i);
    key = key.substr(0, i) + "." + key.substr(i + 1, j - i - 1) + key.substr(j + 1);
  }
  // A key or table of the config: where it is written (a defaulted key at its table).
  return c.error(key, message);
}

[[noreturn]] void rethrow_located(const config::Config& c, const pbm::InputError& e, const KernelSource& source,
                                  const pbm::Problem& problem) {
  throw config::InputError(located(c, e, source, problem));
}

// Everything the run checks before it solves, collected: the check and band keys, the kernels
// (kernels.file readable, a kernel file, not beside kernels.groups), the collision statistics,
// and every problem the population balance refuses (pbm::problems), each at its key.
std::vector<config::Diagnostic> validate_pbm_config(const config::Config& cfg) {
  Checks checks(cfg);
  const auto& quantities = cfg.strings("check.quantities");
  const auto& expected = cfg.reals("check.expected");
  if (quantities.size() != expected.size())
    checks.fail("check.expected", fmt::format("{} expected values for {} quantities", expected.size(), quantities.size()));
  const std::int64_t draws = cfg.integer("uncertainty.draws");
  if (draws == 1) checks.fail("uncertainty.draws", "a band needs at least 2 draws (0: none)");
  if (draws > 0 && !cfg.has("kernels.file"))
    checks.fail("uncertainty.draws", "parametric kernels (kernels.groups) carry no fitted uncertainty to draw from; give "
                                     "kernels.file");
  if (cfg.in_file("kernels.file") && cfg.in_file("kernels.groups"))
    checks.fail("kernels.groups", "conflicts with kernels.file, which gives the kernels: remove one of them");
  pbm::Problem problem;
  KernelSource source;
  try {
    problem = read_problem(cfg, source);
    for (const pbm::InputError& e : pbm::problems(problem)) checks.add({located(cfg, e, source, problem)});
  } catch (const pbm::InputError& e) {
    checks.add({located(cfg, e, source, problem)});
  } catch (const config::InputError& e) {
    checks.add(e.diagnostics());
  } catch (const std::exception& e) {  // a kernel or statistics file that cannot be read
    checks.fail(cfg.has("kernels.file") ? "kernels.file" : "collision_stats.file", e.what());
  }
  return checks.diagnostics();
}

double final_value(const std::string& q, const pbm::MeanFieldResult& r, double unit) {
  const auto& s = r.samples.back();
  if (q == "cluster_m0" || q == "cluster_m2") {
    const double power = q == "cluster_m0" ? 0.0 : 2.0;
    double m = 0.0;
    const auto& a = r.cluster_distribution.back();
    for (std::size_t l = 0; l < a.size(); ++l) m += std::pow(r.cluster_pivots[l] / unit, power) * a[l];
    return m;
  }
  if (q == "mean_load") return s.mean_load;
  if (q == "second_moment") return s.second_moment;
  if (q == "variance_attached") return s.variance_attached;
  if (q == "sigma2") return s.sigma2;
  if (q == "mixing_index") return s.mixing_index;
  if (q == "sac_percent") return s.sac_percent;
  return s.free_fraction;
}

int run_pbm(const config::Config& cfg, const CommonOptions& opts, int kmc_override) {
  const auto t0 = std::chrono::steady_clock::now();
  pbm::Problem problem;
  pbm::SolverOptions so;
  so.rtol = cfg.real("solver.rtol");
  so.atol = cfg.real("solver.atol");
  so.max_steps = cfg.integer("solver.max_steps");
  so.analytic_jacobian = cfg.boolean("solver.analytic_jacobian");
  so.constraints = cfg.boolean("solver.constraints");
  const std::string linear = cfg.string("solver.linear");
  so.linear = linear == "dense" ? pbm::LinearSolver::Dense
              : linear == "krylov" ? pbm::LinearSolver::Krylov
                                   : pbm::LinearSolver::Auto;
  so.auto_krylov_states = cfg.integer("solver.auto_krylov_states");
  const auto& quantities = cfg.strings("check.quantities");
  const auto& expected = cfg.reals("check.expected");
  if (quantities.size() != expected.size())
    throw config::InputError(cfg.error("check.expected", fmt::format("{} expected values for {} quantities",
                                                                     expected.size(), quantities.size())));
  const int replicates = kmc_override >= 0 ? kmc_override : static_cast<int>(cfg.integer("kmc.replicates"));
  const int draws = static_cast<int>(cfg.integer("uncertainty.draws"));
  if (draws == 1) throw config::InputError(cfg.error("uncertainty.draws", "a band needs at least 2 draws (0: none)"));
  if (draws > 0 && !cfg.has("kernels.file"))
    throw config::InputError(cfg.error("uncertainty.draws", "parametric kernels (kernels.groups) carry no fitted "
                                                            "uncertainty to draw from; give kernels.file"));
  pbm::MeanFieldResult result;
  pbm::KmcResult kmc;
  KernelBand band;
  KernelSource source;
  try {
    problem = read_problem(cfg, source);
    // Progress of each part that can take long: the output times of the mean field, the draws of
    // the band, the KMC replicates.
    {
      Progress progress("pbm", static_cast<std::int64_t>(problem.output_times.size()), opts.quiet);
      so.on_output = [&](std::size_t done) { progress.update(static_cast<std::int64_t>(done)); };
      result = pbm::solve_mean_field(problem, so);
      so.on_output = nullptr;
      progress.finish();
    }
    if (draws > 0) {
      Progress progress("pbm band", draws, opts.quiet);
      band = kernel_band(problem, so, draws, static_cast<std::uint64_t>(cfg.integer("uncertainty.seed")),
                         cfg.real("uncertainty.confidence"), [&](int done) { progress.update(done); });
      progress.finish();
    }
    if (replicates > 0) {
      pbm::KmcOptions ko;
      ko.replicates = replicates;
      ko.seed = static_cast<std::uint64_t>(cfg.integer("kmc.seed"));
      ko.n_carriers = static_cast<int>(cfg.integer("kmc.n_carriers"));
      Progress progress("kmc", replicates, opts.quiet);
      ko.on_replicate = [&](int done) { progress.update(done); };
      kmc = pbm::run_kmc(problem, ko);
      progress.finish();
    }
  } catch (const pbm::InputError& e) {
    rethrow_located(cfg, e, source, problem);
  }
  const std::string case_name = cfg.string("output.case");
  const auto out_path = output_path(opts, cfg.string("output.file"));
  io::H5Writer w(out_path);
  io::write_pbm_result(w, case_name, result, so, problem.population.n_carriers);
  if (replicates > 0) io::write_kmc_result(w, case_name, kmc);
  if (draws > 0) io::write_kernel_band(w, case_name, band);

  const auto& last = result.samples.back();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  JsonLine json;
  json.add("case", case_name)
      .add("final_mixing_index", last.mixing_index)
      .add("final_sac", last.sac_percent)
      .add("final_free_fraction", last.free_fraction)
      .add("sigma2_final", last.sigma2)
      .add("mass_drift", result.mass_drift)
      .add("rhs_evaluations", static_cast<std::int64_t>(result.stats.rhs_evaluations))
      .add("jacobian_evaluations", static_cast<std::int64_t>(result.stats.jacobian_evaluations))
      .add("steps", static_cast<std::int64_t>(result.stats.steps))
      .add("n_states", static_cast<std::int64_t>(result.stats.n_states))
      .add("linear_solver", std::string(result.stats.linear == pbm::LinearSolver::Krylov ? "krylov" : "dense"))
      .add("solve_wall_s", result.stats.wall_s)
      .add("kernel_extrapolated", result.kernel_speeds.extrapolated)
      .add("kernel_extrapolated_probability", result.kernel_speeds.extrapolated_probability);
  std::string summary = fmt::format(
      "pbm {}: M = {:.8g}, SAC = {:.6g} %, free fraction {:.6g}, sigma^2 = {:.10g} at t = {:g}; {} states, {} steps, "
      "{} rhs and {} Jacobian evaluations, mass drift {:.2e}",
      case_name, last.mixing_index, last.sac_percent, last.free_fraction, last.sigma2, cfg.reals("output.times").back(),
      result.stats.n_states, result.stats.steps, result.stats.rhs_evaluations, result.stats.jacobian_evaluations,
      result.mass_drift);
  // The warning goes with the summary (stdout, or stderr under --json), or to stderr by itself
  // when --quiet drops the summary: once either way.
  for (const auto& warning : result.kernel_speeds.warnings) {
    if (opts.quiet) std::fprintf(stderr, "warning: %s\n", warning.c_str());
    summary += "\nwarning: " + warning;
  }
  if (replicates > 0) {
    json.add("kmc_replicates", replicates)
        .add("kmc_final_mixing_index", kmc.mixing_index.mean.back())
        .add("kmc_final_mixing_index_se", kmc.mixing_index.std_error.back())
        .add("kmc_sigma2_final", kmc.sigma2.mean.back())
        .add("kmc_sigma2_final_se", kmc.sigma2.std_error.back())
        .add("kmc_events", static_cast<std::int64_t>(kmc.events))
        .add("kmc_wall_s", kmc.wall_s);
    summary += fmt::format("\nkmc ({} replicates of {} carriers): M = {:.6g} +- {:.2g}, sigma^2 = {:.6g} +- {:.2g}",
                           replicates, kmc.n_carriers, kmc.mixing_index.mean.back(), kmc.mixing_index.std_error.back(),
                           kmc.sigma2.mean.back(), kmc.sigma2.std_error.back());
  }
  if (draws > 0) {
    json.add("band_draws", draws).add("band_solved", band.solved).add("band_wall_s", band.wall_s);
    if (band.solved > 0) {
      json.add("band_final_mixing_index_low", band.low.at("mixing_index").back())
          .add("band_final_mixing_index_high", band.high.at("mixing_index").back())
          .add("band_final_sac_low", band.low.at("sac_percent").back())
          .add("band_final_sac_high", band.high.at("sac_percent").back());
      summary += fmt::format("\nkernel band ({} of {} draws solved, {:g} %): M in [{:.6g}, {:.6g}], SAC in [{:.4g}, "
                             "{:.4g}] % at the end; {} fits drawn, {} point masses held, {} regressions drawn ({:.2f} s)",
                             band.solved, draws, 100.0 * band.confidence, band.low.at("mixing_index").back(),
                             band.high.at("mixing_index").back(), band.low.at("sac_percent").back(),
                             band.high.at("sac_percent").back(), band.drawn_fits, band.held_point_masses,
                             band.drawn_regressions, band.wall_s);
    }
    for (const auto& f : band.failures) {
      if (opts.quiet) std::fprintf(stderr, "warning: kernel band: %s\n", f.c_str());
      summary += "\nwarning: kernel band: " + f;
    }
  }
  bool passed = true;
  const double unit = cfg.real("check.moment_unit"), tol = cfg.real("check.rel_tol");
  std::vector<double> got;
  for (std::size_t i = 0; i < quantities.size(); ++i) {
    const double v = final_value(quantities[i], result, unit);
    got.push_back(v);
    const double rel = std::abs(v - expected[i]) / std::max(std::abs(expected[i]), 1e-300);
    const bool ok = rel <= tol;
    passed = passed && ok;
    w.attribute(io::pbm_case_path(case_name), "check_" + quantities[i], v);
    summary += fmt::format("\ncheck {}: {:.12g} vs expected {:.12g} (relative error {:.2e}, tolerance {:.1e}) {}",
                           quantities[i], v, expected[i], rel, tol, ok ? "ok" : "FAILED");
  }
  if (!quantities.empty()) json.add("check_passed", passed).add("check_values", got);
  io::RunInfo info;
  info.wall_s = wall;
  info.threads = 1;
  if (replicates > 0) info.seeds = {static_cast<std::uint64_t>(cfg.integer("kmc.seed"))};
  if (draws > 0) info.seeds.push_back(static_cast<std::uint64_t>(cfg.integer("uncertainty.seed")));
  io::write_provenance(w, &cfg, opts, info);
  w.commit();
  json.add("wall_s", wall).add("output", out_path.string());
  emit(opts, json, summary + "\nwrote " + out_path.string());
  return passed ? 0 : 1;
}

}  // namespace

Command make_pbm_command() {
  Command c;
  c.name = "pbm";
  c.help = "population balance of the coating (mean-field CVODE model, optional kinetic Monte Carlo twin)";
  auto kmc = std::make_shared<int>(-1);  // --kmc N; -1: use kmc.replicates
  c.schema = pbm_schema;
  c.run = [kmc](const config::Config& cfg, const CommonOptions& opts) { return run_pbm(cfg, opts, *kmc); };
  c.validate = validate_pbm_config;
  c.extra_options = [kmc](CLI::App& app) {
    app.add_option("--kmc", *kmc, "also run N kinetic Monte Carlo replicates (overrides kmc.replicates)")
        ->check(CLI::NonNegativeNumber);
  };
  return c;
}

}  // namespace admix::pipeline

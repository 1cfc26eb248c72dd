// SPDX-License-Identifier: MIT
// `admix fit IMPACTS.h5... [CONFIG]` and `admix fit --add NEW.h5 KERNELS.h5 [CONFIG]`:
// per-impact tables in, kernel sets out (/kernels/<name>, pipeline/io/kernel_io.hpp), through
// admix::fit (kernels_fit/fit.hpp). The config (job = "fit") is optional; its keys are listed by
// fit_schema below. `admix run CONFIG` runs it on the config's `inputs` (which are also the
// default tables of `admix fit CONFIG` with no table on the command line); exclude_speeds and
// [[exclude_groups]] leave groups out, each located at its key when it matches no group. --add fits only the new table's groups and recomputes the regressions; the
// other groups and any other kernel sets in the file are kept as they are.
// JSON: n_groups, family, capture_mean, capture_ci_low, capture_ci_high (arrays, one entry per
// group in the stored order), gof_p_min (smallest GoF p-value of the chosen fits), output.
#include "pipeline/commands/registry.hpp"
#include "pipeline/commands/progress.hpp"
#include "pipeline/commands/validation.hpp"

#include "kernels_fit/fit.hpp"
#include "pipeline/io/h5.hpp"
#include "pipeline/io/impact_table.hpp"
#include "pipeline/io/kernel_io.hpp"
#include "pipeline/io/provenance.hpp"

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <memory>
#include <optional>
#include <tuple>

namespace admix::pipeline {
namespace {

using config::Key;
using config::Schema;
using config::Type;

Schema fit_schema() {
  Schema s("fit");
  s.add(Key{.path = "name", .type = Type::String, .default_value = std::string("kernels"),
            .doc = "kernel set name: stored as /kernels/<name>"});
  s.add(Key{.path = "seed", .type = Type::Integer, .default_value = std::int64_t{1}, .min = 0.0,
            .doc = "master seed of the bootstrap and GoF replicates"});
  s.add(Key{.path = "confidence", .type = Type::Real, .default_value = 0.95, .min = 0.0, .max = 1.0,
            .min_exclusive = true, .max_exclusive = true, .doc = "level of the BCa and prediction intervals"});
  s.add(Key{.path = "bootstrap.replicates", .type = Type::Integer, .default_value = std::int64_t{999}, .min = 1.0,
            .doc = "BCa bootstrap replicates per group and quantity"});
  s.add(Key{.path = "bootstrap.jackknife_max_blocks", .type = Type::Integer, .default_value = std::int64_t{200},
            .min = 2.0, .doc = "grouped jackknife (BCa acceleration) above this many impacts"});
  s.add(Key{.path = "gof.replicates", .type = Type::Integer, .default_value = std::int64_t{199}, .min = 0.0,
            .doc = "parametric-bootstrap goodness-of-fit replicates per family (0: no p-value)"});
  s.add(Key{.path = "families", .type = Type::StringList,
            .default_value = std::vector<std::string>{"beta", "beta_binomial", "zero_one_inflated_beta"},
            .choices = {"beta", "beta_binomial", "zero_one_inflated_beta"},
            .doc = "candidate families, compared by AIC", .min_items = 1});
  s.add(Key{.path = "min_impacts", .type = Type::Integer, .default_value = std::int64_t{5}, .min = 2.0,
            .doc = "fewest impacts a carrier-speed group may have"});
  s.add(Key{.path = "speed_variable", .type = Type::String, .default_value = std::string("auto"),
            .choices = {"auto", "collision_number", "speed"},
            .doc = "regress on log Delta, log V, or log Delta where every group has Delta > 0 (auto)"});
  s.add(Key{.path = "fragments.exact_bins", .type = Type::Integer, .default_value = std::int64_t{8}, .min = 0.0,
            .doc = "fragment-size bins of one primary count each, then geometric"});
  s.add(Key{.path = "fragments.bin_ratio", .type = Type::Real, .default_value = 1.5, .min = 1.0, .min_exclusive = true,
            .doc = "ratio of the geometric fragment-size bins"});
  s.add(Key{.path = "inputs", .type = Type::StringList, .optional = true,
            .doc = "impact tables (HDF5) read when none is given on the command line (always under `admix run`); "
                   "a relative path is tried in the working directory, then beside the config"});
  s.add(Key{.path = "exclude_speeds", .type = Type::RealList, .unit = "m/s", .default_value = std::vector<double>{},
            .min = 0.0, .min_exclusive = true, .doc = "impact speeds left out of the fit (every carrier)"});
  s.add(Key{.path = "exclude_groups.[].carrier", .type = Type::String, .default_value = std::string(),
            .doc = "carrier name of a group left out of the fit (empty: every carrier)"});
  s.add(Key{.path = "exclude_groups.[].speed", .type = Type::Real, .unit = "m/s", .min = 0.0, .min_exclusive = true,
            .doc = "impact speed of a group left out of the fit"});
  s.add(Key{.path = "output.file", .type = Type::String, .default_value = std::string("kernels.h5"),
            .doc = "result file (HDF5); with --add the default is the kernel file itself"});
  return s;
}

struct FitArgs {
  std::vector<std::string> files;
  std::string add;
};

std::string file_hash(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument(fmt::format("cannot read {}", path));
  std::uint64_t h = 0xCBF29CE484222325ull;
  char buf[1 << 16];
  while (in) {
    in.read(buf, sizeof buf);
    h = fnv1a(std::string_view(buf, static_cast<std::size_t>(in.gcount())), h);
  }
  return fmt::format("fnv1a64:{:016x}", h);
}

fit::ImpactTable read_table(const std::string& path) {
  if (!std::filesystem::exists(path)) throw std::invalid_argument(fmt::format("{}: no such impact table", path));
  fit::ImpactTable t;
  t.source = path;
  t.hash = file_hash(path);
  const io::H5Reader r(path);
  t.version = io::impact_table_version(r);
  if (t.version == 0) throw std::invalid_argument(fmt::format("{}: no impact table (group {} with a version)", path, io::kImpactTableGroup));
  // Another version is reported by the fit itself, naming the file.
  if (t.version == records::kImpactTableVersion) t.impacts = io::read_impact_table(r);
  return t;
}

fit::FitOptions read_options(const config::Config& cfg, const CommonOptions& opts) {
  fit::FitOptions o;
  o.name = cfg.string("name");
  o.seed = static_cast<std::uint64_t>(cfg.integer("seed"));
  o.confidence = cfg.real("confidence");
  o.bootstrap_replicates = static_cast<int>(cfg.integer("bootstrap.replicates"));
  o.jackknife_max_blocks = static_cast<int>(cfg.integer("bootstrap.jackknife_max_blocks"));
  o.gof_replicates = static_cast<int>(cfg.integer("gof.replicates"));
  o.min_impacts = static_cast<int>(cfg.integer("min_impacts"));
  o.families.clear();
  for (const auto& f : cfg.strings("families")) o.families.push_back(io::family_from_key(f, "families"));
  if (o.families.empty()) throw config::InputError(cfg.error("families", "at least one candidate family is needed"));
  const std::string& sv = cfg.string("speed_variable");
  o.speed_variable = sv == "speed" ? fit::SpeedVariable::Speed
                     : sv == "collision_number" ? fit::SpeedVariable::CollisionNumber
                                                : fit::SpeedVariable::Auto;
  o.fragment_exact_bins = static_cast<int>(cfg.integer("fragments.exact_bins"));
  o.fragment_bin_ratio = cfg.real("fragments.bin_ratio");
  o.threads = opts.threads;
  o.exclude_speeds = cfg.reals("exclude_speeds");
  for (std::size_t i = 0; i < cfg.array_size("exclude_groups"); ++i) {
    const std::string k = "exclude_groups." + std::to_string(i);
    o.exclude_groups.push_back({cfg.string(k + ".carrier"), cfg.real(k + ".speed")});
  }
  return o;
}

using GroupId = std::tuple<int, std::string, double>;

// The samples of each group, for the kernel file's data/ (plots).
std::vector<io::GroupSamples> samples_of(const records::KernelSet& set, const std::vector<fit::ImpactTable>& tables) {
  std::vector<io::GroupSamples> out(set.groups.size());
  for (std::size_t i = 0; i < set.groups.size(); ++i) {
    const auto& g = set.groups[i];
    for (const auto& t : tables) {
      for (const auto& r : t.impacts) {
        if (r.carrier_id == g.carrier_id && r.carrier_name == g.carrier_name && r.speed_m_s == g.speed_m_s) {
          out[i].capture_ratio.push_back(r.capture_ratio);
          out[i].largest_fragment_fraction.push_back(r.largest_free_fragment_fraction);
        }
      }
    }
  }
  return out;
}

// Every exclusion must match a group of the tables; all that do not are reported at once, each
// at its key.
void check_exclusions(const config::Config& cfg, const fit::FitOptions& o, const std::vector<fit::ImpactTable>& tables) {
  std::vector<std::pair<std::string, double>> groups;
  std::string speeds;
  for (const auto& t : tables)
    for (const auto& r : t.impacts) {
      const std::pair<std::string, double> g{r.carrier_name, r.speed_m_s};
      if (std::find(groups.begin(), groups.end(), g) != groups.end()) continue;
      groups.push_back(g);
    }
  std::vector<double> vs;
  for (const auto& g : groups)
    if (std::find(vs.begin(), vs.end(), g.second) == vs.end()) vs.push_back(g.second);
  std::sort(vs.begin(), vs.end());
  for (double v : vs) speeds += fmt::format("{}{:g}", speeds.empty() ? "" : ", ", v);
  auto same = [](double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(std::abs(a), std::abs(b)); };
  std::vector<config::Diagnostic> bad;
  for (double x : o.exclude_speeds)
    if (std::none_of(groups.begin(), groups.end(), [&](const auto& g) { return same(g.second, x); }))
      bad.push_back(cfg.error("exclude_speeds", fmt::format("{:g} m/s is no impact speed of the tables (they have {} m/s)", x, speeds)));
  for (std::size_t i = 0; i < o.exclude_groups.size(); ++i) {
    const auto& x = o.exclude_groups[i];
    if (std::none_of(groups.begin(), groups.end(), [&](const auto& g) {
          return (x.carrier.empty() || x.carrier == g.first) && same(g.second, x.speed_m_s);
        }))
      bad.push_back(cfg.error("exclude_groups." + std::to_string(i) + ".speed",
                              fmt::format("no group of carrier '{}' at {:g} m/s in the tables (speeds {} m/s)", x.carrier,
                                          x.speed_m_s, speeds)));
  }
  if (!bad.empty()) throw config::InputError(bad);
}

// An input named in the config: as given, else beside the config.
std::string resolve_input(const std::string& f, const config::Config& cfg) {
  std::filesystem::path p(f);
  if (p.is_relative() && !std::filesystem::exists(p) && !cfg.source_path().empty()) {
    const auto beside = std::filesystem::path(cfg.source_path()).parent_path() / p;
    if (std::filesystem::exists(beside)) return beside.string();
  }
  return f;
}

// Everything the run checks before it fits, collected: the options, and the impact tables the
// config names (each readable and an impact table) with the exclusions against them. Tables given
// on the command line replace the config's `inputs` (validate_fit_options: those are read, and
// checked, before the fit).
std::vector<config::Diagnostic> validate_fit(const config::Config& cfg, bool with_inputs) {
  Checks checks(cfg);
  fit::FitOptions options;
  const bool read = checks.guard("families", [&] { options = read_options(cfg, CommonOptions{}); });
  std::vector<fit::ImpactTable> tables;
  bool all = true;
  if (with_inputs && cfg.has("inputs"))
    for (const auto& f : cfg.strings("inputs"))
      all = checks.guard("inputs", [&] { tables.push_back(read_table(resolve_input(f, cfg))); }) && all;
  if (read && all && !tables.empty()) checks.guard("exclude_speeds", [&] { check_exclusions(cfg, options, tables); });
  return checks.diagnostics();
}
std::vector<config::Diagnostic> validate_fit_config(const config::Config& cfg) { return validate_fit(cfg, true); }
std::vector<config::Diagnostic> validate_fit_options(const config::Config& cfg) { return validate_fit(cfg, false); }

int run_fit(const FitArgs& args, const CommonOptions& opts) {
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::string> h5;
  std::string toml;
  // Under `admix run CONFIG` the config is the only argument.
  if (args.files.empty() && !opts.config_file.empty()) toml = opts.config_file.string();
  for (const auto& f : args.files) {
    if (f.size() > 5 && f.substr(f.size() - 5) == ".toml") {
      if (!toml.empty()) throw std::invalid_argument(fmt::format("two configs given ({} and {}); fit takes one", toml, f));
      toml = f;
    } else {
      h5.push_back(f);
    }
  }
  const config::Schema schema = fit_schema();
  Command self;
  self.validate = h5.empty() ? validate_fit_config : validate_fit_options;
  const config::Config cfg = toml.empty() ? validated(self, config::parse_config_collect(schema, "", "(defaults)", opts.overrides))
                                          : load_validated(self, schema, toml, opts.overrides);
  // The config's tables are the default; tables on the command line replace them.
  if (cfg.has("inputs") && h5.empty()) {
    for (const auto& f : cfg.strings("inputs")) h5.push_back(resolve_input(f, cfg));
  }
  // A table named both on the command line and in the config is read once.
  std::vector<std::string> unique;
  for (const auto& f : h5) {
    std::error_code ec;
    const auto canon = std::filesystem::weakly_canonical(f, ec);
    if (std::none_of(unique.begin(), unique.end(), [&](const std::string& u) {
          std::error_code e2;
          return std::filesystem::weakly_canonical(u, e2) == canon;
        }))
      unique.push_back(f);
  }
  h5 = unique;
  fit::FitOptions options = read_options(cfg, opts);
  // Progress over the groups' comparisons and fits (the bootstraps take the time).
  std::optional<Progress> progress;
  options.on_step = [&](int done, int steps) {
    if (!progress) progress.emplace("fit", steps, opts.quiet);
    progress->update(done);
  };

  records::KernelSet set;
  std::vector<io::GroupSamples> samples;
  std::vector<std::pair<records::KernelSet, std::vector<io::GroupSamples>>> others;
  std::filesystem::path out;
  try {
    if (args.add.empty()) {
      if (h5.empty())
        throw std::invalid_argument("no impact tables given: admix fit IMPACTS.h5... [CONFIG], or name them in the config's `inputs`");
      std::vector<fit::ImpactTable> tables;
      for (const auto& f : h5) tables.push_back(read_table(f));
      check_exclusions(cfg, options, tables);
      out = output_path(opts, cfg.string("output.file"));
      check_output_file(out);  // before the fit
      set = fit::fit_kernels(tables, options);
      samples = samples_of(set, tables);
    } else {
      if (h5.size() != 1) throw std::invalid_argument("--add NEW.h5 takes exactly one kernel file: admix fit --add NEW.h5 KERNELS.h5");
      const std::string kernels = h5.front();
      if (!std::filesystem::exists(kernels)) throw std::invalid_argument(fmt::format("{}: no such kernel file", kernels));
      {
        const io::H5Reader r(kernels);
        const auto names = io::kernel_set_names(r);
        // A file with one set needs no name; otherwise the config's name picks the set.
        const std::string name = names.size() == 1 ? names.front() : options.name;
        std::vector<io::GroupSamples> old_samples;
        const records::KernelSet existing = io::read_kernel_set(r, name, &old_samples);
        for (const auto& n : names) {
          if (n == name) continue;
          std::vector<io::GroupSamples> s;
          records::KernelSet k = io::read_kernel_set(r, n, &s);
          others.emplace_back(std::move(k), std::move(s));
        }
        const fit::ImpactTable added = read_table(args.add);
        check_exclusions(cfg, options, {added});
        set = fit::add_carrier(existing, {added}, options);
        const std::vector<io::GroupSamples> new_samples = samples_of(set, {added});
        // Old groups keep their stored data, new ones get theirs.
        samples.resize(set.groups.size());
        for (std::size_t i = 0; i < set.groups.size(); ++i) {
          const auto& g = set.groups[i];
          bool found = false;
          for (std::size_t j = 0; j < existing.groups.size() && !found; ++j) {
            const auto& e = existing.groups[j];
            if (e.carrier_id == g.carrier_id && e.carrier_name == g.carrier_name && e.speed_m_s == g.speed_m_s) {
              samples[i] = j < old_samples.size() ? old_samples[j] : io::GroupSamples{};
              found = true;
            }
          }
          if (!found) samples[i] = new_samples[i];
        }
      }
      out = opts.output.empty() ? std::filesystem::path(kernels) : opts.output;
      check_output_file(out);
    }
  } catch (const fit::FitError& e) {
    throw std::invalid_argument(e.what());
  }

  if (progress) progress->finish();
  io::H5Writer w(out);
  for (const auto& [k, s] : others) io::write_kernel_set(w, k, &s);
  io::write_kernel_set(w, set, &samples);
  io::RunInfo info;
  info.seeds = {set.seed};
  info.threads = opts.threads > 0 ? opts.threads : omp_get_max_threads();
  info.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  io::write_provenance(w, toml.empty() ? nullptr : &cfg, opts, info);
  w.commit();

  std::vector<double> mean, lo, hi;
  double gof_min = std::numeric_limits<double>::infinity();
  std::string summary = fmt::format("kernel set '{}': {} groups, capture family {}, largest-fragment family {}\n",
                                    set.name, set.groups.size(), io::family_key(set.family),
                                    io::family_key(set.largest_fragment_family));
  for (const auto& g : set.groups) {
    mean.push_back(g.capture.mean);
    lo.push_back(g.capture.mean_ci.low);
    hi.push_back(g.capture.mean_ci.high);
    for (double p : {g.capture.gof_p, g.largest_fragment.gof_p})
      if (std::isfinite(p)) gof_min = std::min(gof_min, p);
    summary += fmt::format("  {} V = {:.4g} m/s: {} impacts, capture mean {:.4f} [{:.4f}, {:.4f}], GoF p {:.3g}\n",
                           g.carrier_name, g.speed_m_s, g.n_impacts, g.capture.mean, g.capture.mean_ci.low,
                           g.capture.mean_ci.high, g.capture.gof_p);
  }
  const auto& m = set.capture_model;
  if (!m.predictor_names.empty()) {
    const std::size_t p = m.predictor_names.size();
    summary += "  capture model: logit(mean) =";
    for (std::size_t k = 0; k < p; ++k) {
      summary += fmt::format(" {}{:.4g}(+-{:.2g}){}", k ? "+ " : "", m.mean_coefficients[k],
                             std::sqrt(m.covariance[k * 2 * p + k]),
                             m.predictor_names[k] == "intercept" ? "" : " " + m.predictor_names[k]);
    }
    summary += fmt::format(", tau^2 = {:.3g}, {} dof\n", m.mean_residual_variance, m.dof);
  }
  if (!m.note.empty()) summary += "  regression note: " + m.note + "\n";
  JsonLine json;
  json.add("n_groups", static_cast<std::int64_t>(set.groups.size()))
      .add("family", io::family_key(set.family))
      .add("capture_mean", mean)
      .add("capture_ci_low", lo)
      .add("capture_ci_high", hi)
      .add("gof_p_min", std::isfinite(gof_min) ? gof_min : std::numeric_limits<double>::quiet_NaN())
      .add("output", out.string());
  emit(opts, json, summary + "wrote " + out.string());
  return 0;
}

}  // namespace

Command make_fit_command() {
  auto args = std::make_shared<FitArgs>();
  Command c;
  c.name = "fit";
  c.help = "fit capture and fragment kernels with bootstrap intervals to impact tables: fit IMPACTS.h5... [CONFIG]";
  c.extra_options = [args](CLI::App& app) {
    app.add_option("FILES", args->files, "impact tables (HDF5) and optionally one config (.toml); with --add: the kernel file")
        ->required();
    app.add_option("--add", args->add, "add the groups of this impact table (a new carrier) to the kernel file")
        ->check(CLI::ExistingFile);
  };
  c.run_without_config = [args](const CommonOptions& opts) { return run_fit(*args, opts); };
  c.optional_schema = fit_schema;
  c.validate = validate_fit_config;
  return c;
}

}  // namespace admix::pipeline

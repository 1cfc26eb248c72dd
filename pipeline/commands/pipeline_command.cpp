// SPDX-License-Identifier: MIT
// `admix run PIPELINE.toml` (job "pipeline"): the micro-to-macro chain as stages, each one the
// stand-alone subcommand on its own config, linked through their result files:
//   carriers -> agglomerate -> impact (carrier.set, agglomerate.file) -> fit (inputs)
//   -> collisions: the mixer in carrier-only mode (collision statistics at the carriers' step)
//   -> mix: DEM mixer replicates (mixer.seed 1..R) -> pbm (kernels.file, collision_stats.file,
//   and its initial state from the replicates' blend at the start of their drive)
//   -> compare: the population balance against the replicates (admix compare; report and PNGs)
// pipeline.band_draws > 0 makes the pbm stage solve the mean field for that many parameter draws
// of the fitted kernels (uncertainty.draws), and the comparison draws their band.
// A stage runs when its table names a config (`<stage>.config`, with `<stage>.set` overrides as
// for --set). Its result is <pipeline.directory>/<stage>_<hash>.h5, the hash (FNV-1a, 64 bit)
// taken over the stage's resolved config after linking, and so over the hashes of everything it
// reads: a rerun skips a stage whose result exists (results are written under a temporary name
// and renamed, so an existing one is complete), a changed spectrum reruns the carriers and
// everything downstream of them, and each result file works with its subcommand alone.
// --from STAGE reruns that stage and those after it; --only STAGE runs that one (its inputs must
// exist); a sweep stage (impact) killed in an earlier run resumes from its journal;
// --shard i/N runs the mix stage's replicates r with r mod N = i alone (its inputs must
// exist), for a cluster: a later run without it finds every share's replicates cached.
#include "pipeline/commands/registry.hpp"
#include "pipeline/commands/validation.hpp"

#include "pipeline/commands/sweep.hpp"
#include "pipeline/config/config.hpp"
#include "pipeline/io/h5.hpp"

#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <optional>

namespace admix::pipeline {
namespace {

using config::Key;
using config::Schema;
using config::Type;

namespace fs = std::filesystem;

// The stages in the order they run, with the subcommand that runs each.
struct StageKind {
  const char* name;
  const char* command;
  const char* doc;
};
constexpr StageKind kStages[] = {
    {"carriers", "carriers", "carrier shapes from Fourier spectra (admix carriers)"},
    {"agglomerate", "agglomerate", "the agglomerate the impacts and mixers load (admix agglomerate)"},
    {"impact", "impact", "impact sweep on the carriers (admix impact)"},
    {"fit", "fit", "capture and fragment kernels from the sweep (admix fit)"},
    {"collisions", "mix", "carrier-only mixer: collision rates and f(V) for the population balance (admix mix)"},
    {"mix", "mix", "DEM mixer replicates, the reference the population balance is checked against (admix mix)"},
    {"pbm", "pbm", "population balance and its kinetic Monte Carlo twin, started from the mixers' state at the "
                   "start of their drive (admix pbm)"},
};

Schema pipeline_schema() {
  Schema s("pipeline");
  s.add(Key{.path = "pipeline.directory", .type = Type::String, .default_value = std::string("pipeline"),
            .doc = "folder of the stage results (<stage>_<hash>.h5)"});
  s.add(Key{.path = "pipeline.replicates", .type = Type::Integer, .default_value = std::int64_t{3}, .min = 1.0,
            .doc = "DEM mixer replicates of the mix stage (mixer.seed = 1 ... replicates)"});
  s.add(Key{.path = "pipeline.kmc_replicates", .type = Type::Integer, .default_value = std::int64_t{0}, .min = 0.0,
            .doc = "kinetic Monte Carlo replicates of the pbm stage (0: mean field only)"});
  s.add(Key{.path = "pipeline.mixers_use_carrier_set", .type = Type::Boolean, .default_value = true,
            .doc = "the collisions and mix stages load the carriers stage's shapes (false: their own carriers, e.g. "
                   "spheres, while the impacts use the shapes)"});
  s.add(Key{.path = "pipeline.band_draws", .type = Type::Integer, .default_value = std::int64_t{0}, .min = 0.0,
            .doc = "parameter draws of the fitted kernels solved by the pbm stage for its uncertainty band "
                   "(uncertainty.draws; 0: none)"});
  for (const StageKind& k : kStages) {
    s.add(Key{.path = std::string(k.name) + ".config", .type = Type::String, .optional = true,
              .doc = std::string("config of the ") + k.doc + "; absent: the stage does not run"});
    s.add(Key{.path = std::string(k.name) + ".set", .type = Type::StringList, .default_value = std::vector<std::string>{},
              .doc = "overrides of that config (as --set key.path=value)"});
  }
  return s;
}

std::string quoted(const fs::path& p) { return "\"" + p.generic_string() + "\""; }

std::string list_of(const std::vector<double>& v) {
  std::string out;
  for (double x : v) out += (out.empty() ? "" : ", ") + fmt::format("{:.17g}", x);
  return "[" + out + "]";
}

// Overrides that start the PBM of `pbm_config` from the mixers' drive-start state: the load
// distribution of its (single) carrier type and the free clusters per carrier.
void initial_state_from_mixers(const std::vector<fs::path>& mixes, const Command* pbm, const fs::path& pbm_config,
                               std::vector<std::string>& sets) {
  std::map<std::int64_t, double> loads, clusters;
  double carriers = 0.0;
  for (const fs::path& f : mixes) {
    const io::H5Reader r(f);
    if (!r.exists("/mix/drive_start/load")) return;  // an older mixer result: leave the PBM's own state
    for (auto k : r.read_ints("/mix/drive_start/load")) loads[k] += 1.0, carriers += 1.0;
    if (r.exists("/mix/drive_start/free_cluster_sizes"))
      for (auto k : r.read_ints("/mix/drive_start/free_cluster_sizes")) clusters[k] += 1.0;
  }
  const config::Config c = config::load_config(pbm->schema(), pbm_config, sets);
  const auto types = c.tables("population.carriers");
  if (types.size() != 1 || carriers == 0.0) return;  // several carrier types: no one-to-one map
  std::vector<double> l, p, sizes, per;
  for (const auto& [k, n] : loads) l.push_back(static_cast<double>(k)), p.push_back(n / carriers);
  for (const auto& [k, n] : clusters) sizes.push_back(static_cast<double>(k)), per.push_back(n / carriers);
  const std::string t = "population.carriers." + types.front();
  sets.push_back(t + ".initial_loads=" + list_of(l));
  sets.push_back(t + ".initial_probability=" + list_of(p));
  if (!sizes.empty()) {
    std::string s;
    for (double x : sizes) s += (s.empty() ? "" : ", ") + std::to_string(static_cast<std::int64_t>(x));
    sets.push_back("population.clusters.sizes=[" + s + "]");
    sets.push_back("population.clusters.per_carrier=" + list_of(per));
  }
}

struct StageRun {
  std::string name;
  std::string hash;
  std::vector<fs::path> outputs;
  std::string status;  // "ran", "cached", "skipped"
  double wall_s = 0.0;
};

// Every stage config exists, and those that need no earlier result (carriers, agglomerate,
// impact, the mixers) pass their own command's validation with their overrides: a bad key or
// value, e.g. a time step at or above the Rayleigh time by its fraction, stops the pipeline before
// any stage runs, as it stops the subcommand alone. (The links to earlier results are optional
// keys, checked when the stage runs.)
std::vector<config::Diagnostic> validate_pipeline_config(const config::Config& cfg) {
  Checks checks(cfg);
  for (const StageKind& k : kStages) {
    const std::string key = std::string(k.name) + ".config";
    if (!cfg.has(key)) continue;
    const fs::path file = cfg.string(key);
    if (!fs::is_regular_file(file)) {
      checks.fail(key, file.string() + ": no such config file");
      continue;
    }
    const std::string command = k.command;
    if (!(command == "carriers" || command == "agglomerate" || command == "impact" || command == "mix")) continue;
    const Command* cmd = find_command(k.command);
    checks.guard(key, [&] { load_validated(*cmd, cmd->schema(), file, cfg.strings(std::string(k.name) + ".set")); });
  }
  return checks.diagnostics();
}

int run_pipeline_command(const config::Config& cfg, const CommonOptions& opts) {
  const auto t0 = std::chrono::steady_clock::now();
  const fs::path dir = opts.output.empty() ? fs::path(cfg.string("pipeline.directory")) : opts.output;
  const int replicates = static_cast<int>(cfg.integer("pipeline.replicates"));

  // Which stages run, and checks before any work: every config exists and loads, --from and
  // --only name a stage of this pipeline.
  std::vector<config::Diagnostic> errors;
  auto active = [&](const char* stage) { return cfg.has(std::string(stage) + ".config"); };
  for (const std::string& flag : {opts.from_stage, opts.only_stage}) {
    if (flag.empty()) continue;
    bool known = false;
    for (const StageKind& k : kStages) known = known || (flag == k.name && active(k.name));
    if (!known) {
      std::string names;
      for (const StageKind& k : kStages)
        if (active(k.name)) names += (names.empty() ? "" : ", ") + std::string(k.name);
      errors.push_back(config::Diagnostic{opts.config_file.string(), 0, 0, "--from/--only",
                                          fmt::format("'{}' is not a stage of this pipeline (it has: {})", flag, names)});
    }
  }
  // The stage configs were validated with the pipeline's own (validate_pipeline_config).
  // --shard i/N: this share of the mix stage's replicates (r mod N = i) and nothing else, as
  // --only mix would run them; their inputs must exist. Each replicate is its own result file,
  // so a later run without --shard finds every share's replicates cached and carries on.
  std::optional<ShardSpec> shard;
  if (!opts.shard.empty()) {
    shard = parse_shard(opts.shard);
    if (!active("mix"))
      errors.push_back(config::Diagnostic{opts.config_file.string(), 0, 0, "--shard",
                                          "shares the mix stage's replicates, and this pipeline has no mix stage"});
    if (!opts.from_stage.empty() || (!opts.only_stage.empty() && opts.only_stage != "mix"))
      errors.push_back(config::Diagnostic{opts.config_file.string(), 0, 0, "--shard",
                                          "runs the mix stage's share alone: not with --from, nor --only another stage"});
  }
  if (!errors.empty()) throw config::InputError(errors);
  const std::string only = shard ? std::string("mix") : opts.only_stage;

  fs::create_directories(dir);
  std::map<std::string, std::vector<fs::path>> produced;  // stage -> result files
  std::vector<StageRun> runs;
  bool from_reached = opts.from_stage.empty();
  for (const StageKind& k : kStages) {
    if (!active(k.name)) continue;
    const Command* cmd = find_command(k.command);
    const fs::path stage_config = cfg.string(std::string(k.name) + ".config");
    std::vector<std::string> sets = cfg.strings(std::string(k.name) + ".set");
    // Links to the results of earlier stages.
    auto link = [&](const std::string& key, const char* from) {
      const auto it = produced.find(from);
      if (it != produced.end() && !it->second.empty()) sets.push_back(key + "=" + quoted(it->second.front()));
    };
    const std::string name = k.name;
    if (name == "impact" || name == "collisions" || name == "mix") {
      if (name == "impact" || cfg.boolean("pipeline.mixers_use_carrier_set")) link("carrier.set", "carriers");
      link("agglomerate.file", "agglomerate");
    }
    if (name == "fit" && produced.count("impact")) {
      std::string list;
      for (const auto& f : produced["impact"]) list += (list.empty() ? "" : ", ") + quoted(f);
      sets.push_back("inputs=[" + list + "]");
    }
    if (name == "collisions") sets.push_back("mixer.carrier_only=true");
    if (name == "pbm") {
      link("kernels.file", "fit");
      link("collision_stats.file", "collisions");
      // Like with like: the population balance starts from the blend the DEM replicates had when
      // their drive started (drug per carrier and drug per free cluster, pooled over replicates).
      if (produced.count("mix")) initial_state_from_mixers(produced["mix"], cmd, stage_config, sets);
      // The kernels' uncertainty carried through: the mean field once per parameter draw.
      if (const auto draws = cfg.integer("pipeline.band_draws"); draws > 0 && produced.count("fit"))
        sets.push_back("uncertainty.draws=" + std::to_string(draws));
      // The kinetic Monte Carlo twin runs at the DEM mixer's carrier count (a finite population).
      const auto kmc = cfg.integer("pipeline.kmc_replicates");
      if (kmc > 0) {
        sets.push_back("kmc.replicates=" + std::to_string(kmc));
        if (active("mix")) {
          const config::Config mix_cfg = config::load_config(find_command("mix")->schema(), cfg.string("mix.config"),
                                                             cfg.strings("mix.set"));
          sets.push_back("kmc.n_carriers=" + std::to_string(mix_cfg.integer("carrier.count")));
        }
      }
    }
    const int copies = name == "mix" ? replicates : 1;
    StageRun run;
    run.name = name;
    const auto ts = std::chrono::steady_clock::now();
    std::uint64_t stage_hash = fnv1a(name);
    for (int rep = 0; rep < copies; ++rep) {
      std::vector<std::string> these = sets;
      if (name == "mix") these.push_back("mixer.seed=" + std::to_string(rep + 1));
      // The resolved config after linking decides the hash (and so whether the stage reruns).
      const config::Schema schema = cmd->schema ? cmd->schema() : cmd->optional_schema();
      const config::Config stage_cfg = load_validated(*cmd, schema, stage_config, these);
      std::uint64_t h = fnv1a(stage_cfg.resolved_toml(), fnv1a(name));
      stage_hash = fnv1a(fmt::format("{:016x}", h), stage_hash);
      const fs::path out = dir / fmt::format("{}_{:016x}.h5", name, h);
      run.outputs.push_back(out);
      const bool forced = (!opts.from_stage.empty() && (from_reached || opts.from_stage == name)) ||
                          (opts.only_stage == name && !shard);
      if (opts.from_stage == name) from_reached = true;
      if (!only.empty() && only != name) {
        run.status = fs::exists(out) ? "cached" : "skipped";
        continue;
      }
      if (shard && rep % shard->count != shard->index) {
        if (run.status.empty()) run.status = "other shard";
        continue;
      }
      if (fs::exists(out) && !forced) {
        run.status = "cached";
        continue;
      }
      CommonOptions stage_opts = opts;
      stage_opts.config_file = stage_config;
      stage_opts.overrides = these;
      stage_opts.output = out;
      stage_opts.json = false;
      stage_opts.resume.clear();
      stage_opts.shard.clear();
      stage_opts.merge_inputs.clear();
      // A sweep stage killed in an earlier run left its journal beside its result (the same
      // resolved config, so the same name): it goes on from there.
      if (const fs::path journal = out.string() + ".ckpt"; cmd->sweep && fs::exists(journal) && !forced) {
        stage_opts.resume = journal;
        if (!opts.quiet) fmt::print("pipeline: stage {} resumes from {}\n", name, journal.string());
      }
      stage_opts.from_stage.clear();
      stage_opts.only_stage.clear();
      if (!opts.quiet) fmt::print("pipeline: stage {} ({}){}\n", name, k.command,
                                  copies > 1 ? fmt::format(", replicate {} of {}", rep + 1, copies) : "");
      const int code = cmd->schema ? cmd->run(stage_cfg, stage_opts) : cmd->run_without_config(stage_opts);
      if (code != 0) throw std::runtime_error(fmt::format("stage {} ended with exit code {}", name, code));
      run.status = "ran";
    }
    run.hash = fmt::format("{:016x}", stage_hash);
    run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - ts).count();
    produced[name] = run.outputs;
    runs.push_back(run);
  }

  // The last stage: the population balance against the DEM replicates (admix compare), when both
  // ran; its folder is keyed by the hashes of the files it reads.
  if (produced.count("pbm") && produced.count("mix") && only.empty()) {
    StageRun run;
    run.name = "compare";
    const auto ts = std::chrono::steady_clock::now();
    std::uint64_t h = fnv1a("compare");
    std::vector<std::string> args{"admix", "compare", produced["pbm"].front().string()};
    for (const auto& f : produced["mix"]) args.push_back(f.string());
    for (std::size_t k = 2; k < args.size(); ++k) h = fnv1a(fs::path(args[k]).filename().string(), h);
    const fs::path out = dir / fmt::format("compare_{:016x}", h);
    run.hash = fmt::format("{:016x}", h);
    run.outputs.push_back(out / "report.md");
    if (fs::exists(out / "report.md") && opts.from_stage.empty()) {
      run.status = "cached";
    } else {
      args.insert(args.end(), {"-o", out.string()});
      if (opts.quiet) args.push_back("--quiet");
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      if (!opts.quiet) fmt::print("pipeline: stage compare (compare)\n");
      const int code = run_cli(static_cast<int>(argv.size()), argv.data());
      if (code != 0) throw std::runtime_error(fmt::format("stage compare ended with exit code {}", code));
      run.status = "ran";
    }
    run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - ts).count();
    runs.push_back(run);
  }

  std::string text = fmt::format("pipeline {} in {}:\n", opts.config_file.string(), dir.string());
  std::string stages;
  for (const StageRun& r : runs) {
    text += fmt::format("  {:<12} {:<7} {:8.1f} s  {}{}\n", r.name, r.status, r.wall_s, r.outputs.front().string(),
                        r.outputs.size() > 1 ? fmt::format(" (+{} more)", r.outputs.size() - 1) : "");
    stages += (stages.empty() ? "" : ",") + r.name + ":" + r.status;
  }
  JsonLine json;
  json.add("stages", stages).add("directory", dir.string());
  for (const StageRun& r : runs) json.add(r.name + "_output", r.outputs.front().string());
  json.add("wall_s", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  emit(opts, json, text);
  return 0;
}

}  // namespace

Command make_pipeline_command() {
  Command c;
  c.name = "pipeline";
  c.help = "the micro-to-macro chain (carriers, agglomerate, impacts, fit, carrier-only mixer, PBM, DEM mixers) as "
           "cached stages";
  c.schema = pipeline_schema;
  c.run = run_pipeline_command;
  c.validate = validate_pipeline_config;
  c.shardable = true;
  return c;
}

}  // namespace admix::pipeline

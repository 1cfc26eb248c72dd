// SPDX-License-Identifier: MIT
// The one table of admix subcommands (one registry, no lists kept in sync by hand),
// and the command-line driver: common options, `admix run CONFIG` dispatch on the config's
// `job`, and the mapping of errors to exit codes.
#include "pipeline/commands/registry.hpp"

#include "pipeline/commands/mpi_ranks.hpp"
#include "pipeline/commands/sweep.hpp"
#include "pipeline/commands/validation.hpp"
#include "pipeline/config/config.hpp"
#include "pipeline/io/provenance.hpp"
#include "pipeline/io/temp_files.hpp"

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <unistd.h>

#include <filesystem>
#include <omp.h>

#include <cstdio>
#include <exception>
#include <iostream>
#include <memory>
#include <optional>

namespace admix::pipeline {

std::vector<Command> all_commands() {
  return {
      make_agglomerate_command(),
      make_carriers_command(),
      make_collide_command(),
      make_compare_command(),
      make_config_command(),
      make_dispersion_command(),
      make_export_vtk_command(),
      make_fit_command(),
      make_impact_command(),
      make_merge_command(),
      make_mix_command(),
      make_pipeline_command(),
      make_plan_command(),
      make_pbm_command(),
      make_plot_command(),
  };
}

const Command* find_command(const std::string& name) {
  static const std::vector<Command> commands = all_commands();
  for (const auto& c : commands)
    if (c.name == name) return &c;
  return nullptr;
}

const Command* command_for_job(const std::filesystem::path& config_file) {
  int job_line = 0;
  const std::string job = config::read_job(config_file, &job_line);
  const Command* cmd = nullptr;
  std::string jobs;
  for (const auto& c : all_commands()) {
    if (!c.schema && !c.optional_schema) continue;
    if (c.name == job) cmd = find_command(c.name);
    jobs += (jobs.empty() ? "" : ", ") + c.name;
  }
  if (!cmd)
    throw config::InputError(config::Diagnostic{config_file.string(), job_line, 1, "job",
                                                fmt::format("no subcommand runs job '{}' (jobs: {})", job, jobs)});
  return cmd;
}

// The result file must be writable before any work is done: a folder in its place, a missing
// parent folder or one without write permission is bad input (exit 2, nothing written), not a
// failure after the whole run.
void check_output_file(const std::filesystem::path& out) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(out, ec))
    throw std::invalid_argument(fmt::format("output {}: is a folder (-o and output.file name the result file)", out.string()));
  const fs::path parent = out.has_parent_path() ? out.parent_path() : fs::path(".");
  if (!fs::is_directory(parent, ec))
    throw std::invalid_argument(fmt::format("output {}: no such folder {}", out.string(), parent.string()));
  if (::access(parent.c_str(), W_OK | X_OK) != 0)
    throw std::invalid_argument(fmt::format("output {}: folder {} is not writable", out.string(), parent.string()));
}

namespace {

// Which common options a subcommand reads, so that none is offered and then ignored: a command
// that may take a config reads them all; one that never does (export-vtk, plot) reads neither
// --set nor --threads, and -o names its output folder; one with subcommands of its own (config)
// writes no result, and the subcommands that read --set declare it themselves.
struct Offered {
  bool set = true, output = true, threads = true;
  const char* output_help = "result file (default: the config's output.file)";
};

Offered offered_options(const Command& cmd, CLI::App& sub) {
  if (cmd.schema || cmd.optional_schema) return {};
  const bool has_subcommands = !sub.get_subcommands([](CLI::App*) { return true; }).empty();
  return {false, !has_subcommands && cmd.output_option, false, "output folder (default: beside the input file)"};
}

void add_common_options(CLI::App& sub, CommonOptions& opts, bool with_config, const Offered& offered = {}) {
  if (with_config) sub.add_option("CONFIG", opts.config_file, "TOML config file")->required()->check(CLI::ExistingFile);
  if (offered.set) sub.add_option("--set", opts.overrides, "override a config key: --set key.path=value (repeatable)");
  if (offered.output) sub.add_option("-o,--output", opts.output, offered.output_help);
  if (offered.threads) sub.add_option("--threads", opts.threads, "OpenMP threads (0: all cores)")->check(CLI::NonNegativeNumber);
  sub.add_flag("--json", opts.json, "print one JSON object with the headline figures as the last line of stdout");
  sub.add_flag("-q,--quiet", opts.quiet, "no progress output");
}

int report_input_error(const config::InputError& e) {
  for (const auto& d : e.diagnostics()) std::fprintf(stderr, "error: %s\n", d.to_string().c_str());
  std::fprintf(stderr, "admix: %zu input error%s; nothing was written\n", e.diagnostics().size(),
               e.diagnostics().size() == 1 ? "" : "s");
  return 2;
}

// Under mpirun only a sweep spreads over the ranks; any other command would run K times over
// one output.
void check_ranks(const Command& cmd) {
  if (mpi::active() && !cmd.sweep)
    throw std::invalid_argument(fmt::format("admix {} does not spread over MPI ranks (sweeps do: impact, dispersion); run "
                                            "it without mpirun",
                                            cmd.name));
}

int run_without_config(const Command& cmd, const CommonOptions& opts) {
  check_ranks(cmd);
  if (opts.threads > 0) omp_set_num_threads(opts.threads);
  return cmd.run_without_config(opts);
}

// A run that ends with a non-zero code keeps no by-product either.
int finish(int code) {
  if (code == 0) io::keep_byproducts();
  else io::discard_byproducts();
  return code;
}

int run_with_config(const Command& cmd, const CommonOptions& given) {
  check_ranks(cmd);
  CommonOptions opts = given;
  if (mpi::rank() > 0) opts.quiet = true;  // rank 0 reports for all
  if (opts.threads > 0) omp_set_num_threads(opts.threads);
  // A bad -o is listed in the same round as the config's problems.
  std::optional<config::Diagnostic> bad_output;
  // -o names a result file, except for a command whose result is a folder (the pipeline's
  // directory, which a rerun finds there).
  if (!opts.output.empty() && cmd.schema().find("output.file")) {
    try {
      check_output_file(opts.output);
    } catch (const std::invalid_argument& e) {
      bad_output = config::Diagnostic{"-o " + opts.output.string(), 0, 0, "", e.what()};
    }
  }
  config::Config cfg;
  try {
    cfg = load_validated(cmd, cmd.schema(), opts.config_file, opts.overrides);
  } catch (const config::InputError& e) {
    if (!bad_output) throw;
    std::vector<config::Diagnostic> all = e.diagnostics();
    all.push_back(*bad_output);
    throw config::InputError(std::move(all));
  }
  if (bad_output) throw std::invalid_argument(bad_output->message);
  if (cfg.has("output.file")) check_output_file(output_path(opts, cfg.string("output.file")));
  return cmd.run(cfg, opts);
}

}  // namespace

int run_cli(int argc, char** argv) {
  io::remove_temp_files_on_signal();
  CLI::App app{"admix: multi-scale simulator of adhesive mixing for dry powder inhalers.\n"
               "Every subcommand takes --help; configs are TOML with units (see `admix config schema`)."};
  app.set_version_flag("--version", io::library_versions());
  app.require_subcommand(1);

  CommonOptions opts;
  for (int i = 0; i < argc; ++i) opts.argv.emplace_back(argv[i]);

  // `admix run CONFIG`: the subcommand is the config's own `job`.
  CLI::App* run = app.add_subcommand("run", "run a config: the subcommand is the config's top-level `job`");
  add_common_options(*run, opts, true);
  run->add_option("--resume", opts.resume, "continue from a checkpoint (mix) or a sweep journal (impact, dispersion)")
      ->check(CLI::ExistingFile);
  run->add_option("--shard", opts.shard, "share i of N (i/N, 0 <= i < N): of a sweep (impact, dispersion), written as "
                                         "a shard file for `admix merge`, or of a pipeline's mixer replicates");
  run->add_option("--from", opts.from_stage, "job pipeline: rerun this stage and every stage after it");
  run->add_option("--only", opts.only_stage, "job pipeline: run this stage alone (its inputs must exist)");

  const std::vector<Command> commands = all_commands();
  std::vector<std::pair<CLI::App*, const Command*>> subs;
  for (const auto& cmd : commands) {
    CLI::App* sub = app.add_subcommand(cmd.name, cmd.help);
    if (cmd.extra_options) cmd.extra_options(*sub);
    add_common_options(*sub, opts, static_cast<bool>(cmd.schema), offered_options(cmd, *sub));
    if (cmd.name == "pipeline") {
      sub->add_option("--from", opts.from_stage, "rerun this stage and every stage after it");
      sub->add_option("--only", opts.only_stage, "run this stage alone (its inputs must exist)");
    }
    if (cmd.resumable)
      sub->add_option("--resume", opts.resume,
                      cmd.sweep ? "continue a killed sweep from its journal (<result>.ckpt): only the unfinished tasks run"
                                : "continue from a checkpoint written by an interrupted run")
          ->check(CLI::ExistingFile);
    if (cmd.sweep)
      sub->add_option("--shard", opts.shard, "run share i of N of the sweep (i/N, 0 <= i < N: the tasks k with k mod N = "
                                             "i) and write it as a shard file for `admix merge`");
    else if (cmd.shardable)
      sub->add_option("--shard", opts.shard, "run share i of N (i/N) of the mix stage's replicates (r mod N = i) alone; "
                                             "their inputs must exist");
    subs.emplace_back(sub, &cmd);
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }

  // A run's by-products (temp_files.hpp) are those of this command line only.
  io::keep_byproducts();
  try {
    if (!opts.shard.empty()) parse_shard(opts.shard);  // a malformed --shard is refused before any work
    mpi::start_if_launched();  // only under mpirun; a plain start never touches MPI
    if (run->parsed()) {
      const Command* cmd = command_for_job(opts.config_file);
      const std::string& job = cmd->name;
      if (!opts.resume.empty() && !cmd->resumable)
        throw std::invalid_argument(fmt::format("--resume: job '{}' writes no checkpoints", job));
      if (!opts.shard.empty() && !cmd->shardable)
        throw std::invalid_argument(fmt::format("--shard: job '{}' has no shares (sweeps: impact, dispersion; the "
                                                "pipeline's mixer replicates)",
                                                job));
      if ((!opts.from_stage.empty() || !opts.only_stage.empty()) && cmd->name != "pipeline")
        throw std::invalid_argument(fmt::format("--from and --only are for pipelines, not job '{}'", job));
      // A command whose config is optional (fit) reads opts.config_file itself.
      return finish(cmd->schema ? run_with_config(*cmd, opts) : run_without_config(*cmd, opts));
    }
    for (const auto& [sub, cmd] : subs) {
      if (!sub->parsed()) continue;
      return finish(cmd->schema ? run_with_config(*cmd, opts) : run_without_config(*cmd, opts));
    }
  } catch (const config::InputError& e) {
    io::discard_byproducts();
    // Bad input is found alike on every rank, before any collective call: rank 0 reports it.
    return mpi::rank() == 0 ? report_input_error(e) : 2;
  } catch (const std::invalid_argument& e) {
    io::discard_byproducts();
    if (mpi::rank() == 0) std::fprintf(stderr, "error: %s\nadmix: bad input; nothing was written\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    io::discard_byproducts();
    std::fprintf(stderr, "admix: run failed%s: %s\n", mpi::active() ? fmt::format(" on rank {}", mpi::rank()).c_str() : "",
                 e.what());
    mpi::abort_all(1);  // the other ranks may wait for this one's outcomes
    return 1;
  }
  return 0;
}

}  // namespace admix::pipeline

// SPDX-License-Identifier: MIT
// `admix config check FILE... [--set key=value]` and `admix config schema [JOB]`. Neither writes a
// file or runs threads, so `config` takes no -o or --threads; --set belongs to `check` alone.
#include "pipeline/commands/registry.hpp"
#include "pipeline/commands/validation.hpp"

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <cstdio>
#include <iostream>
#include <memory>

namespace admix::pipeline {
namespace {

struct ConfigArgs {
  std::vector<std::string> check_files;
  std::vector<std::string> overrides;  // check --set
  std::string schema_job;
  bool resolved = false;
  CLI::App* check = nullptr;
  CLI::App* schema = nullptr;
};

int check(const ConfigArgs& a, const CommonOptions& opts) {
  std::vector<config::Diagnostic> all;
  for (const auto& f : a.check_files) {
    try {
      const Command* cmd = command_for_job(f);
      const std::string& job = cmd->name;
      const auto& schema_of = cmd->schema ? cmd->schema : cmd->optional_schema;
      // The run's own validation (validation.hpp), so that check passes exactly what the run takes.
      const config::Config cfg = load_validated(*cmd, schema_of(), f, a.overrides);
      if (a.resolved) std::cout << "# " << f << " (resolved, SI)\n" << cfg.resolved_toml();
      else if (!opts.quiet) std::cout << f << ": ok (job " << job << ")\n";
    } catch (const config::InputError& e) {
      all.insert(all.end(), e.diagnostics().begin(), e.diagnostics().end());
    }
  }
  if (!all.empty()) throw config::InputError(std::move(all));
  return 0;
}

int schema(const ConfigArgs& a) {
  bool any = false;
  for (const auto& cmd : all_commands()) {
    const auto& schema_of = cmd.schema ? cmd.schema : cmd.optional_schema;
    if (!schema_of || (!a.schema_job.empty() && cmd.name != a.schema_job)) continue;
    std::cout << schema_of().describe() << "\n";
    any = true;
  }
  if (!any) throw config::InputError(config::Diagnostic{"admix config schema", 0, 0, "", fmt::format("no job named '{}'", a.schema_job)});
  return 0;
}

}  // namespace

Command make_config_command() {
  auto args = std::make_shared<ConfigArgs>();
  Command c;
  c.name = "config";
  c.help = "check config files against their schema, or print the schemas";
  c.extra_options = [args](CLI::App& app) {
    app.require_subcommand(1);
    args->check = app.add_subcommand("check", "check configs: every error with file:line:col, exit code 2 on any");
    args->check->add_option("FILE", args->check_files, "config files")->required()->check(CLI::ExistingFile);
    args->check->add_flag("--resolved", args->resolved, "print the resolved config (SI units, defaults filled)");
    args->check->add_option("--set", args->overrides,
                            "check with a key overridden, as a run would take it: --set key.path=value (repeatable)");
    args->schema = app.add_subcommand("schema", "print every key: type, unit, range, default, doc");
    args->schema->add_option("JOB", args->schema_job, "only this job's schema");
  };
  c.run_without_config = [args](const CommonOptions& opts) {
    if (args->check->parsed()) return check(*args, opts);
    return schema(*args);
  };
  return c;
}

}  // namespace admix::pipeline

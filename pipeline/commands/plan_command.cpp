// SPDX-License-Identifier: MIT
// `admix plan slurm CONFIG --shards N`: a submit script for a Slurm cluster that runs a sweep
// (impact, dispersion) as a job array of N shards (`admix run CONFIG --shard $SLURM_ARRAY_TASK_ID/N`,
// each resuming its own journal when the job is requeued) and then the merge job, held until
// every shard has succeeded (--dependency=afterok), which writes the sweep's result with
// `admix merge`. The config is checked (with --set) before the script is written; the script
// names this admix binary, the config and the working folder by absolute path, so it can be
// submitted from anywhere on the cluster's shared file system: `bash SCRIPT`.
#include "pipeline/commands/registry.hpp"

#include "pipeline/io/provenance.hpp"

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>

namespace admix::pipeline {
namespace {

namespace fs = std::filesystem;

struct PlanArgs {
  CLI::App* slurm = nullptr;
  fs::path config;
  int shards = 0;
  std::vector<std::string> overrides;
  fs::path script;
  fs::path shard_dir = "shards";
  std::string sbatch;
};

// A word for the shell, in single quotes.
std::string sh(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

int plan_slurm(const PlanArgs& a, const CommonOptions& opts) {
  const std::string job = config::read_job(a.config);
  const Command* cmd = find_command(job);
  if (!cmd || !cmd->sweep || !cmd->schema)
    throw std::invalid_argument(fmt::format("{}: job '{}' is not a sweep; `admix plan slurm` shards sweeps (jobs: impact, "
                                            "dispersion)",
                                            a.config.string(), job));
  if (a.shards < 1) throw std::invalid_argument("--shards: at least 1");
  const config::Config cfg = config::load_config(cmd->schema(), a.config, a.overrides);  // bad input: exit 2 now
  const fs::path work = fs::current_path();
  const fs::path result = fs::absolute(cfg.string("output.file"));
  check_output_file(result);
  const fs::path script = a.script.empty() ? fs::path(result.stem().string() + "_slurm.sh") : a.script;
  check_output_file(script);
  std::error_code ec;
  const fs::path exe = fs::canonical("/proc/self/exe", ec);
  const std::string admix = ec ? std::string("admix") : exe.string();
  const fs::path shard_dir = fs::absolute(a.shard_dir);
  const std::string stem = result.stem().string();
  const int n = a.shards;
  auto shard_file = [&](const std::string& index) {
    return sh((shard_dir / stem).string()) + "_shard_" + index + "_of_" + std::to_string(n) + ".h5";
  };
  std::string sets;
  for (const auto& o : a.overrides) sets += " --set " + sh(o);
  const std::string extra = a.sbatch.empty() ? "" : " " + a.sbatch;

  std::string s;
  s += "#!/usr/bin/env bash\n";
  s += fmt::format("# Written by `admix plan slurm {} --shards {}` ({}).\n", a.config.string(), n, io::git_commit());
  s += fmt::format("# The sweep of {} (admix {}) as a Slurm job array of {} shards, then `admix merge` into\n",
                   fs::absolute(a.config).string(), job, n);
  s += fmt::format("# {} once every shard has succeeded (afterok). Submit with: bash {}\n", result.string(), script.string());
  s += "# A requeued shard resumes from its journal (<shard>.ckpt); a shard that failed can be rerun alone\n";
  s += "# (sbatch --array=I on the same job text) and the merge submitted again.\n";
  s += "set -euo pipefail\n";
  s += "cd " + sh(work.string()) + "\n";
  s += "mkdir -p " + sh(shard_dir.string()) + "\n";
  s += fmt::format("array=$(sbatch --parsable --job-name={} --array=0-{} --output={}{} <<'ADMIX_SHARD'\n",
                   sh("admix-" + job + "-" + stem), n - 1, sh((shard_dir / "slurm-%A_%a.out").string()), extra);
  s += "#!/usr/bin/env bash\n";
  s += "set -euo pipefail\n";
  s += "i=${SLURM_ARRAY_TASK_ID}\n";
  s += "out=" + shard_file("${i}") + "\n";
  s += "resume=()\n";
  s += "if [ -f \"${out}.ckpt\" ]; then resume=(--resume \"${out}.ckpt\"); fi\n";
  s += fmt::format("exec {} run {}{} --shard \"${{i}}/{}\" -o \"${{out}}\" --threads \"${{SLURM_CPUS_PER_TASK:-0}}\" --quiet "
                   "\"${{resume[@]}}\"\n",
                   sh(admix), sh(fs::absolute(a.config).string()), sets, n);
  s += "ADMIX_SHARD\n";
  s += ")\n";
  s += "array=${array%%;*}  # --parsable prints jobid[;cluster]\n";
  s += fmt::format("merge=$(sbatch --parsable --job-name={} --dependency=afterok:${{array}} --output={}{} <<'ADMIX_MERGE'\n",
                   sh("admix-" + job + "-" + stem + "-merge"), sh((shard_dir / "slurm-merge-%j.out").string()), extra);
  s += "#!/usr/bin/env bash\n";
  s += "set -euo pipefail\n";
  s += fmt::format("exec {} merge {} {}\n", sh(admix), sh(result.string()), shard_file(fmt::format("{{0..{}}}", n - 1)));
  s += "ADMIX_MERGE\n";
  s += ")\n";
  s += fmt::format("echo \"submitted: shards ${{array}} (array 0-{}), merge ${{merge%%;*}} into {}\"\n", n - 1, result.string());

  const fs::path tmp = script.string() + ".tmp-" + std::to_string(::getpid());
  {
    std::ofstream f(tmp, std::ios::trunc);
    f << s;
    if (!f) throw std::runtime_error("cannot write " + tmp.string());
  }
  fs::permissions(tmp, fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec, fs::perm_options::add);
  fs::rename(tmp, script);
  JsonLine json;
  json.add("job", job).add("shards", n).add("script", script.string()).add("result", result.string());
  emit(opts, json,
       fmt::format("wrote {}: {} shards of {} as a Slurm job array, then the merge into {}; submit with `bash {}`",
                   script.string(), n, a.config.string(), result.string(), script.string()));
  return 0;
}

}  // namespace

Command make_plan_command() {
  auto args = std::make_shared<PlanArgs>();
  Command c;
  c.name = "plan";
  c.help = "plan a sweep for a cluster: `plan slurm CONFIG --shards N` writes a job-array script and the merge after it";
  c.extra_options = [args](CLI::App& app) {
    app.require_subcommand(1);
    args->slurm = app.add_subcommand("slurm", "a Slurm job array of N shards of a sweep, and the merge job after it (afterok)");
    args->slurm->add_option("CONFIG", args->config, "sweep config (job impact or dispersion)")->required()->check(CLI::ExistingFile);
    args->slurm->add_option("--shards", args->shards, "number of shards (array tasks)")->required()->check(CLI::PositiveNumber);
    args->slurm->add_option("--set", args->overrides, "override a config key in every shard: --set key.path=value (repeatable)");
    args->slurm->add_option("-o,--output", args->script, "the script (default: <result stem>_slurm.sh)");
    args->slurm->add_option("--shard-dir", args->shard_dir, "folder of the shard files and the Slurm logs (default: shards)");
    args->slurm->add_option("--sbatch", args->sbatch, "more sbatch options for both jobs, e.g. \"--partition=short --time=2:00:00\"");
  };
  c.run_without_config = [args](const CommonOptions& opts) { return plan_slurm(*args, opts); };
  return c;
}

}  // namespace admix::pipeline

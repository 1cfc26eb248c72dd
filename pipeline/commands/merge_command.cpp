// SPDX-License-Identifier: MIT
// `admix merge OUT SHARDS...`: the result of a sweep from its shards (`admix impact CONFIG
// --shard i/N`, `admix dispersion ... --shard i/N`; pipeline/commands/sweep.hpp). The shards must
// be of one command and one resolved config (the hash each stores; output.file aside), and of
// one count N, each index 0 ... N-1 exactly once; anything else is bad input (exit 2) naming the
// files. The sweep's command then runs on the config the shards stored, with every outcome taken
// from them (nothing is computed), so OUT equals the result of one uninterrupted run bit for bit,
// provenance timings and command line aside. Paths inside the config (agglomerate.file,
// carrier.set) are read as the shards' runs read them: run merge in the folder they ran in.
#include "pipeline/commands/registry.hpp"
#include "pipeline/commands/sweep.hpp"

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <map>
#include <memory>
#include <stdexcept>

namespace admix::pipeline {
namespace {

namespace fs = std::filesystem;

struct MergeArgs {
  fs::path out;
  std::vector<fs::path> shards;
};

int run_merge(const MergeArgs& a, const CommonOptions& opts) {
  std::vector<std::string> problems;
  std::vector<ShardHeader> headers;
  for (const fs::path& f : a.shards) {
    std::error_code ec;
    if (fs::equivalent(f, a.out, ec)) {
      problems.push_back(fmt::format("{}: is the output; merge writes OUT from the shards, never over one", f.string()));
      continue;
    }
    try {
      headers.push_back(read_shard_header(f));
    } catch (const std::invalid_argument& e) {
      problems.push_back(e.what());
    }
  }
  if (!headers.empty()) {
    // One sweep: the first shard's command, config and count; each differing shard is named.
    const ShardHeader& ref = headers.front();
    for (const ShardHeader& h : headers) {
      if (h.command != ref.command || h.hash != ref.hash || h.shard.count != ref.shard.count || h.tasks != ref.tasks)
        problems.push_back(fmt::format(
            "{} is a shard of `admix {}` on config {} (hash {}, {} shards), {} of `admix {}` on {} (hash {}, {} shards): "
            "not shards of one sweep",
            h.file.string(), h.command, h.config_source, h.hash, h.shard.count, ref.file.string(), ref.command,
            ref.config_source, ref.hash, ref.shard.count));
    }
    if (problems.empty()) {
      std::map<int, fs::path> seen;
      for (const ShardHeader& h : headers) {
        const auto [it, fresh] = seen.emplace(h.shard.index, h.file);
        if (!fresh)
          problems.push_back(fmt::format("shard {}/{} given twice: {} and {}", h.shard.index, h.shard.count,
                                         it->second.string(), h.file.string()));
      }
      std::vector<std::string> missing;
      for (int i = 0; i < ref.shard.count; ++i)
        if (!seen.count(i)) missing.push_back(fmt::format("{}/{}", i, ref.shard.count));
      if (!missing.empty())
        problems.push_back(fmt::format("missing shard{} {} of the sweep of {} (given: {} of {})", missing.size() == 1 ? "" : "s",
                                       fmt::join(missing, ", "), ref.config_source, seen.size(), ref.shard.count));
    }
  }
  if (!problems.empty()) throw std::invalid_argument(fmt::format("{}", fmt::join(problems, "\nerror: ")));

  const ShardHeader& ref = headers.front();
  const Command* cmd = find_command(ref.command);
  if (!cmd || !cmd->sweep || !cmd->schema)
    throw std::invalid_argument(fmt::format("{}: a shard of `admix {}`, which this build cannot merge", ref.file.string(), ref.command));
  check_output_file(a.out);
  const config::Config cfg = config::parse_config(cmd->schema(), ref.config_text, ref.config_source, ref.overrides);
  if (fmt::format("{:016x}", sweep_hash(cfg)) != ref.hash)
    throw std::invalid_argument(fmt::format("{}: its stored config no longer resolves to the config it ran (hash {}); merge "
                                            "with the admix version that wrote the shards",
                                            ref.file.string(), ref.hash));
  CommonOptions o = opts;
  o.config_file = ref.config_source;
  o.overrides = ref.overrides;
  o.output = a.out;
  o.merge_inputs = a.shards;
  o.shard.clear();
  o.resume.clear();
  return cmd->run(cfg, o);
}

}  // namespace

Command make_merge_command() {
  auto args = std::make_shared<MergeArgs>();
  Command c;
  c.name = "merge";
  c.help = "the result of a sweep (impact, dispersion) from its shards (--shard i/N), equal to one run's";
  c.output_option = false;
  c.extra_options = [args](CLI::App& app) {
    app.add_option("OUT", args->out, "result file (HDF5)")->required();
    app.add_option("SHARDS", args->shards, "the shard files, one per index 0 ... N-1, in any order")
        ->required()
        ->check(CLI::ExistingFile);
  };
  c.run_without_config = [args](const CommonOptions& opts) { return run_merge(*args, opts); };
  return c;
}

}  // namespace admix::pipeline

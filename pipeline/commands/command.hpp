// SPDX-License-Identifier: MIT
// What a subcommand is: a name, a schema for its config, and a run function on the resolved
// config. The registry (registry.cpp) gives every subcommand the same options:
//   CONFIG, --set key.path=value (repeatable), -o/--output, --threads, --json, --quiet.
#pragma once

#include "pipeline/config/config.hpp"

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace CLI {
class App;
}

namespace admix::pipeline {

struct CommonOptions {
  std::filesystem::path config_file;
  std::vector<std::string> overrides;  // --set
  std::filesystem::path output;        // -o; empty: the command's default (from the config)
  int threads = 0;                     // 0: OpenMP default
  bool json = false;                   // print one JSON object as the last stdout line
  bool quiet = false;
  std::vector<std::string> argv;       // the whole command line, for provenance
  std::filesystem::path resume;        // --resume: a checkpoint to continue from (resumable commands)
  std::string from_stage;              // --from: a pipeline reruns this stage and those after it
  std::string only_stage;              // --only: a pipeline runs this stage alone
  std::string shard;                   // --shard i/N: this share of a sweep (a shard file) or of the replicates
  std::vector<std::filesystem::path> merge_inputs;  // admix merge: the sweep's outcomes come from these shards
};

struct Command {
  std::string name;
  std::string help;
  // The config schema; nullptr for commands that take no config (they use `extra_options`).
  std::function<config::Schema()> schema;
  // Runs on the resolved config. Return the exit code. Throw config::InputError for bad input
  // located in the config (exit 2; use cfg.error(path, msg) to locate it), std::invalid_argument
  // for other bad input, e.g. from a stage library's validation (exit 2), and
  // std::runtime_error for a failed run (exit 1).
  std::function<int(const config::Config&, const CommonOptions&)> run;
  // Optional: every problem of the resolved config that needs no work (rules across keys,
  // conflicting keys, the input files it names, what the stage libraries refuse), located and
  // all collected (validation.hpp). `admix config check` and the run both call it, before any
  // work; the run then reads the config with the same readers.
  std::function<std::vector<config::Diagnostic>(const config::Config&)> validate;
  // Optional: extra command-line options/arguments, for commands whose input is not a config
  // (e.g. `admix fit A.h5 B.h5`). When set and `schema` is null, `run_without_config` is called.
  std::function<void(CLI::App&)> extra_options;
  std::function<int(const CommonOptions&)> run_without_config;
  // Optional: the schema of a config such a command may also take (e.g. `admix fit IMPACTS.h5
  // [CONFIG]`), so that `admix config check` and `admix config schema` know it.
  std::function<config::Schema()> optional_schema;
  // Takes --resume CHECKPOINT (a run that writes checkpoints and continues from one).
  bool resumable = false;
  // A sweep of independent tasks (sweep.hpp): takes --shard i/N, its shards merge with `admix
  // merge`, and under mpirun its ranks share the tasks.
  bool sweep = false;
  // Takes --shard i/N: sweeps, and the pipeline (its share of the mixer replicates).
  bool shardable = false;
  // Offers -o/--output (false: the command names its output otherwise, e.g. `admix merge OUT`).
  bool output_option = true;
};

// The one-line JSON object of --json: flat keys, numbers/strings/bools/number arrays.
class JsonLine {
 public:
  JsonLine& add(const std::string& key, double value);
  JsonLine& add(const std::string& key, std::int64_t value);
  JsonLine& add(const std::string& key, int value) { return add(key, static_cast<std::int64_t>(value)); }
  JsonLine& add(const std::string& key, bool value);
  JsonLine& add(const std::string& key, const std::string& value);
  JsonLine& add(const std::string& key, const char* value) { return add(key, std::string(value)); }
  JsonLine& add(const std::string& key, const std::vector<double>& values);
  std::string str() const;

 private:
  std::vector<std::pair<std::string, std::string>> fields_;
};

// Prints `line` as the last line of stdout when opts.json, else prints `summary` (human text).
void emit(const CommonOptions& opts, const JsonLine& line, const std::string& summary);

// FNV-1a, 64 bit, of `bytes`, continuing from `h` (a stable content hash: file hashes in the
// provenance, checkpoint and pipeline-stage keys).
std::uint64_t fnv1a(std::string_view bytes, std::uint64_t h = 0xCBF29CE484222325ull);

// The path of the command's result: opts.output if given, else `configured`.
std::filesystem::path output_path(const CommonOptions& opts, const std::filesystem::path& configured);

}  // namespace admix::pipeline

// SPDX-License-Identifier: MIT
// Where a sweep's tasks (the impacts of `admix impact`, the carriers of `admix dispersion`) are
// computed and where their outcomes go, decided once per run from the command line:
// - a plain run computes every task and writes the result;
// - --resume JOURNAL takes the tasks a killed run finished from its journal (io::SweepJournal)
//   and computes the rest; every run journals its tasks as they finish (<result>.ckpt);
// - --shard i/N computes the tasks k with k mod N = i and writes a shard file: its outcomes, bit
//   for bit, under /shard, with the provenance of the run (the config `admix merge` re-reads);
// - `admix merge OUT SHARDS...` runs the command with every outcome from the shards, computing none;
// - under mpirun the ranks share the tasks (k mod K = rank, within a shard) and rank 0 gathers
//   the outcomes and writes the one result.
// Tasks are seeded by their own index, so whoever computes a task gets the same bits, and a
// result assembled from journals, shards or ranks equals the uninterrupted run's (timings aside).
#pragma once

#include "pipeline/commands/command.hpp"
#include "pipeline/io/h5.hpp"
#include "pipeline/io/sweep_journal.hpp"

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace admix::pipeline {

struct ShardSpec {
  int index = 0;
  int count = 1;
};

// "i/N" with 0 <= i < N; throws std::invalid_argument naming --shard.
ShardSpec parse_shard(const std::string& text);

// FNV-1a of the resolved config with output.file left out: the shards of one sweep written to
// different files are still shards of one sweep.
std::uint64_t sweep_hash(const config::Config& cfg);

using Outcomes = std::map<std::int64_t, std::vector<std::uint8_t>>;

// The header of a shard file (written by SweepPlan::write_shard).
struct ShardHeader {
  std::filesystem::path file;
  std::string command;
  ShardSpec shard;
  std::int64_t tasks = 0;  // in the whole sweep
  std::string hash;        // sweep_hash, hexadecimal
  std::string config_text, config_source;
  std::vector<std::string> overrides;
};
// Throws std::invalid_argument naming the file when it is not a shard file.
ShardHeader read_shard_header(const std::filesystem::path& file);

class SweepPlan {
 public:
  SweepPlan(const config::Config& cfg, const CommonOptions& opts, std::string command, std::int64_t tasks,
            std::filesystem::path out);
  ~SweepPlan();

  // The tasks this process computes, ascending.
  const std::vector<int>& pending() const { return pending_; }
  // Tasks taken from a journal or from shards.
  std::int64_t known() const { return static_cast<std::int64_t>(known_.size()); }
  // Records a finished task: journalled at once (thread-safe).
  void finished(std::int64_t task, std::vector<std::uint8_t> outcome);
  // After the work: every outcome this process writes (rank 0: the sweep, or its shard, checked
  // complete); empty on the other ranks. Collective under MPI.
  Outcomes collect();
  // This process writes the result (false on MPI ranks other than 0).
  bool writes() const;
  // The result is a shard file.
  bool shard() const { return sharded_; }
  const ShardSpec& spec() const { return shard_; }
  // The shard's header and outcomes, under /shard.
  void write_shard(io::H5Writer& w, const Outcomes& outcomes) const;
  // Once the result is committed: removes the journal.
  void done();

 private:
  std::string command_;
  std::int64_t tasks_;
  ShardSpec shard_;
  std::uint64_t hash_;
  bool merging_ = false, sharded_ = false;
  std::vector<int> mine_, pending_;
  Outcomes known_, computed_;
  std::mutex mutex_;
  std::unique_ptr<io::SweepJournal> journal_;
};

}  // namespace admix::pipeline

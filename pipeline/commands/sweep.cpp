// SPDX-License-Identifier: MIT
// Sweep plans, shard files and their headers (sweep.hpp).
#include "pipeline/commands/sweep.hpp"

#include "pipeline/commands/mpi_ranks.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <charconv>
#include <sstream>
#include <stdexcept>

namespace admix::pipeline {
namespace {

constexpr const char* kShardLayout = "admix sweep shard";
constexpr std::int64_t kShardVersion = 1;

std::string hex(std::uint64_t h) { return fmt::format("{:016x}", h); }

}  // namespace

ShardSpec parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  ShardSpec s;
  auto number = [&](std::string_view v, int& out) {
    const auto r = std::from_chars(v.data(), v.data() + v.size(), out);
    return r.ec == std::errc() && r.ptr == v.data() + v.size() && !v.empty();
  };
  const std::string_view t(text);
  if (slash == std::string::npos || !number(t.substr(0, slash), s.index) || !number(t.substr(slash + 1), s.count) ||
      s.count < 1 || s.index < 0 || s.index >= s.count)
    throw std::invalid_argument(fmt::format("--shard {}: expected i/N with 0 <= i < N (e.g. 0/4 ... 3/4)", text));
  return s;
}

std::uint64_t sweep_hash(const config::Config& cfg) {
  toml::table t = toml::parse(cfg.resolved_toml());
  if (auto* out = t["output"].as_table()) out->erase("file");
  std::ostringstream os;
  os << t;
  return fnv1a(os.str(), fnv1a(cfg.job()));
}

ShardHeader read_shard_header(const std::filesystem::path& file) {
  const io::H5Reader r(file);  // throws invalid_argument for a missing, truncated or non-HDF5 file
  if (!r.exists("/shard") || !r.has_attribute("/shard", "layout") || r.attribute_string("/shard", "layout") != kShardLayout)
    throw std::invalid_argument(fmt::format("{}: not a shard file (no /shard group; write shards with --shard i/N)", file.string()));
  if (r.attribute_int("/shard", "version") != kShardVersion)
    throw std::invalid_argument(fmt::format("{}: shard layout version {}; this build reads version {}", file.string(),
                                            r.attribute_int("/shard", "version"), kShardVersion));
  ShardHeader h;
  h.file = file;
  h.command = r.attribute_string("/shard", "command");
  h.shard.index = static_cast<int>(r.attribute_int("/shard", "index"));
  h.shard.count = static_cast<int>(r.attribute_int("/shard", "count"));
  h.tasks = r.attribute_int("/shard", "tasks");
  h.hash = r.attribute_string("/shard", "config_hash");
  h.config_text = r.read_string("/parameters/config_verbatim");
  h.config_source = r.attribute_string("/parameters", "config_file");
  if (r.exists("/parameters/overrides")) h.overrides = r.read_strings("/parameters/overrides");
  return h;
}

SweepPlan::SweepPlan(const config::Config& cfg, const CommonOptions& opts, std::string command, std::int64_t tasks,
                     std::filesystem::path out)
    : command_(std::move(command)), tasks_(tasks), hash_(sweep_hash(cfg)) {
  sharded_ = !opts.shard.empty();
  if (sharded_) shard_ = parse_shard(opts.shard);
  merging_ = !opts.merge_inputs.empty();
  if (merging_) {
    // `admix merge` checked the set (one sweep, every shard once); here the outcomes are read.
    for (const auto& f : opts.merge_inputs) {
      const io::H5Reader r(f);
      if (r.attribute_string("/shard", "config_hash") != hex(hash_))
        throw std::invalid_argument(fmt::format("{}: a shard of another config", f.string()));
      const auto task = r.read_ints("/shard/task");
      const auto off = r.read_ints("/shard/outcome_offsets");
      const auto bytes = r.read_bytes("/shard/outcomes");
      if (off.size() != task.size() + 1 || off.front() != 0 || static_cast<std::size_t>(off.back()) != bytes.size())
        throw std::invalid_argument(fmt::format("{}: /shard/outcome_offsets do not index /shard/outcomes", f.string()));
      for (std::size_t j = 0; j < task.size(); ++j) {
        if (off[j + 1] < off[j] || task[j] < 0 || task[j] >= tasks_)
          throw std::invalid_argument(fmt::format("{}: corrupt shard table at row {}", f.string(), j));
        known_[task[j]].assign(bytes.begin() + off[j], bytes.begin() + off[j + 1]);
      }
    }
    return;
  }
  // This process's share: the shard's tasks, and of those this rank's.
  std::vector<int> in_shard;
  for (std::int64_t k = 0; k < tasks_; ++k)
    if (k % shard_.count == shard_.index) in_shard.push_back(static_cast<int>(k));
  for (std::size_t j = 0; j < in_shard.size(); ++j)
    if (static_cast<int>(j % static_cast<std::size_t>(mpi::size())) == mpi::rank()) mine_.push_back(in_shard[j]);
  const std::uint64_t share =
      fnv1a(fmt::format("{} shard {}/{} rank {}/{}", command_, shard_.index, shard_.count, mpi::rank(), mpi::size()), hash_);
  const std::filesystem::path journal =
      std::filesystem::path(out.string() + ".ckpt" + (mpi::active() ? fmt::format(".rank{}", mpi::rank()) : ""));
  if (!opts.resume.empty()) {
    if (mpi::active()) throw std::invalid_argument("--resume: not under mpirun (resume a sweep as one process or as shards)");
    journal_ = std::make_unique<io::SweepJournal>(opts.resume, command_, share, tasks_, known_);
  } else if (!mpi::active()) {
    journal_ = std::make_unique<io::SweepJournal>(journal, command_, share, tasks_);
  }
  for (const int k : mine_)
    if (!known_.count(k)) pending_.push_back(k);
}

SweepPlan::~SweepPlan() = default;

void SweepPlan::finished(std::int64_t task, std::vector<std::uint8_t> outcome) {
  if (journal_) journal_->append(task, outcome);
  const std::lock_guard<std::mutex> lock(mutex_);
  computed_[task] = std::move(outcome);
}

Outcomes SweepPlan::collect() {
  Outcomes mine = std::move(known_);
  for (auto& [k, v] : computed_) mine[k] = std::move(v);
  computed_.clear();
  if (!merging_ && mpi::active()) mine = mpi::gather(mine);
  if (!writes()) return {};
  std::vector<std::int64_t> missing;
  for (std::int64_t k = 0; k < tasks_; ++k)
    if ((merging_ || k % shard_.count == shard_.index) && !mine.count(k)) missing.push_back(k);
  if (!missing.empty())
    throw std::runtime_error(fmt::format("sweep: {} of its tasks have no outcome (first: {})", missing.size(), missing.front()));
  return mine;
}

bool SweepPlan::writes() const { return merging_ || mpi::rank() == 0; }

void SweepPlan::write_shard(io::H5Writer& w, const Outcomes& outcomes) const {
  w.group("/shard");
  w.attribute("/shard", "layout", std::string(kShardLayout));
  w.attribute("/shard", "version", kShardVersion);
  w.attribute("/shard", "command", command_);
  w.attribute("/shard", "index", static_cast<std::int64_t>(shard_.index));
  w.attribute("/shard", "count", static_cast<std::int64_t>(shard_.count));
  w.attribute("/shard", "tasks", tasks_);
  w.attribute("/shard", "config_hash", hex(hash_));
  w.attribute("/shard", "meaning",
              std::string("tasks k with k mod count = index of one sweep; `admix merge OUT SHARDS...` writes the "
                          "sweep's result from every shard"));
  std::vector<std::int64_t> task, off{0};
  std::vector<std::uint8_t> bytes;
  for (const auto& [k, v] : outcomes) {
    task.push_back(k);
    bytes.insert(bytes.end(), v.begin(), v.end());
    off.push_back(static_cast<std::int64_t>(bytes.size()));
  }
  w.write("/shard/task", task);
  w.write("/shard/outcome_offsets", off);
  w.write_bytes("/shard/outcomes", bytes);
}

void SweepPlan::done() {
  if (journal_) journal_->remove();
}

}  // namespace admix::pipeline

// SPDX-License-Identifier: MIT
// One validation for `admix config check` and the run. A command's `validate` (command.hpp)
// collects every problem of a resolved config that needs no work: rules across keys, conflicting
// keys, the input files the config names (missing, truncated, not HDF5, of the wrong kind) and
// what the stage libraries refuse, each located at its key. Both `config check` and the run call
// load_validated, so they report the same problems, all in one round, before anything runs.
#pragma once

#include "pipeline/commands/command.hpp"

#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace admix::pipeline {

// Located problems of one config. A check that throws (a stage library's std::invalid_argument,
// a reader's config::InputError) is caught and kept, so that one bad item does not hide the next.
class Checks {
 public:
  explicit Checks(const config::Config& cfg) : cfg_(cfg) {}
  const config::Config& config() const { return cfg_; }

  // A problem at `key` (where it is written; a defaulted key at its table).
  void fail(std::string_view key, std::string message) { list_.push_back(cfg_.error(key, std::move(message))); }
  void add(const std::vector<config::Diagnostic>& d) { list_.insert(list_.end(), d.begin(), d.end()); }
  // Runs f(): a config::InputError it throws is kept as it is, any other exception is a problem
  // located at `key` (a check does no work, so whatever fails in it, e.g. reading a file of the
  // wrong kind, is the input's). False when f threw.
  template <class F>
  bool guard(std::string_view key, F&& f) {
    try {
      f();
      return true;
    } catch (const config::InputError& e) {
      add(e.diagnostics());
    } catch (const std::exception& e) {
      fail(key, e.what());
    }
    return false;
  }
  bool ok() const { return list_.empty(); }
  std::size_t size() const { return list_.size(); }
  // Throws config::InputError with every problem, if there is one.
  void raise() const {
    if (!list_.empty()) throw config::InputError(list_);
  }
  const std::vector<config::Diagnostic>& diagnostics() const { return list_; }

 private:
  const config::Config& cfg_;
  std::vector<config::Diagnostic> list_;
};

// Loads `file` against `schema` with the overrides and runs cmd.validate on it: every problem of
// both in one config::InputError (a key the schema refused is not reported again by the checks),
// else the resolved config.
config::Config load_validated(const Command& cmd, const config::Schema& schema, const std::filesystem::path& file,
                              const std::vector<std::string>& overrides);
// The same for a config resolved from text (a command whose config is optional: its defaults).
config::Config validated(const Command& cmd, config::Loaded loaded);

}  // namespace admix::pipeline

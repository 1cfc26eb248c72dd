// SPDX-License-Identifier: MIT
// A config file checked against its schema and resolved to SI with defaults filled.
// Errors (unknown keys, wrong types, bad units, out-of-range values, missing keys, TOML syntax)
// are all collected and thrown together as InputError.
#pragma once

#include "pipeline/config/diagnostic.hpp"
#include "pipeline/config/schema.hpp"

#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace admix::pipeline::config {

struct Location {
  std::string file;
  int line = 0;
  int column = 0;
};

struct Loaded;

class Config {
 public:
  double real(std::string_view path) const;
  std::int64_t integer(std::string_view path) const;
  bool boolean(std::string_view path) const;
  const std::string& string(std::string_view path) const;
  const std::vector<double>& reals(std::string_view path) const;
  const std::vector<std::int64_t>& integers(std::string_view path) const;
  const std::vector<std::string>& strings(std::string_view path) const;
  bool has(std::string_view path) const;

  // Names of the tables directly below prefix, in file order ("species" -> {"drug", "carrier"}).
  std::vector<std::string> tables(std::string_view prefix) const;
  // Number of entries of an array of tables ("walls" -> 2).
  std::size_t array_size(std::string_view prefix) const;

  // An error located at the key (where it is written, even with a bad value; a defaulted key at
  // its table, else at the file).
  Diagnostic error(std::string_view path, std::string message) const;
  Location where(std::string_view path) const;
  // The key (or table) is written in the file or set by --set, not defaulted.
  bool given(std::string_view path) const;
  // The key (or table) is written in the file itself.
  bool in_file(std::string_view path) const;
  // The keys given (in the file or by --set) below a table ("agglomerate" ->
  // "agglomerate.n_primaries", ...), in name order.
  std::vector<std::string> given_below(std::string_view table) const;

  // The resolved config as TOML: SI values, defaults filled, keys sorted.
  std::string resolved_toml() const;
  const std::string& source_text() const { return source_text_; }
  const std::string& source_path() const { return source_path_; }
  const std::string& job() const { return job_; }
  const std::vector<std::string>& overrides() const { return overrides_; }

 private:
  friend Loaded parse_config_collect(const Schema&, std::string_view, const std::string&,
                                    const std::vector<std::string>&);
  const Value& get(std::string_view path) const;
  std::map<std::string, Value, std::less<>> values_;
  std::map<std::string, Location, std::less<>> locations_;
  std::map<std::string, Location, std::less<>> written_;  // every key and table of the file, valid or not
  std::vector<std::string> table_order_;  // concrete table paths in file order
  std::string source_text_, source_path_, job_;
  std::vector<std::string> overrides_;
};

// A config resolved as far as its errors allow: a key with a bad value takes its default (if it
// has one), so that the checks of the resolved config (Command::validate) can run in the same
// round; `errors` holds every problem of the schema check.
struct Loaded {
  Config config;
  std::vector<Diagnostic> errors;
};
// Throws InputError only when nothing resolves: an unreadable file, a TOML syntax error, an empty
// config.
Loaded parse_config_collect(const Schema& schema, std::string_view text, const std::string& source_name,
                            const std::vector<std::string>& overrides = {});
Loaded load_config_collect(const Schema& schema, const std::filesystem::path& file,
                           const std::vector<std::string>& overrides = {});

// Parses TOML text. `overrides` are "key.path=value" strings (value in TOML syntax, or a bare
// string such as 5um). Throws InputError with every problem found.
Config parse_config(const Schema& schema, std::string_view text, const std::string& source_name,
                    const std::vector<std::string>& overrides = {});
Config load_config(const Schema& schema, const std::filesystem::path& file,
                   const std::vector<std::string>& overrides = {});

// The top-level `job` of a config file (for `admix run` and `admix config check`).
std::string read_job(const std::filesystem::path& file, int* line = nullptr);  // line: where job is set

}  // namespace admix::pipeline::config

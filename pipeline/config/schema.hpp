// SPDX-License-Identifier: MIT
// The schema of a config: every key with its type, SI unit, range, default and a one-line doc
// (docs/results.md). Only keys in the schema are accepted.
#pragma once

#include <cstdint>
#include <cstddef>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace admix::pipeline::config {

enum class Type { Real, Integer, Boolean, String, RealList, IntegerList, StringList };

using Value = std::variant<double, std::int64_t, bool, std::string, std::vector<double>,
                           std::vector<std::int64_t>, std::vector<std::string>>;

struct Key {
  // Dotted path. A segment "*" matches any table name ("species.*.radius"); "[]" matches any
  // index of an array of tables ("walls.[].kind").
  std::string path;
  Type type = Type::Real;
  std::string unit;  // SI unit the value is stored in ("" dimensionless); Real and RealList only
  std::optional<Value> default_value;
  bool optional = false;  // may be absent without a default
  std::optional<double> min, max;  // applied to every number (Real, Integer and their lists)
  bool min_exclusive = false;
  bool max_exclusive = false;
  std::vector<std::string> choices;  // allowed strings (String, StringList)
  std::string doc;
  // Lists: at least this many entries; a multiple of `item_group` entries (3: x, y, z triples);
  // strictly increasing numbers (a time or edge sequence).
  std::size_t min_items = 0;
  std::size_t item_group = 0;
  bool increasing = false;
};

// Integer keys are read into int fields: one without a max is bounded by kIntegerMax (checked as
// a 64-bit value before any narrowing), except a seed (leaf "seed"), which takes any 64-bit value
// from its min.
inline constexpr std::int64_t kIntegerMax = 2147483647;

class Schema {
 public:
  explicit Schema(std::string job) : job_(std::move(job)) {}
  Schema& add(Key key);
  // Adds every key of `other` under `prefix` ("" for the same level).
  Schema& include(const Schema& other, const std::string& prefix = "");

  const std::string& job() const { return job_; }
  const std::vector<Key>& keys() const { return keys_; }
  // The key whose pattern matches a concrete path ("species.drug.radius"), or nullptr.
  const Key* find(const std::string& concrete_path) const;
  // True when some key lies below this concrete table path.
  bool has_table(const std::string& concrete_path) const;

  // A human-readable listing (for `admix config schema`).
  std::string describe() const;

 private:
  std::string job_;
  std::vector<Key> keys_;
};

std::string type_name(Type t);
std::string value_to_string(const Value& v);

// True when pattern ("species.*.radius", "walls.[].kind") matches the concrete dotted path
// ("species.drug.radius", "walls.0.kind"). `prefix_only`: the path may stop early.
bool path_matches(const std::string& pattern, const std::string& path, bool prefix_only = false);

}  // namespace admix::pipeline::config

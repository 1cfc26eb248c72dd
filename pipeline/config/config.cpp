// SPDX-License-Identifier: MIT
// Config loading (toml++ 3.3): walk the TOML tree against the schema, convert every value to SI,
// fill defaults, and collect every problem with its file:line:col before reporting.
#include "pipeline/config/config.hpp"

#include "pipeline/config/units.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>

namespace admix::pipeline::config {
namespace {

std::string join(const std::string& a, const std::string& b) { return a.empty() ? b : a + "." + b; }

std::string parent_of(const std::string& path) {
  const auto dot = path.rfind('.');
  return dot == std::string::npos ? std::string() : path.substr(0, dot);
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

class Loader {
 public:
  Loader(const Schema& schema, std::string source) : schema_(schema), source_(std::move(source)) {}

  std::vector<Diagnostic> errors;
  std::map<std::string, Value, std::less<>> values;
  std::map<std::string, Location, std::less<>> locations;
  std::vector<std::string> tables;
  std::set<std::string> seen;
  std::map<std::string, Location> key_locations;  // where each key itself is written  // keys present in the input, valid or not (no "missing" error for them)

  void walk_table(const toml::table& t, const std::string& path) {
    if (!path.empty()) tables.push_back(path);
    // toml++ keeps keys sorted; visit them in file order so errors read top to bottom.
    std::vector<std::pair<std::string, const toml::node*>> children;
    for (auto&& [k, v] : t) {
      children.emplace_back(std::string(k.str()), &v);
      const auto& b = k.source().begin;
      key_locations[join(path, std::string(k.str()))] = {source_, static_cast<int>(b.line), static_cast<int>(b.column)};
    }
    std::stable_sort(children.begin(), children.end(), [](const auto& a, const auto& b) {
      const auto& sa = a.second->source().begin;
      const auto& sb = b.second->source().begin;
      return sa.line != sb.line ? sa.line < sb.line : sa.column < sb.column;
    });
    for (const auto& [name, node] : children) visit(*node, join(path, name));
  }

  void visit(const toml::node& n, const std::string& path) {
    const Key* key = schema_.find(path);
    if (n.is_table() && !key) {
      if (schema_.has_table(path)) return walk_table(*n.as_table(), path);
      return unknown(n, path);
    }
    if (n.is_array_of_tables() && !key && schema_.has_table(path + ".0")) {
      const auto& arr = *n.as_array();
      tables.push_back(path);
      for (std::size_t i = 0; i < arr.size(); ++i) walk_table(*arr[i].as_table(), path + "." + std::to_string(i));
      return;
    }
    if (!key) return unknown(n, path);
    store(*key, n, path, location_of(n));
  }

  Location location_of(const toml::node& n) const {
    if (override_location) return *override_location;
    const auto& b = n.source().begin;
    return {source_, static_cast<int>(b.line), static_cast<int>(b.column)};
  }

  // While a --set value is stored: every node of it (list elements included) is located at that
  // --set, not at line 1 of the one-line document it was parsed from.
  std::optional<Location> override_location;

  void store(const Key& key, const toml::node& n, const std::string& path, const Location& loc) {
    const std::size_t before = errors.size();
    seen.insert(path);
    Value v = convert(key, n, path, loc);
    if (errors.size() != before) return;
    values[path] = std::move(v);
    locations[path] = loc;
    const std::string parent = parent_of(path);
    if (!parent.empty() && std::find(tables.begin(), tables.end(), parent) == tables.end()) tables.push_back(parent);
  }

  void add_error(const Location& loc, const std::string& path, std::string msg) {
    errors.push_back({loc.file, loc.line, loc.column, path, std::move(msg)});
  }

 private:
  void unknown(const toml::node& n, const std::string& path) {
    // Suggest the closest known key at the same level.
    std::string best;
    std::size_t best_d = 4;
    const std::string parent = parent_of(path);
    const std::string leaf = path.substr(parent.empty() ? 0 : parent.size() + 1);
    for (const auto& k : schema_.keys()) {
      if (!path_matches(parent_of(k.path), parent) && !(parent.empty() && parent_of(k.path).empty())) continue;
      const std::string kleaf = k.path.substr(parent_of(k.path).empty() ? 0 : parent_of(k.path).size() + 1);
      const std::size_t d = edit_distance(leaf, kleaf);
      if (d < best_d) best_d = d, best = kleaf;
    }
    const auto kl = key_locations.find(path);
    add_error(kl != key_locations.end() ? kl->second : location_of(n), path,
              best.empty() ? "unknown key" : fmt::format("unknown key (did you mean '{}'?)", best));
  }

  bool in_range(const Key& key, double x, const std::string& path, const Location& loc) {
    auto fail = [&](const char* rel, double bound) {
      add_error(loc, path, fmt::format("value {:g}{} must be {} {:g}{}", x, key.unit.empty() ? "" : " " + key.unit,
                                       rel, bound, key.unit.empty() ? "" : " " + key.unit));
      return false;
    };
    if (!std::isfinite(x)) {
      add_error(loc, path, "value is not finite");
      return false;
    }
    if (key.min && (key.min_exclusive ? !(x > *key.min) : !(x >= *key.min))) return fail(key.min_exclusive ? ">" : ">=", *key.min);
    if (key.max && (key.max_exclusive ? !(x < *key.max) : !(x <= *key.max))) return fail(key.max_exclusive ? "<" : "<=", *key.max);
    return true;
  }

  bool real_of(const Key& key, const toml::node& n, const std::string& path, const Location& loc, double& out) {
    if (n.is_floating_point()) out = n.as_floating_point()->get();
    else if (n.is_integer()) out = static_cast<double>(n.as_integer()->get());
    else if (n.is_string()) {
      try {
        out = parse_quantity(n.as_string()->get(), key.unit);
      } catch (const std::invalid_argument& e) {
        add_error(loc, path, std::string("bad quantity: ") + e.what());
        return false;
      }
    } else {
      add_error(loc, path, fmt::format("expected a {}{}, got {}", type_name(Type::Real),
                                       key.unit.empty() ? "" : " (number in " + key.unit + " or a string with units)",
                                       node_kind(n)));
      return false;
    }
    return in_range(key, out, path, loc);
  }

  // The range is checked on the 64-bit value, before any stage narrows it to an int: 4294967316
  // is refused, not read as 20.
  bool integer_of(const Key& key, const toml::node& n, const std::string& path, const Location& loc, std::int64_t& out) {
    if (!n.is_integer()) {
      const bool whole = n.is_floating_point() && std::isfinite(n.as_floating_point()->get()) &&
                         std::floor(n.as_floating_point()->get()) == n.as_floating_point()->get();
      add_error(loc, path, fmt::format("expected an integer, got {}{}", node_kind(n),
                                       whole ? fmt::format(" ({:g}: write it without a decimal point or exponent)",
                                                           n.as_floating_point()->get())
                                             : ""));
      return false;
    }
    out = n.as_integer()->get();
    // Bounds as 64-bit integers (a double bound beyond the int64 range is no bound).
    auto bound = [](double b, std::int64_t& v) {
      if (!(std::abs(b) < 9.2e18)) return false;
      v = static_cast<std::int64_t>(b);
      return true;
    };
    std::int64_t lo = 0, hi = 0;
    if (key.min && bound(*key.min, lo) && (key.min_exclusive ? !(out > lo) : !(out >= lo))) {
      add_error(loc, path, fmt::format("value {} must be {} {}", out, key.min_exclusive ? ">" : ">=", lo));
      return false;
    }
    if (key.max && bound(*key.max, hi) && (key.max_exclusive ? !(out < hi) : !(out <= hi))) {
      add_error(loc, path, fmt::format("value {} must be {} {}", out, key.max_exclusive ? "<" : "<=", hi));
      return false;
    }
    return true;
  }

  // The list rules of the key: how many entries, in what order.
  template <class T>
  void check_list(const Key& key, const std::vector<T>& v, std::size_t given, const std::string& path, const Location& loc) {
    if (v.size() != given) return;  // an entry is wrong already
    if (v.size() < key.min_items)
      add_error(loc, path, fmt::format("needs at least {} entr{}, got {}", key.min_items, key.min_items == 1 ? "y" : "ies", v.size()));
    else if (key.item_group > 1 && v.size() % key.item_group != 0)
      add_error(loc, path, fmt::format("needs groups of {} numbers, got {}", key.item_group, v.size()));
    if constexpr (!std::is_same_v<T, std::string>) {
      if (key.increasing)
        for (std::size_t i = 1; i < v.size(); ++i)
          if (!(v[i] > v[i - 1])) {
            add_error(loc, path, fmt::format("entries must increase: entry {} ({}) is not above entry {} ({})", i + 1,
                                             fmt::format("{:g}", static_cast<double>(v[i])), i,
                                             fmt::format("{:g}", static_cast<double>(v[i - 1]))));
            break;
          }
    }
  }

  static std::size_t entries(const toml::node& n) { return n.is_array() ? n.as_array()->size() : 1; }

  bool string_of(const Key& key, const toml::node& n, const std::string& path, const Location& loc, std::string& out) {
    if (!n.is_string()) {
      add_error(loc, path, fmt::format("expected a string, got {}", node_kind(n)));
      return false;
    }
    out = n.as_string()->get();
    if (!key.choices.empty() && std::find(key.choices.begin(), key.choices.end(), out) == key.choices.end()) {
      add_error(loc, path, fmt::format("'{}' is not one of {}", out, fmt::join(key.choices, ", ")));
      return false;
    }
    return true;
  }

  static std::string node_kind(const toml::node& n) {
    switch (n.type()) {
      case toml::node_type::table: return "a table";
      case toml::node_type::array: return "an array";
      case toml::node_type::string: return "a string";
      case toml::node_type::integer: return "an integer";
      case toml::node_type::floating_point: return "a float";
      case toml::node_type::boolean: return "a boolean";
      default: return "a date/time";
    }
  }

  template <class T, class F>
  std::vector<T> list_of(const toml::node& n, const Location& loc, F&& one) {
    std::vector<T> out;
    if (!n.is_array()) {  // a scalar stands for a one-element list
      T x{};
      if (one(n, loc, x)) out.push_back(x);
      return out;
    }
    for (const auto& e : *n.as_array()) {
      T x{};
      if (one(e, location_of(e), x)) out.push_back(x);
    }
    return out;
  }

  Value convert(const Key& key, const toml::node& n, const std::string& path, const Location& loc) {
    switch (key.type) {
      case Type::Real: {
        double x = 0;
        real_of(key, n, path, loc, x);
        return x;
      }
      case Type::Integer: {
        std::int64_t x = 0;
        integer_of(key, n, path, loc, x);
        return x;
      }
      case Type::Boolean:
        if (!n.is_boolean()) {
          add_error(loc, path, fmt::format("expected true or false, got {}", node_kind(n)));
          return false;
        }
        return n.as_boolean()->get();
      case Type::String: {
        std::string s;
        string_of(key, n, path, loc, s);
        return s;
      }
      case Type::RealList: {
        auto v = list_of<double>(n, loc, [&](const toml::node& e, const Location& l, double& x) { return real_of(key, e, path, l, x); });
        check_list(key, v, entries(n), path, loc);
        return v;
      }
      case Type::IntegerList: {
        auto v = list_of<std::int64_t>(n, loc, [&](const toml::node& e, const Location& l, std::int64_t& x) { return integer_of(key, e, path, l, x); });
        check_list(key, v, entries(n), path, loc);
        return v;
      }
      case Type::StringList: {
        auto v = list_of<std::string>(n, loc, [&](const toml::node& e, const Location& l, std::string& x) { return string_of(key, e, path, l, x); });
        check_list(key, v, entries(n), path, loc);
        return v;
      }
    }
    return 0.0;
  }

  const Schema& schema_;
  std::string source_;
};

// Expands a key pattern's parent table to the concrete tables present ("species.*" -> the
// species the file defines). A parent without wildcards always exists (defaults fill it).
std::vector<std::string> concrete_parents(const std::string& pattern, const std::vector<std::string>& tables) {
  const std::string parent = parent_of(pattern);
  if (parent.find('*') == std::string::npos && parent.find("[]") == std::string::npos) return {parent};
  std::vector<std::string> out;
  for (const auto& t : tables)
    if (path_matches(parent, t) && std::find(out.begin(), out.end(), t) == out.end()) out.push_back(t);
  return out;
}

void insert_value(toml::table& root, const std::string& path, const Value& v) {
  std::vector<std::string> seg;
  std::string cur;
  for (char c : path) {
    if (c == '.') seg.push_back(cur), cur.clear();
    else cur += c;
  }
  seg.push_back(cur);
  auto is_index = [](const std::string& s) { return !s.empty() && std::all_of(s.begin(), s.end(), ::isdigit); };
  toml::table* t = &root;
  for (std::size_t i = 0; i + 1 < seg.size(); ++i) {
    if (i + 2 < seg.size() + 1 && is_index(seg[i + 1]) && i + 2 < seg.size()) {
      if (!t->contains(seg[i])) t->insert(seg[i], toml::array{});
      auto* arr = (*t)[seg[i]].as_array();
      const std::size_t idx = std::stoul(seg[i + 1]);
      while (arr->size() <= idx) arr->push_back(toml::table{});
      t = (*arr)[idx].as_table();
      ++i;
      continue;
    }
    if (!t->contains(seg[i])) t->insert(seg[i], toml::table{});
    t = (*t)[seg[i]].as_table();
  }
  const std::string& leaf = seg.back();
  std::visit(
      [&](const auto& x) {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, double> || std::is_same_v<T, std::int64_t> || std::is_same_v<T, bool> ||
                      std::is_same_v<T, std::string>) {
          t->insert_or_assign(leaf, x);
        } else {
          toml::array a;
          for (const auto& e : x) a.push_back(e);
          t->insert_or_assign(leaf, std::move(a));
        }
      },
      v);
}

}  // namespace

Loaded parse_config_collect(const Schema& schema_in, std::string_view text, const std::string& source_name,
                            const std::vector<std::string>& overrides) {
  Schema schema = schema_in;
  schema.add(Key{.path = "job", .type = Type::String, .default_value = Value{schema_in.job()}, .choices = {schema_in.job()},
                 .doc = "the subcommand this config is for"});

  Loader loader(schema, source_name);
  toml::table root;
  try {
    root = toml::parse(text, source_name);
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    throw InputError(Diagnostic{source_name, static_cast<int>(b.line), static_cast<int>(b.column), "",
                                std::string(e.description())});
  }
  loader.walk_table(root, "");

  // Command-line overrides: "key.path=value", the value in TOML syntax or a bare string.
  for (const auto& ov : overrides) {
    const auto eq = ov.find('=');
    const Location loc{"--set " + ov, 0, 0};
    if (eq == std::string::npos || eq == 0) {
      loader.add_error(loc, "", "expected key.path=value");
      continue;
    }
    const std::string path = ov.substr(0, eq);
    const std::string raw = ov.substr(eq + 1);
    const Key* key = schema.find(path);
    if (!key) {
      loader.add_error(loc, path, "unknown key");
      continue;
    }
    toml::table holder;
    try {
      holder = toml::parse("v = " + raw);
    } catch (const toml::parse_error&) {
      holder = toml::table{};
      holder.insert("v", raw);
    }
    loader.override_location = loc;
    loader.store(*key, *holder.get("v"), path, loc);
    loader.override_location.reset();
  }

  // Defaults and required keys, per concrete table.
  for (const auto& key : schema.keys()) {
    for (const auto& parent : concrete_parents(key.path, loader.tables)) {
      const std::string leaf = key.path.substr(key.path.rfind('.') == std::string::npos ? 0 : key.path.rfind('.') + 1);
      const std::string path = join(parent, leaf);
      if (loader.values.count(path)) continue;
      // A key given with a bad value (seen) has its error; it takes the default, if any, so that
      // the checks of the resolved config can still run in the same round.
      const bool seen = loader.seen.count(path) > 0;
      if (key.default_value) {
        loader.values[path] = *key.default_value;
      } else if (!key.optional && !seen) {
        Location loc{source_name, 0, 0};
        loader.add_error(loc, path, fmt::format("missing required key ({})", key.doc));
      }
    }
  }
  Loaded out;
  Config& c = out.config;
  c.values_ = std::move(loader.values);
  c.locations_ = std::move(loader.locations);
  for (auto& [path, loc] : loader.key_locations) c.written_[path] = loc;
  c.table_order_ = std::move(loader.tables);
  c.source_text_ = std::string(text);
  c.source_path_ = source_name;
  c.job_ = schema_in.job();
  c.overrides_ = overrides;
  out.errors = std::move(loader.errors);
  return out;
}

Config parse_config(const Schema& schema, std::string_view text, const std::string& source_name,
                    const std::vector<std::string>& overrides) {
  Loaded l = parse_config_collect(schema, text, source_name, overrides);
  if (!l.errors.empty()) throw InputError(std::move(l.errors));
  return std::move(l.config);
}

Loaded load_config_collect(const Schema& schema, const std::filesystem::path& file, const std::vector<std::string>& overrides) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(Diagnostic{file.string(), 0, 0, "", "cannot open config file"});
  std::ostringstream ss;
  ss << in.rdbuf();
  // A file with no key at all (and nothing given by --set) is a mistake, not a request for every
  // default: say so rather than run.
  if (overrides.empty()) {
    bool empty = false;
    try {
      empty = toml::parse(ss.str(), file.string()).empty();
    } catch (const toml::parse_error&) {
      // parse_config reports it, located
    }
    if (empty)
      throw InputError(Diagnostic{file.string(), 1, 1, "", fmt::format("the config is empty: nothing to run (`admix config "
                                                                      "schema {}` lists its keys)", schema.job())});
  }
  return parse_config_collect(schema, ss.str(), file.string(), overrides);
}

Config load_config(const Schema& schema, const std::filesystem::path& file, const std::vector<std::string>& overrides) {
  Loaded l = load_config_collect(schema, file, overrides);
  if (!l.errors.empty()) throw InputError(std::move(l.errors));
  return std::move(l.config);
}

std::string read_job(const std::filesystem::path& file, int* line) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(Diagnostic{file.string(), 0, 0, "", "cannot open config file"});
  std::ostringstream ss;
  ss << in.rdbuf();
  toml::table root;
  try {
    root = toml::parse(ss.str(), file.string());
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    throw InputError(Diagnostic{file.string(), static_cast<int>(b.line), static_cast<int>(b.column), "",
                                std::string(e.description())});
  }
  if (root.empty())
    throw InputError(Diagnostic{file.string(), 1, 1, "", "the config is empty: nothing to run (`admix config schema` lists "
                                                         "the keys of every job)"});
  const auto* job = root.get("job");
  if (!job) throw InputError(Diagnostic{file.string(), 1, 1, "job", "missing top-level job = \"<subcommand>\""});
  if (!job->is_string())
    throw InputError(Diagnostic{file.string(), static_cast<int>(job->source().begin.line),
                                static_cast<int>(job->source().begin.column), "job",
                                "expected a string naming the subcommand (job = \"impact\", ...)"});
  if (line) *line = static_cast<int>(job->source().begin.line);
  return job->as_string()->get();
}

const Value& Config::get(std::string_view path) const {
  const auto it = values_.find(path);
  if (it == values_.end()) throw std::out_of_range(fmt::format("config key '{}' is not set", path));
  return it->second;
}

template <class T>
static const T& typed(const Value& v, std::string_view path) {
  if (const T* p = std::get_if<T>(&v)) return *p;
  throw std::logic_error(fmt::format("config key '{}' read with the wrong type", path));
}

double Config::real(std::string_view p) const { return typed<double>(get(p), p); }
std::int64_t Config::integer(std::string_view p) const { return typed<std::int64_t>(get(p), p); }
bool Config::boolean(std::string_view p) const { return typed<bool>(get(p), p); }
const std::string& Config::string(std::string_view p) const { return typed<std::string>(get(p), p); }
const std::vector<double>& Config::reals(std::string_view p) const { return typed<std::vector<double>>(get(p), p); }
const std::vector<std::int64_t>& Config::integers(std::string_view p) const { return typed<std::vector<std::int64_t>>(get(p), p); }
const std::vector<std::string>& Config::strings(std::string_view p) const { return typed<std::vector<std::string>>(get(p), p); }
bool Config::has(std::string_view p) const { return values_.find(p) != values_.end(); }

std::vector<std::string> Config::tables(std::string_view prefix) const {
  std::vector<std::string> out;
  const std::string pre = prefix.empty() ? std::string() : std::string(prefix) + ".";
  for (const auto& t : table_order_) {
    if (t.size() <= pre.size() || t.compare(0, pre.size(), pre) != 0) continue;
    const std::string rest = t.substr(pre.size());
    if (rest.find('.') != std::string::npos) continue;
    if (std::find(out.begin(), out.end(), rest) == out.end()) out.push_back(rest);
  }
  return out;
}

std::size_t Config::array_size(std::string_view prefix) const {
  std::size_t n = 0;
  for (const auto& name : tables(prefix))
    if (!name.empty() && std::all_of(name.begin(), name.end(), ::isdigit)) n = std::max(n, std::stoul(name) + 1);
  return n;
}

Location Config::where(std::string_view path) const {
  const auto it = locations_.find(path);
  if (it != locations_.end()) return it->second;
  // A key written with a bad value, or a table: where it is written; a defaulted key: its table.
  for (std::string p(path); !p.empty(); p = parent_of(p)) {
    const auto w = written_.find(p);
    if (w != written_.end()) return w->second;
  }
  return {source_path_, 0, 0};
}

bool Config::given(std::string_view path) const {
  if (written_.find(path) != written_.end()) return true;
  const auto it = locations_.find(path);
  return it != locations_.end() && it->second.file.rfind("--set", 0) == 0;
}

bool Config::in_file(std::string_view path) const { return written_.find(path) != written_.end(); }

std::vector<std::string> Config::given_below(std::string_view table) const {
  const std::string pre = std::string(table) + ".";
  std::set<std::string> out;
  for (const auto& [path, loc] : written_)
    if (path.rfind(pre, 0) == 0) out.insert(path);
  for (const auto& [path, loc] : locations_)
    if (path.rfind(pre, 0) == 0 && loc.file.rfind("--set", 0) == 0) out.insert(path);
  return {out.begin(), out.end()};
}

Diagnostic Config::error(std::string_view path, std::string message) const {
  const Location l = where(path);
  return {l.file, l.line, l.column, std::string(path), std::move(message)};
}

std::string Config::resolved_toml() const {
  toml::table root;
  for (const auto& [path, v] : values_) insert_value(root, path, v);
  std::ostringstream os;
  os << root << "\n";
  return os.str();
}

}  // namespace admix::pipeline::config

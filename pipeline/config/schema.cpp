// SPDX-License-Identifier: MIT
// Schema bookkeeping, pattern matching of dotted key paths, and error formatting.
#include "pipeline/config/schema.hpp"

#include "pipeline/config/diagnostic.hpp"

#include <fmt/format.h>

#include <sstream>

namespace admix::pipeline::config {
namespace {

std::vector<std::string> split(const std::string& path) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : path) {
    if (c == '.') {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

bool is_index(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s)
    if (c < '0' || c > '9') return false;
  return true;
}

std::string join_diag(const std::vector<Diagnostic>& d) {
  std::string s;
  for (const auto& x : d) {
    if (!s.empty()) s += '\n';
    s += x.to_string();
  }
  return s;
}

}  // namespace

std::string Diagnostic::to_string() const {
  std::string where = file;
  if (line > 0) where += fmt::format(":{}:{}", line, column);
  if (key.empty()) return fmt::format("{}: {}", where, message);
  return fmt::format("{}: key '{}': {}", where, key, message);
}

InputError::InputError(std::vector<Diagnostic> diagnostics)
    : std::runtime_error(join_diag(diagnostics)), diagnostics_(std::move(diagnostics)) {}
InputError::InputError(Diagnostic diagnostic) : InputError(std::vector<Diagnostic>{std::move(diagnostic)}) {}

bool path_matches(const std::string& pattern, const std::string& path, bool prefix_only) {
  const auto p = split(pattern);
  const auto c = split(path);
  if (c.size() > p.size() || (!prefix_only && c.size() != p.size())) return false;
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (p[i] == "*") {
      if (c[i].empty() || is_index(c[i])) return false;
    } else if (p[i] == "[]") {
      if (!is_index(c[i])) return false;
    } else if (p[i] != c[i]) {
      return false;
    }
  }
  return true;
}

Schema& Schema::add(Key key) {
  const bool integer = key.type == Type::Integer || key.type == Type::IntegerList;
  const bool seed = key.path == "seed" || (key.path.size() > 5 && key.path.compare(key.path.size() - 5, 5, ".seed") == 0);
  if (integer && !key.max && !seed) key.max = static_cast<double>(kIntegerMax);
  keys_.push_back(std::move(key));
  return *this;
}

Schema& Schema::include(const Schema& other, const std::string& prefix) {
  for (Key k : other.keys()) {
    if (!prefix.empty()) k.path = prefix + "." + k.path;
    keys_.push_back(std::move(k));
  }
  return *this;
}

const Key* Schema::find(const std::string& concrete_path) const {
  for (const auto& k : keys_)
    if (path_matches(k.path, concrete_path)) return &k;
  return nullptr;
}

bool Schema::has_table(const std::string& concrete_path) const {
  const std::size_t depth = split(concrete_path).size();
  for (const auto& k : keys_)
    if (split(k.path).size() > depth && path_matches(k.path, concrete_path, true)) return true;
  return false;
}

std::string type_name(Type t) {
  switch (t) {
    case Type::Real: return "real";
    case Type::Integer: return "integer";
    case Type::Boolean: return "boolean";
    case Type::String: return "string";
    case Type::RealList: return "list of reals";
    case Type::IntegerList: return "list of integers";
    case Type::StringList: return "list of strings";
  }
  return "?";
}

std::string value_to_string(const Value& v) {
  struct Visitor {
    std::string operator()(double x) const { return fmt::format("{:g}", x); }
    std::string operator()(std::int64_t x) const { return std::to_string(x); }
    std::string operator()(bool x) const { return x ? "true" : "false"; }
    std::string operator()(const std::string& x) const { return "\"" + x + "\""; }
    std::string operator()(const std::vector<double>& x) const { return fmt::format("[{:g}]", fmt::join(x, ", ")); }
    std::string operator()(const std::vector<std::int64_t>& x) const { return fmt::format("[{}]", fmt::join(x, ", ")); }
    std::string operator()(const std::vector<std::string>& x) const {
      std::string s = "[";
      for (std::size_t i = 0; i < x.size(); ++i) s += (i ? ", \"" : "\"") + x[i] + "\"";
      return s + "]";
    }
  };
  return std::visit(Visitor{}, v);
}

std::string Schema::describe() const {
  std::ostringstream os;
  os << "# job = \"" << job_ << "\"\n";
  for (const auto& k : keys_) {
    os << k.path << "  (" << type_name(k.type);
    if (!k.unit.empty()) os << ", " << k.unit;
    if (k.min || k.max) {
      const bool integer = k.type == Type::Integer || k.type == Type::IntegerList;
      auto bound = [&](double x) { return integer ? std::to_string(static_cast<std::int64_t>(x)) : fmt::format("{:g}", x); };
      os << ", " << (k.min ? (k.min_exclusive ? "(" : "[") + bound(*k.min) : std::string("(-inf"))
         << ", " << (k.max ? bound(*k.max) + (k.max_exclusive ? ")" : "]") : std::string("inf)"));
    }
    if (k.min_items > 0) os << ", at least " << k.min_items << (k.min_items == 1 ? " entry" : " entries");
    if (k.item_group > 1) os << ", in groups of " << k.item_group;
    if (k.increasing) os << ", increasing";
    if (!k.choices.empty()) os << ", one of " << fmt::format("{}", fmt::join(k.choices, "|"));
    if (k.default_value) os << ", default " << value_to_string(*k.default_value);
    else if (k.optional) os << ", optional";
    else os << ", required";
    os << ")\n    " << k.doc << "\n";
  }
  return os.str();
}

}  // namespace admix::pipeline::config

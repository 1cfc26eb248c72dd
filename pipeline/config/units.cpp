// SPDX-License-Identifier: MIT
// Unit parsing for configs (see units.hpp). The tables are SI (BIPM brochure, 9th ed.).
#include "pipeline/config/units.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace admix::pipeline::config {
namespace {

constexpr Dimension dim(int L, int M, int T, int A = 0) { return Dimension{{L, M, T, A}}; }

struct Symbol {
  std::string_view name;
  double factor;
  Dimension dimension;
  bool prefixable;
};

// Base symbols. "g" is the prefixable mass unit (kg = k + g).
const std::vector<Symbol>& symbols() {
  static const std::vector<Symbol> table = {
      {"m", 1.0, dim(1, 0, 0), true},
      {"g", 1e-3, dim(0, 1, 0), true},
      {"s", 1.0, dim(0, 0, 1), true},
      {"min", 60.0, dim(0, 0, 1), false},
      {"h", 3600.0, dim(0, 0, 1), false},
      {"Hz", 1.0, dim(0, 0, -1), true},
      {"N", 1.0, dim(1, 1, -2), true},
      {"Pa", 1.0, dim(-1, 1, -2), true},
      {"J", 1.0, dim(2, 1, -2), true},
      {"W", 1.0, dim(2, 1, -3), true},
      {"L", 1e-3, dim(3, 0, 0), true},
      {"rad", 1.0, dim(0, 0, 0, 1), false},
      {"deg", std::numbers::pi / 180.0, dim(0, 0, 0, 1), false},
      {"rev", 2.0 * std::numbers::pi, dim(0, 0, 0, 1), false},
      {"rpm", 2.0 * std::numbers::pi / 60.0, dim(0, 0, -1, 1), false},
      {"%", 0.01, dim(0, 0, 0), false},
  };
  return table;
}

const std::vector<std::pair<std::string_view, double>>& prefixes() {
  static const std::vector<std::pair<std::string_view, double>> table = {
      {"da", 1e1}, {"G", 1e9}, {"M", 1e6}, {"k", 1e3}, {"h", 1e2}, {"d", 1e-1}, {"c", 1e-2},
      {"m", 1e-3}, {"u", 1e-6}, {"\xC2\xB5", 1e-6}, {"\xCE\xBC", 1e-6}, {"n", 1e-9}, {"p", 1e-12},
      {"f", 1e-15}, {"T", 1e12}};
  return table;
}

Unit lookup_symbol(std::string_view s) {
  for (const auto& sym : symbols())
    if (sym.name == s) return {sym.factor, sym.dimension};
  for (const auto& [p, f] : prefixes()) {
    if (s.size() <= p.size() || s.substr(0, p.size()) != p) continue;
    const std::string_view rest = s.substr(p.size());
    for (const auto& sym : symbols())
      if (sym.prefixable && sym.name == rest) return {f * sym.factor, sym.dimension};
  }
  throw std::invalid_argument("unknown unit '" + std::string(s) + "'");
}

Unit power(const Unit& u, int n) {
  Unit r{std::pow(u.factor, n), {}};
  for (int i = 0; i < 4; ++i) r.dimension.exponent[i] = u.dimension.exponent[i] * n;
  return r;
}

void multiply(Unit& acc, const Unit& u) {
  acc.factor *= u.factor;
  for (int i = 0; i < 4; ++i) acc.dimension.exponent[i] += u.dimension.exponent[i];
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

}  // namespace

Unit parse_unit(std::string_view expression) {
  const std::string_view e = trim(expression);
  Unit acc{1.0, {}};
  if (e.empty() || e == "1") return acc;
  int sign = +1;  // flips after '/'
  bool seen_slash = false;
  std::size_t i = 0;
  while (i < e.size()) {
    const char c = e[i];
    if (std::isspace(static_cast<unsigned char>(c)) || c == '*' || c == '.') {
      ++i;
      continue;
    }
    if (c == '/') {
      if (seen_slash) throw std::invalid_argument("more than one '/' in unit '" + std::string(e) + "'");
      seen_slash = true;
      sign = -1;
      ++i;
      continue;
    }
    if (c == '1' && seen_slash == false && i + 1 < e.size() && trim(e.substr(i + 1)).front() == '/') {
      ++i;  // "1/s"
      continue;
    }
    std::size_t j = i;
    while (j < e.size() && !std::isspace(static_cast<unsigned char>(e[j])) && e[j] != '*' && e[j] != '/' &&
           e[j] != '^' && !(e[j] == '.' && j > i))
      ++j;
    Unit u = lookup_symbol(e.substr(i, j - i));
    int n = 1;
    if (j < e.size() && e[j] == '^') {
      ++j;
      std::size_t k = j;
      if (k < e.size() && (e[k] == '-' || e[k] == '+')) ++k;
      while (k < e.size() && std::isdigit(static_cast<unsigned char>(e[k]))) ++k;
      const auto res = std::from_chars(e.data() + j + (e[j] == '+' ? 1 : 0), e.data() + k, n);
      if (res.ec != std::errc() || k == j) throw std::invalid_argument("bad exponent in unit '" + std::string(e) + "'");
      j = k;
    }
    multiply(acc, power(u, sign * n));
    i = j;
  }
  return acc;
}

std::string describe(const Dimension& d) {
  static const std::vector<std::pair<Dimension, std::string>> names = {
      {dim(0, 0, 0), "dimensionless number"}, {dim(1, 0, 0), "length"},
      {dim(0, 1, 0), "mass"},                 {dim(0, 0, 1), "time"},
      {dim(0, 0, -1), "frequency"},           {dim(1, 0, -1), "speed"},
      {dim(1, 0, -2), "acceleration"},        {dim(1, 1, -2), "force"},
      {dim(-1, 1, -2), "pressure"},           {dim(2, 1, -2), "energy"},
      {dim(0, 1, -2), "surface energy"},      {dim(-3, 1, 0), "density"},
      {dim(0, 0, 0, 1), "angle"},             {dim(0, 0, -1, 1), "angular speed"},
      {dim(3, 0, 0), "volume"},               {dim(2, 0, 0), "area"}};
  for (const auto& [k, v] : names)
    if (k == d) return v;
  static const char* base[4] = {"m", "kg", "s", "rad"};
  std::string s;
  for (int i = 0; i < 4; ++i) {
    if (d.exponent[i] == 0) continue;
    if (!s.empty()) s += ' ';
    s += base[i];
    if (d.exponent[i] != 1) s += '^' + std::to_string(d.exponent[i]);
  }
  return s;
}

double parse_quantity(std::string_view text, std::string_view target) {
  const std::string_view t = trim(text);
  double value = 0.0;
  const auto res = std::from_chars(t.data(), t.data() + t.size(), value);
  if (res.ec != std::errc())
    throw std::invalid_argument("'" + std::string(t) + "' does not start with a number");
  const Unit given = parse_unit(std::string_view(res.ptr, static_cast<std::size_t>(t.data() + t.size() - res.ptr)));
  const Unit want = parse_unit(target);
  if (!(given.dimension == want.dimension)) {
    std::string unit_text(trim(std::string_view(res.ptr, static_cast<std::size_t>(t.data() + t.size() - res.ptr))));
    throw std::invalid_argument("'" + unit_text + "' is " +
                                (given.dimension == Dimension{} ? std::string("dimensionless")
                                                                : "a " + describe(given.dimension)) +
                                ", expected a " + describe(want.dimension) +
                                (target.empty() ? std::string() : " (" + std::string(target) + ")"));
  }
  return value * given.factor / want.factor;
}

}  // namespace admix::pipeline::config

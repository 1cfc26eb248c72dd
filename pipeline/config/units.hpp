// SPDX-License-Identifier: MIT
// Physical quantities in configs: "5 um", "0.01 J/m^2", "400 rpm", "1.5 g/cm^3".
// A quantity is a number followed by a unit expression (products with '*', '.' or spaces,
// one '/', powers with '^'), each symbol optionally SI-prefixed. Angles are a dimension of
// their own so that "400 rpm" converts to rad/s but not to Hz.
#pragma once

#include <array>
#include <string>
#include <string_view>

namespace admix::pipeline::config {

// Exponents of (length, mass, time, angle).
struct Dimension {
  std::array<int, 4> exponent{0, 0, 0, 0};
  bool operator==(const Dimension&) const = default;
};

struct Unit {
  double factor = 1.0;  // value in SI = number * factor
  Dimension dimension;
};

// Parses a unit expression ("" is dimensionless). Throws std::invalid_argument with a reason.
Unit parse_unit(std::string_view expression);

// Parses "number unit" and converts to the SI unit `target` (e.g. "m", "J/m^2", "rad/s").
// Throws std::invalid_argument naming what is wrong ("'kg' is a mass, expected a length (m)").
double parse_quantity(std::string_view text, std::string_view target);

// A readable name of a dimension ("length", "pressure", "m^-1 s^-1"...).
std::string describe(const Dimension& d);

}  // namespace admix::pipeline::config

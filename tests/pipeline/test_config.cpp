// SPDX-License-Identifier: MIT
// Config layer: units, schema checks and their file:line:col messages, overrides, defaults.
#include "pipeline/config/config.hpp"
#include "pipeline/config/units.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

using namespace admix::pipeline::config;

namespace {

Schema test_schema() {
  Schema s("demo");
  s.add({.path = "dem.dt", .type = Type::Real, .unit = "s", .optional = true, .min = 0.0, .min_exclusive = true,
         .doc = "time step"});
  s.add({.path = "dem.steps", .type = Type::Integer, .default_value = Value{std::int64_t{100}}, .min = 1.0, .doc = "steps"});
  s.add({.path = "dem.gravity", .type = Type::Boolean, .default_value = Value{false}, .doc = "gravity on"});
  s.add({.path = "species.*.radius", .type = Type::Real, .unit = "m", .min = 0.0, .min_exclusive = true, .doc = "radius"});
  s.add({.path = "species.*.gamma", .type = Type::Real, .unit = "J/m^2", .default_value = Value{0.0}, .min = 0.0,
         .doc = "work of adhesion"});
  s.add({.path = "walls.[].kind", .type = Type::String, .choices = {"plane", "cylinder"}, .doc = "wall kind"});
  s.add({.path = "walls.[].speed", .type = Type::Real, .unit = "rad/s", .default_value = Value{0.0}, .doc = "rotation"});
  s.add({.path = "impact.speeds", .type = Type::RealList, .unit = "m/s", .default_value = Value{std::vector<double>{1.0}},
         .min = 0.0, .doc = "impact speeds"});
  return s;
}

std::vector<Diagnostic> errors_of(const std::string& text, const std::vector<std::string>& overrides = {}) {
  try {
    parse_config(test_schema(), text, "test.toml", overrides);
  } catch (const InputError& e) {
    return e.diagnostics();
  }
  return {};
}

}  // namespace

TEST(Units, ConvertsToSi) {
  EXPECT_DOUBLE_EQ(parse_quantity("5 um", "m"), 5e-6);
  EXPECT_DOUBLE_EQ(parse_quantity("5um", "m"), 5e-6);
  EXPECT_DOUBLE_EQ(parse_quantity("0.01 J/m^2", "J/m^2"), 0.01);
  EXPECT_DOUBLE_EQ(parse_quantity("10 mJ/m^2", "J/m^2"), 0.01);
  EXPECT_DOUBLE_EQ(parse_quantity("1.5 g/cm^3", "kg/m^3"), 1500.0);
  EXPECT_DOUBLE_EQ(parse_quantity("100 MPa", "Pa"), 1e8);
  EXPECT_DOUBLE_EQ(parse_quantity("5 ns", "s"), 5e-9);
  EXPECT_NEAR(parse_quantity("400 rpm", "rad/s"), 400 * 2 * M_PI / 60, 1e-12);
  EXPECT_DOUBLE_EQ(parse_quantity("50 Hz", "1/s"), 50.0);
  EXPECT_DOUBLE_EQ(parse_quantity("3 mm/s", "m/s"), 3e-3);
  EXPECT_DOUBLE_EQ(parse_quantity("1.32 %", ""), 0.0132);
  EXPECT_DOUBLE_EQ(parse_quantity("9.81 m/s^2", "m s^-2"), 9.81);
}

TEST(Units, RejectsWrongDimensionAndUnknownUnits) {
  EXPECT_THROW(parse_quantity("5 kg", "m"), std::invalid_argument);
  EXPECT_THROW(parse_quantity("400 rpm", "Hz"), std::invalid_argument);  // angle per time is not a frequency
  EXPECT_THROW(parse_quantity("5 furlongs", "m"), std::invalid_argument);
  EXPECT_THROW(parse_quantity("um 5", "m"), std::invalid_argument);
  try {
    parse_quantity("5 kg", "m");
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("mass"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("length"), std::string::npos);
  }
}

TEST(Config, ResolvesUnitsDefaultsAndWildcards) {
  const Config c = parse_config(test_schema(), R"(
job = "demo"
[dem]
dt = "5 ns"
[species.drug]
radius = "2.5 um"
gamma = "20 mJ/m^2"
[species.carrier]
radius = 5e-5
[[walls]]
kind = "plane"
[[walls]]
kind = "cylinder"
speed = "60 rpm"
[impact]
speeds = ["4 m/s", 6]
)", "test.toml");
  EXPECT_DOUBLE_EQ(c.real("dem.dt"), 5e-9);
  EXPECT_EQ(c.integer("dem.steps"), 100);
  EXPECT_FALSE(c.boolean("dem.gravity"));
  EXPECT_EQ(c.tables("species"), (std::vector<std::string>{"drug", "carrier"}));
  EXPECT_DOUBLE_EQ(c.real("species.drug.radius"), 2.5e-6);
  EXPECT_DOUBLE_EQ(c.real("species.drug.gamma"), 0.02);
  EXPECT_DOUBLE_EQ(c.real("species.carrier.gamma"), 0.0);  // default per wildcard table
  EXPECT_EQ(c.array_size("walls"), 2u);
  EXPECT_EQ(c.string("walls.1.kind"), "cylinder");
  EXPECT_NEAR(c.real("walls.1.speed"), 2 * M_PI, 1e-12);
  EXPECT_DOUBLE_EQ(c.real("walls.0.speed"), 0.0);
  EXPECT_EQ(c.reals("impact.speeds"), (std::vector<double>{4.0, 6.0}));
  EXPECT_EQ(c.where("species.drug.radius").line, 6);
  // The resolved TOML parses back to the same values.
  const Config again = parse_config(test_schema(), c.resolved_toml(), "resolved.toml");
  EXPECT_DOUBLE_EQ(again.real("species.drug.radius"), 2.5e-6);
  EXPECT_DOUBLE_EQ(again.real("walls.1.speed"), c.real("walls.1.speed"));
  EXPECT_EQ(again.integer("dem.steps"), 100);
}

TEST(Config, ReportsEveryErrorWithLocation) {
  const auto errs = errors_of(R"(
[dem]
dtt = 1e-9
steps = 1.5
[species.drug]
radius = "-1 um"
gamma = "1 kg"
[[walls]]
kind = "sphere"
)");
  ASSERT_EQ(errs.size(), 5u);
  EXPECT_EQ(errs[0].key, "dem.dtt");
  EXPECT_EQ(errs[0].line, 3);
  EXPECT_EQ(errs[0].column, 1);
  EXPECT_NE(errs[0].message.find("did you mean 'dt'"), std::string::npos);
  EXPECT_EQ(errs[1].key, "dem.steps");
  EXPECT_NE(errs[1].message.find("integer"), std::string::npos);
  EXPECT_EQ(errs[2].key, "species.drug.radius");
  EXPECT_NE(errs[2].message.find("must be >"), std::string::npos);
  EXPECT_EQ(errs[3].key, "species.drug.gamma");  // unit error
  EXPECT_EQ(errs[3].line, 7);
  EXPECT_EQ(errs[4].key, "walls.0.kind");  // "sphere" is not a wall kind
}

TEST(Config, ChoicesAndMissingRequiredKeys) {
  const auto errs = errors_of("[species.drug]\ngamma = 0.01\n[[walls]]\nkind = \"sphere\"\n");
  ASSERT_EQ(errs.size(), 2u);
  EXPECT_EQ(errs[0].key, "walls.0.kind");
  EXPECT_NE(errs[0].message.find("not one of"), std::string::npos);
  EXPECT_EQ(errs[1].key, "species.drug.radius");
  EXPECT_NE(errs[1].message.find("missing required key"), std::string::npos);
  EXPECT_NE(errs[0].to_string().find("test.toml:4:8"), std::string::npos);
}

TEST(Config, DuplicateKeyAndSyntaxErrorsHaveLocation) {
  const auto dup = errors_of("[dem]\nsteps = 1\nsteps = 2\n");
  ASSERT_EQ(dup.size(), 1u);
  EXPECT_EQ(dup[0].line, 3);
  const auto bad = errors_of("[dem\nsteps = 1\n");
  ASSERT_EQ(bad.size(), 1u);
  EXPECT_EQ(bad[0].line, 1);
}

TEST(Config, WrongJobIsRejected) {
  const auto errs = errors_of("job = \"impact\"\n");
  ASSERT_EQ(errs.size(), 1u);
  EXPECT_EQ(errs[0].key, "job");
}

TEST(Config, OverridesFromTheCommandLine) {
  const Config c = parse_config(test_schema(), "[dem]\nsteps = 5\n", "t.toml",
                                {"dem.steps=7", "dem.dt=2ns", "species.api.radius=1.5um", "impact.speeds=[1, 2, 3]"});
  EXPECT_EQ(c.integer("dem.steps"), 7);
  EXPECT_DOUBLE_EQ(c.real("dem.dt"), 2e-9);
  EXPECT_DOUBLE_EQ(c.real("species.api.radius"), 1.5e-6);
  EXPECT_DOUBLE_EQ(c.real("species.api.gamma"), 0.0);
  EXPECT_EQ(c.reals("impact.speeds").size(), 3u);
  const auto errs = errors_of("", {"dem.nosuch=1", "dem.steps=0", "novalue"});
  ASSERT_EQ(errs.size(), 3u);
  EXPECT_NE(errs[0].file.find("--set"), std::string::npos);
}

TEST(Config, MissingFileIsAnInputError) {
  EXPECT_THROW(load_config(test_schema(), "/nonexistent/dir/x.toml"), InputError);
}

// SPDX-License-Identifier: MIT
// `admix carriers CONFIG`: a set of carriers (docs/methods/shapes.md). Each [carriers.<name>]
// table is a spectrum body (d2/d3/d8 with the decay laws, or explicit modes/values), a sphere
// (no descriptors) or an analytic ellipsoid (semi_axes, for verification). Per carrier the HDF5
// file holds, under /carriers/<name>/:
//   mesh/vertices_m [N,3], mesh/faces [F,3]            the surface (also written as STL and OFF)
//   metrics/...                                         shape metrics (dem_micro/shapes/shape_metrics.hpp)
//   spectrum/{requested,achievable,measured,weights,clamped}   for spectrum bodies
//   multisphere/{offsets_m,radii_m,mass_kg,volume_m3,principal_inertia_kg_m2,orientation_wxyz,
//                centre_of_mass_m,sphere_count,union_volume_ratio,dice,uncovered_area_fraction,...}
// with attributes id (index in the set, file order) and shape; /carriers/names (id order) and
// /carriers/descriptors [n_carriers, k] with /carriers/descriptor_names for impact records.
// Carriers are independent and seeded by (seed, stream = id unless given), so the result does
// not depend on --threads.
#include "pipeline/commands/registry.hpp"

#include "dem_micro/shapes/carrier_build.hpp"
#include "pipeline/commands/progress.hpp"
#include "pipeline/io/h5.hpp"
#include "pipeline/io/mesh_io.hpp"
#include "pipeline/io/provenance.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

namespace admix::pipeline {
namespace {

namespace shapes = dem::shapes;
using config::Key;
using config::Schema;
using config::Type;

Schema carriers_schema() {
  Schema s("carriers");
  auto real = [&](const std::string& path, const std::string& unit, double def, std::optional<double> min,
                  bool min_ex, const std::string& doc) {
    s.add(Key{.path = path, .type = Type::Real, .unit = unit, .default_value = def, .min = min,
              .min_exclusive = min_ex, .doc = doc});
  };
  auto integer = [&](const std::string& path, std::int64_t def, double min, double max, const std::string& doc) {
    s.add(Key{.path = path, .type = Type::Integer, .default_value = def, .min = min, .max = max, .doc = doc});
  };
  integer("seed", 2026, 0.0, 9.0e18, "master seed: carrier `id` draws stream `id` of it");
  s.add(Key{.path = "output.file", .type = Type::String, .default_value = std::string("carriers.h5"),
            .doc = "result file (HDF5)"});
  s.add(Key{.path = "output.meshes", .type = Type::Boolean, .default_value = true,
            .doc = "also write each surface as <name>.stl and <name>.off"});
  s.add(Key{.path = "output.mesh_dir", .type = Type::String, .default_value = std::string(""),
            .doc = "folder for the mesh files (default: <output file stem>_meshes beside it)"});
  real("generation.equivalent_diameter", "m", 100e-6, 0.0, true, "volume-equivalent diameter of every carrier");
  integer("generation.n_max", 30, 2, 200, "highest spherical-harmonic degree (raised to the highest explicit mode)");
  integer("generation.icosphere_level", 0, 0, 7, "surface resolution (0: about 60/n_max degrees; ellipsoids: 6)");
  integer("generation.realisations", 1, 1, 10000,
          "candidate field realisations per carrier; the one whose sections best match the requested D_n is kept");
  real("generation.irregularity_exponent", "", 2.0, std::nullopt, false, "D_n = D3 (n/3)^-p for n = 4..7");
  real("generation.roughness_exponent", "", 2.0, std::nullopt, false, "D_n = D8 (n/8)^-p for n >= 9");
  integer("metrics.section_samples", 2048, 64, 1 << 20, "polar-radius samples per central section");
  s.add(Key{.path = "metrics.section_frame", .type = Type::String, .default_value = std::string("mesh"),
            .choices = {"mesh", "principal"},
            .doc = "sections in the mesh's coordinate planes (unbiased D_n) or the principal planes"});
  integer("metrics.descriptor_max", 30, 2, 200, "measure section descriptors D_0..D_max");
  integer("metrics.roundness_samples", 2000, 10, 1 << 24, "surface vertices sampled for roundness");
  s.add(Key{.path = "metrics.convexity", .type = Type::Boolean, .default_value = true,
            .doc = "compute the convex hull for convexity V/V_hull"});
  s.add(Key{.path = "multisphere.enabled", .type = Type::Boolean, .default_value = true,
            .doc = "fill each carrier with spheres (ODEC) and build its rigid-body template"});
  real("multisphere.skip_distance", "m", 2e-6, 0.0, false,
       "ODEC: skip vertices closer than this to a placed sphere's surface (also the coverage distance)");
  real("multisphere.min_radius", "m", 2e-6, 0.0, true, "ODEC: reject tangent spheres smaller than this");
  integer("multisphere.max_spheres", 200, 1, 1e7, "ODEC: stop after this many spheres");
  s.add(Key{.path = "multisphere.uncovered_area_target", .type = Type::Real, .default_value = 0.0, .min = 0.0,
            .max = 1.0, .max_exclusive = true,
            .doc = "ODEC: stop when at most this area fraction is uncovered (0: budget or all vertices)"});
  real("multisphere.containment_tolerance", "", 1e-9, 0.0, false,
       "drop sphere i inside sphere j when |c_i - c_j| + r_i <= r_j + tol r_i");
  integer("multisphere.grid_cells", 96, 8, 1024, "grid cells along the longest side for union volume and Dice");
  real("body.density", "kg/m^3", 1540.0, 0.0, true, "carrier density (alpha-lactose monohydrate: 1540)");
  s.add(Key{.path = "body.mass_source", .type = Type::String, .default_value = std::string("mesh"),
            .choices = {"mesh", "union_grid"},
            .doc = "mass, centre and inertia of the rigid body from the mesh or the grid-integrated sphere union"});
  s.add(Key{.path = "body.site_energy_median", .type = Type::Real, .unit = "J/m^2", .optional = true, .min = 0.0,
            .min_exclusive = true, .doc = "per-sub-sphere work of adhesion: log-normal median (absent: none)"});
  s.add(Key{.path = "body.site_energy_geometric_sd", .type = Type::Real, .default_value = 1.0, .min = 1.0,
            .doc = "per-sub-sphere work of adhesion: geometric standard deviation"});
  // Per carrier; absent keys take the [generation] values or zero.
  s.add(Key{.path = "carriers.*.shape", .type = Type::String, .optional = true,
            .choices = {"spectrum", "sphere", "ellipsoid"}, .doc = "default: spectrum"});
  for (const char* d : {"d2", "d3", "d8"}) {
    s.add(Key{.path = std::string("carriers.*.") + d, .type = Type::Real, .optional = true, .min = 0.0,
              .doc = std::string("section descriptor ") + d + " (default 0)"});
  }
  s.add(Key{.path = "carriers.*.modes", .type = Type::IntegerList, .optional = true, .min = 2.0, .max = 200.0,
            .doc = "explicit section modes n (replace d2/d3/d8)"});
  s.add(Key{.path = "carriers.*.values", .type = Type::RealList, .optional = true, .min = 0.0,
            .doc = "D_n of the explicit modes"});
  s.add(Key{.path = "carriers.*.semi_axes", .type = Type::RealList, .unit = "m", .optional = true, .min = 0.0,
            .min_exclusive = true, .doc = "ellipsoid semi-axes along x, y, z"});
  s.add(Key{.path = "carriers.*.equivalent_diameter", .type = Type::Real, .unit = "m", .optional = true, .min = 0.0,
            .min_exclusive = true, .doc = "default: generation.equivalent_diameter"});
  s.add(Key{.path = "carriers.*.n_max", .type = Type::Integer, .optional = true, .min = 2.0, .max = 200.0,
            .doc = "default: generation.n_max"});
  s.add(Key{.path = "carriers.*.icosphere_level", .type = Type::Integer, .optional = true, .min = 0.0, .max = 7.0,
            .doc = "default: generation.icosphere_level"});
  s.add(Key{.path = "carriers.*.stream", .type = Type::Integer, .optional = true, .min = 0.0,
            .doc = "random stream (default: the carrier's id, its position in the file)"});
  return s;
}

std::uint64_t mix(std::uint64_t seed, std::uint64_t stream, std::uint64_t salt) {
  // splitmix64 finaliser: distinct, well-spread seeds for the sub-generators of one carrier.
  std::uint64_t z = seed + 0x9e3779b97f4a7c15ULL * (stream + 1) + salt;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// Reads one carrier table; config errors are collected in `errors`.
shapes::CarrierBuildDef read_carrier(const config::Config& c, const std::string& name, int id,
                                     std::vector<config::Diagnostic>& errors) {
  const std::string p = "carriers." + name;
  shapes::CarrierBuildDef d;
  d.name = name;
  const std::string kind = c.has(p + ".shape") ? c.string(p + ".shape") : std::string("spectrum");
  const auto seed = static_cast<std::uint64_t>(c.integer("seed"));
  const auto stream = c.has(p + ".stream") ? static_cast<std::uint64_t>(c.integer(p + ".stream")) : static_cast<std::uint64_t>(id);
  auto& g = d.generation;
  g.seed = seed;
  g.stream = stream;
  g.equivalent_diameter = c.has(p + ".equivalent_diameter") ? c.real(p + ".equivalent_diameter")
                                                           : c.real("generation.equivalent_diameter");
  g.icosphere_level = static_cast<int>(c.has(p + ".icosphere_level") ? c.integer(p + ".icosphere_level")
                                                                     : c.integer("generation.icosphere_level"));
  g.spectrum.n_max = static_cast<int>(c.has(p + ".n_max") ? c.integer(p + ".n_max") : c.integer("generation.n_max"));
  d.realisations = static_cast<int>(c.integer("generation.realisations"));
  g.spectrum.irregularity_exponent = c.real("generation.irregularity_exponent");
  g.spectrum.roughness_exponent = c.real("generation.roughness_exponent");
  const bool has_descriptors = c.has(p + ".d2") || c.has(p + ".d3") || c.has(p + ".d8") || c.has(p + ".modes");
  if (kind == "ellipsoid") {
    d.shape = shapes::CarrierShape::Ellipsoid;
    if (!c.has(p + ".semi_axes") || c.reals(p + ".semi_axes").size() != 3) {
      errors.push_back(c.error(p + ".semi_axes", "an ellipsoid needs semi_axes = [a, b, c]"));
    } else {
      const auto& a = c.reals(p + ".semi_axes");
      d.semi_axes = shapes::Vec3(a[0], a[1], a[2]);
    }
    if (has_descriptors) errors.push_back(c.error(p + ".shape", "an ellipsoid takes no spectrum descriptors"));
  } else {
    d.shape = shapes::CarrierShape::Spectrum;
    if (c.has(p + ".semi_axes")) errors.push_back(c.error(p + ".semi_axes", "semi_axes belong to shape = \"ellipsoid\""));
    if (kind == "sphere" && has_descriptors) errors.push_back(c.error(p + ".shape", "a sphere takes no spectrum descriptors"));
    g.spectrum.d2 = c.has(p + ".d2") ? c.real(p + ".d2") : 0.0;
    g.spectrum.d3 = c.has(p + ".d3") ? c.real(p + ".d3") : 0.0;
    g.spectrum.d8 = c.has(p + ".d8") ? c.real(p + ".d8") : 0.0;
    if (c.has(p + ".modes") != c.has(p + ".values")) {
      errors.push_back(c.error(p + (c.has(p + ".modes") ? ".modes" : ".values"), "modes and values go together"));
    } else if (c.has(p + ".modes")) {
      const auto& modes = c.integers(p + ".modes");
      const auto& values = c.reals(p + ".values");
      if (modes.size() != values.size()) {
        errors.push_back(c.error(p + ".values", fmt::format("{} values for {} modes", values.size(), modes.size())));
      }
      if (c.has(p + ".d2") || c.has(p + ".d3") || c.has(p + ".d8")) {
        errors.push_back(c.error(p + ".modes", "give either d2/d3/d8 or modes/values, not both"));
      }
      for (size_t i = 0; i < std::min(modes.size(), values.size()); ++i) {
        g.spectrum.explicit_modes.push_back({static_cast<int>(modes[i]), values[i]});
      }
    }
  }
  d.metrics.section_samples = static_cast<int>(c.integer("metrics.section_samples"));
  d.metrics.section_frame = c.string("metrics.section_frame") == "principal" ? shapes::SectionFrame::Principal
                                                                              : shapes::SectionFrame::Mesh;
  d.metrics.descriptor_max = static_cast<int>(c.integer("metrics.descriptor_max"));
  if (2 * d.metrics.descriptor_max + 1 > d.metrics.section_samples) {
    errors.push_back(c.error("metrics.descriptor_max", "needs section_samples >= 2 descriptor_max + 1"));
  }
  d.metrics.roundness_samples = static_cast<int>(c.integer("metrics.roundness_samples"));
  d.metrics.roundness_seed = mix(seed, stream, 1);
  d.metrics.convexity = c.boolean("metrics.convexity");
  d.multisphere = c.boolean("multisphere.enabled");
  d.odec.skip_distance = c.real("multisphere.skip_distance");
  d.odec.min_radius = c.real("multisphere.min_radius");
  d.odec.max_spheres = static_cast<int>(c.integer("multisphere.max_spheres"));
  d.odec.uncovered_area_target = c.real("multisphere.uncovered_area_target");
  d.odec.containment_tolerance = c.real("multisphere.containment_tolerance");
  d.odec.seed = mix(seed, stream, 2);
  d.dice_grid_cells = static_cast<int>(c.integer("multisphere.grid_cells"));
  d.body.density = c.real("body.density");
  d.body.mass_source = c.string("body.mass_source") == "union_grid" ? shapes::MassSource::UnionGrid : shapes::MassSource::Mesh;
  d.body.grid_cells = d.dice_grid_cells;
  if (c.has("body.site_energy_median")) {
    d.body.site_energy.enabled = true;
    d.body.site_energy.median = c.real("body.site_energy_median");
    d.body.site_energy.geometric_sd = c.real("body.site_energy_geometric_sd");
    d.body.site_energy.seed = mix(seed, stream, 3);
  }
  return d;
}

std::vector<double> flat(const std::vector<shapes::Vec3>& v) {
  std::vector<double> out;
  out.reserve(v.size() * 3);
  for (const auto& p : v) out.insert(out.end(), {p.x(), p.y(), p.z()});
  return out;
}

void write_carrier(io::H5Writer& w, const shapes::CarrierBuild& b, int id, const std::string& kind) {
  const std::string g = "/carriers/" + b.name;
  w.group(g);
  w.attribute(g, "id", static_cast<std::int64_t>(id));
  w.attribute(g, "shape", kind);
  std::vector<std::int64_t> faces;
  faces.reserve(b.mesh.faces.size() * 3);
  for (const auto& f : b.mesh.faces) faces.insert(faces.end(), {f[0], f[1], f[2]});
  w.write(g + "/mesh/vertices_m", flat(b.mesh.vertices), {b.mesh.vertices.size(), 3});
  w.write(g + "/mesh/faces", faces, {b.mesh.faces.size(), 3});
  w.attribute(g + "/mesh/faces", "orientation", std::string("counter-clockwise seen from outside"));

  const auto& m = b.metrics;
  const std::string mg = g + "/metrics";
  w.write(mg + "/volume_m3", m.volume);
  w.write(mg + "/area_m2", m.area);
  w.write(mg + "/equivalent_diameter_m", m.equivalent_diameter);
  w.write(mg + "/sphericity", m.sphericity);
  w.write(mg + "/length_m", m.length);
  w.write(mg + "/width_m", m.width);
  w.write(mg + "/thickness_m", m.thickness);
  w.attribute(mg + "/length_m", "box", std::string("enclosing box aligned with the principal axes of inertia"));
  w.write(mg + "/elongation", m.elongation);
  w.write(mg + "/flatness", m.flatness);
  w.write(mg + "/convexity", m.convexity);
  w.write(mg + "/hull_volume_m3", m.hull_volume);
  w.write(mg + "/roundness", m.roundness);
  w.attribute(mg + "/roundness", "definition",
              std::string("area-weighted mean inscribed tangent-sphere radius over sampled vertices / largest one"));
  w.write(mg + "/ra_m", m.ra);
  w.write(mg + "/rms_m", m.rms);
  w.write(mg + "/ra_relative", m.ra_relative);
  w.write(mg + "/rms_relative", m.rms_relative);
  w.write(mg + "/section_descriptors", m.section_descriptors);
  w.attribute(mg + "/section_descriptors", "definition",
              std::string("rms over three orthogonal central sections of D_n = |c_n|/c_0, n = 0.."));
  w.write(mg + "/centroid_m", std::vector<double>{m.centroid.x(), m.centroid.y(), m.centroid.z()});
  w.write(mg + "/generation_s", b.generation_s);
  w.write(mg + "/metrics_s", b.metrics_s);
  if (b.spectrum) {
    const std::string sg = g + "/spectrum";
    w.write(sg + "/requested", b.spectrum->requested);
    w.write(sg + "/achievable", b.spectrum->achievable);
    w.write(sg + "/weights", b.spectrum->weights);
    w.write(sg + "/clamped", b.spectrum->clamped);
    w.attribute(sg + "/achievable", "definition", std::string("sqrt(E[D_m^2]) of central sections for the weights"));
    w.write(sg + "/realisation", static_cast<std::int64_t>(b.realisation));
    w.write(sg + "/stream", static_cast<std::int64_t>(b.stream));
    w.write(sg + "/realisation_score", b.realisation_score);
    w.attribute(sg + "/realisation_score", "definition",
                std::string("sum over the requested modes of ln(section D_n / requested D_n)^2"));
  }
  if (b.odec && b.body) {
    const auto& t = *b.body;
    const std::string bg = g + "/multisphere";
    w.write(bg + "/offsets_m", flat(t.offsets), {t.offsets.size(), 3});
    w.write(bg + "/radii_m", t.radii);
    w.write(bg + "/mass_kg", t.mass);
    w.write(bg + "/volume_m3", t.volume);
    w.write(bg + "/density_kg_m3", t.density);
    w.write(bg + "/principal_inertia_kg_m2", std::vector<double>{t.principal_inertia.x(), t.principal_inertia.y(),
                                                                 t.principal_inertia.z()});
    w.write(bg + "/orientation_wxyz", std::vector<double>{t.orientation.w(), t.orientation.x(), t.orientation.y(),
                                                          t.orientation.z()});
    w.attribute(bg + "/orientation_wxyz", "meaning", std::string("rotates body-frame vectors into the mesh frame"));
    w.write(bg + "/centre_of_mass_m", std::vector<double>{t.centre_of_mass.x(), t.centre_of_mass.y(), t.centre_of_mass.z()});
    w.attribute(bg, "mass_source",
                std::string(t.mass_source == shapes::MassSource::Mesh ? "mesh (signed tetrahedra)" : "sphere union on a grid"));
    if (!t.site_surface_energy.empty()) {
      w.write(bg + "/site_surface_energy_J_m2", t.site_surface_energy);
      w.write(bg + "/site_energy_median_J_m2", t.site_energy_median);
      w.write(bg + "/site_energy_geometric_sd", t.site_energy_geometric_sd);
    }
    w.write(bg + "/sphere_count", static_cast<std::int64_t>(t.radii.size()));
    w.write(bg + "/union_volume_ratio", b.union_vs_mesh->volume_ratio);
    w.write(bg + "/dice", b.union_vs_mesh->dice);
    w.write(bg + "/union_volume_m3", b.union_vs_mesh->union_properties.volume);
    const auto& uc = b.union_vs_mesh->union_properties.centroid;
    w.write(bg + "/union_centroid_m", std::vector<double>{uc.x(), uc.y(), uc.z()});
    w.write(bg + "/uncovered_area_fraction", b.odec->uncovered_area_fraction);
    w.write(bg + "/removed_contained", static_cast<std::int64_t>(b.odec->removed_contained));
    w.write(bg + "/rejected_small", static_cast<std::int64_t>(b.odec->rejected_small));
    w.write(bg + "/visited_vertices", static_cast<std::int64_t>(b.odec->visited));
    w.write(bg + "/build_s", b.multisphere_s);
  }
}

// The carrier definitions and every problem of them (at least one table; each read by read_carrier).
std::vector<shapes::CarrierBuildDef> read_carriers(const config::Config& cfg, std::vector<config::Diagnostic>& errors) {
  const std::vector<std::string> names = cfg.tables("carriers");
  if (names.empty()) errors.push_back(cfg.error("carriers", "no [carriers.<name>] table: nothing to build"));
  std::vector<shapes::CarrierBuildDef> defs;
  for (size_t i = 0; i < names.size(); ++i) defs.push_back(read_carrier(cfg, names[i], static_cast<int>(i), errors));
  return defs;
}

int run_carriers(const config::Config& cfg, const CommonOptions& opts) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<std::string> names = cfg.tables("carriers");
  std::vector<config::Diagnostic> errors;
  if (names.empty()) errors.push_back(cfg.error("carriers", "no [carriers.<name>] table: nothing to build"));
  std::vector<shapes::CarrierBuildDef> defs;
  std::vector<std::string> kinds;
  for (size_t i = 0; i < names.size(); ++i) {
    defs.push_back(read_carrier(cfg, names[i], static_cast<int>(i), errors));
    const std::string p = "carriers." + names[i] + ".shape";
    kinds.push_back(cfg.has(p) ? cfg.string(p) : std::string("spectrum"));
  }
  if (!errors.empty()) throw config::InputError(errors);

  const auto out_path = output_path(opts, cfg.string("output.file"));
  std::vector<shapes::CarrierBuild> builds(defs.size());
  std::vector<std::string> failures(defs.size());
  Progress progress("carriers", static_cast<std::int64_t>(defs.size()), opts.quiet);
  std::int64_t done = 0;
  const int n = static_cast<int>(defs.size());
#pragma omp parallel for schedule(dynamic, 1)
  for (int i = 0; i < n; ++i) {
    try {
      builds[i] = shapes::build_carrier(defs[i]);
    } catch (const shapes::ShapeError& e) {
      failures[i] = e.what();
    }
    std::int64_t finished = 0;
#pragma omp atomic capture
    finished = ++done;
    progress.update(finished);
  }
  progress.finish();
  for (int i = 0; i < n; ++i) {
    if (!failures[i].empty()) errors.push_back(cfg.error("carriers." + names[i], failures[i]));
  }
  if (!errors.empty()) throw config::InputError(errors);

  io::H5Writer w(out_path);
  w.write("/carriers/names", names);
  JsonLine json;
  std::string summary = fmt::format("{:<24} {:>10} {:>8} {:>8} {:>8} {:>8} {:>9} {:>9} {:>6} {:>7} {:>6}\n", "carrier",
                                    "d_eq [um]", "psi", "I/L", "S/I", "convex", "Ra/R_eq", "round", "sph.", "V_u/V", "Dice");
  std::vector<double> psi, vol, area, ra, rms, count, ratio, dice;
  for (int i = 0; i < n; ++i) {
    const auto& b = builds[i];
    write_carrier(w, b, i, kinds[i]);
    const auto& m = b.metrics;
    psi.push_back(m.sphericity);
    vol.push_back(m.volume);
    area.push_back(m.area);
    ra.push_back(m.ra);
    rms.push_back(m.rms);
    count.push_back(b.body ? static_cast<double>(b.body->radii.size()) : 0.0);
    ratio.push_back(b.union_vs_mesh ? b.union_vs_mesh->volume_ratio : 0.0);
    dice.push_back(b.union_vs_mesh ? b.union_vs_mesh->dice : 0.0);
    summary += fmt::format("{:<24} {:>10.4g} {:>8.5f} {:>8.4f} {:>8.4f} {:>8.5f} {:>9.5f} {:>9.4f} {:>6} {:>7.4f} {:>6.4f}\n",
                           b.name, m.equivalent_diameter * 1e6, m.sphericity, m.elongation, m.flatness, m.convexity,
                           m.ra_relative, m.roundness, static_cast<int>(count.back()), ratio.back(), dice.back());
  }
  // One row per carrier (id order) of the descriptors an impact record carries with it.
  const std::vector<std::string> descriptor_names = {
      "requested_D2", "requested_D3", "requested_D8", "section_D2", "section_D3", "section_D8",
      "sphericity",   "elongation",   "flatness",     "convexity",  "roundness",  "ra_relative",
      "rms_relative", "sphere_count"};
  std::vector<double> table;
  for (int i = 0; i < n; ++i) {
    const auto& b = builds[i];
    auto requested = [&](int k) {
      return b.spectrum && k < static_cast<int>(b.spectrum->requested.size()) ? b.spectrum->requested[k] : 0.0;
    };
    auto section = [&](int k) {
      return k < static_cast<int>(b.metrics.section_descriptors.size()) ? b.metrics.section_descriptors[k] : 0.0;
    };
    const auto& m = b.metrics;
    table.insert(table.end(), {requested(2), requested(3), requested(8), section(2), section(3), section(8), m.sphericity,
                               m.elongation, m.flatness, m.convexity, m.roundness, m.ra_relative, m.rms_relative,
                               b.body ? static_cast<double>(b.body->radii.size()) : 0.0});
  }
  w.write("/carriers/descriptor_names", descriptor_names);
  w.write("/carriers/descriptors", table, {static_cast<size_t>(n), descriptor_names.size()});
  w.attribute("/carriers/descriptors", "rows", std::string("carrier id (the order of /carriers/names)"));
  if (cfg.boolean("output.meshes")) {
    std::filesystem::path dir = cfg.string("output.mesh_dir");
    if (dir.empty()) dir = out_path.parent_path() / (out_path.stem().string() + "_meshes");
    std::filesystem::create_directories(dir);
    for (const auto& b : builds) {
      io::write_stl(dir / (b.name + ".stl"), b.mesh, "carrier " + b.name + " (m)");
      io::write_off(dir / (b.name + ".off"), b.mesh);
    }
    w.write("/carriers/mesh_dir", dir.string());
    summary += "meshes in " + dir.string() + "\n";
  }
  io::RunInfo info;
  info.seeds = {static_cast<std::uint64_t>(cfg.integer("seed"))};
  info.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  info.threads = omp_get_max_threads();
  io::write_provenance(w, &cfg, opts, info);
  w.commit();

  json.add("n_carriers", n);
  if (n == 1) {
    json.add("sphericity", psi[0]).add("volume_m3", vol[0]).add("area_m2", area[0]).add("ra", ra[0]).add("rms", rms[0]);
    json.add("convexity", builds[0].metrics.convexity).add("roundness", builds[0].metrics.roundness);
    json.add("elongation", builds[0].metrics.elongation).add("flatness", builds[0].metrics.flatness);
    if (builds[0].body) json.add("sphere_count", count[0]).add("union_volume_ratio", ratio[0]).add("dice", dice[0]);
  } else {
    json.add("sphericity", psi).add("volume_m3", vol).add("area_m2", area).add("ra", ra).add("rms", rms);
    json.add("sphere_count", count).add("union_volume_ratio", ratio).add("dice", dice);
  }
  json.add("wall_time_s", info.wall_s).add("output", out_path.string());
  emit(opts, json, summary + "wrote " + out_path.string());
  return 0;
}

}  // namespace

Command make_carriers_command() {
  Command c;
  c.name = "carriers";
  c.help = "generate carrier shapes from Fourier spectra: meshes, shape metrics, multisphere bodies";
  c.schema = carriers_schema;
  c.run = run_carriers;
  c.validate = [](const config::Config& cfg) {
    std::vector<config::Diagnostic> errors;
    read_carriers(cfg, errors);
    return errors;
  };
  return c;
}

}  // namespace admix::pipeline

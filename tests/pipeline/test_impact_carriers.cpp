// SPDX-License-Identifier: MIT
// `admix impact` on multisphere carriers end to end: a small carrier set from `admix carriers`
// (a sphere and an elongated spectrum body), an agglomerate from the quickstart shrunk by --set
// overrides; the impact table carries carrier ids, names, descriptor rows and peak sizes; the
// per-carrier distributions are in the file and the JSON; the table is the same for 1 and 2
// threads; the posed meshes are stored and `export-vtk` indexes them at the snapshot times; a
// carriers .toml is built on the fly and a carrier may be named by its id; an unknown carrier
// name or id is a located config error listing the names the set has.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "command_support.hpp"
#include "dem_micro/scenes/peak_size.hpp"
#include "pipeline/commands/registry.hpp"
#include "pipeline/config/config.hpp"
#include "pipeline/io/carrier_io.hpp"
#include "pipeline/io/h5.hpp"
#include "pipeline/io/impact_table.hpp"
#include "pipeline/io/particle_snapshots.hpp"

namespace admix::pipeline {
namespace {

namespace fs = std::filesystem;
using test_support::json_number;

fs::path scratch(const std::string& name) { return test_support::scratch_file("impact_carriers", name); }

const fs::path kQuickstart = fs::path(ADMIX_SOURCE_DIR) / "configs" / "quickstart.toml";

// Two coarse 40 um carriers: a sphere (id 0) and a D2 = 0.1 body (id 1).
fs::path carriers_config() { return test_support::two_carriers_config(scratch("set.toml"), false); }

const fs::path& carrier_set() {
  static const fs::path set = [] {
    const fs::path out = scratch("set.h5");
    test_support::run_json(make_carriers_command(), carriers_config(), out, {}, 1);
    return out;
  }();
  return set;
}

std::vector<std::string> small(const std::string& set, std::vector<std::string> more = {}) {
  std::vector<std::string> o{"agglomerate.n_primaries=20", "agglomerate.max_steps=30000", "impact.speeds=[0.5, 3.0]",
                             "impact.n_directions=2",       "impact.max_steps=8000",        "impact.check_interval=1000",
                             "impact.stable_checks=2",      "snapshots.interval=2000",      "carrier.set=\"" + set + "\""};
  o.insert(o.end(), more.begin(), more.end());
  return o;
}

TEST(ImpactCarriers, TableDistributionsMeshesAndExport) {
  const fs::path out = scratch("multi.h5");
  const std::string json =
      test_support::run_json(make_impact_command(), kQuickstart, out, small(carrier_set().string()), 2);
  EXPECT_EQ(json_number(json, "n_impacts"), 8.0);  // 2 carriers x 2 speeds x 2 directions
  EXPECT_NE(json.find("\"carrier_names\": \"round,long\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"by_carrier_id\": [0,0,1,1]"), std::string::npos) << json;
  EXPECT_NE(json.find("\"capture_ratio_by_carrier_mean\": ["), std::string::npos) << json;

  io::H5Reader r(out);
  const auto table = io::read_impact_table(r);
  ASSERT_EQ(table.size(), 8u);
  for (std::size_t k = 0; k < table.size(); ++k) {
    const auto& rec = table[k];
    EXPECT_EQ(rec.carrier_id, k < 4 ? 0 : 1);
    EXPECT_EQ(rec.carrier_name, k < 4 ? "round" : "long");
    EXPECT_FALSE(rec.descriptor_names.empty());
    EXPECT_EQ(rec.carrier_descriptors.size(), rec.descriptor_names.size());
    // Every impact reaches the carrier (aimed at its centre of mass): a finite peak size, and
    // about 1 on the sphere (one sub-sphere, a level-5 icosphere of 20 um radius: facet sagitta
    // s ~ 2.5 nm). The segment's relative mesh error grows like s / h at depth h: within 3 % at
    // the 3 m/s depths (h ~ 0.2 um), within 15 % at the 0.5 m/s ones (h ~ 60 nm; measured
    // 0.90 and 0.997 for the two directions, depending on where on a facet the cut falls).
    EXPECT_TRUE(std::isfinite(rec.normalised_peak_size)) << k;
    if (k < 4) {
      const double tol = rec.max_overlap_m > 1e-7 ? 0.03 : 0.15;
      EXPECT_NEAR(rec.normalised_peak_size, 1.0, tol) << k << " speed " << rec.speed_m_s << " max overlap " << rec.max_overlap_m;
    }
  }
  // Per-carrier rows: the mean of the table's capture ratios over each (carrier, speed).
  const auto mean = r.read_doubles("/observables/impact_sweep/by_carrier/capture_ratio/mean");
  ASSERT_EQ(mean.size(), 4u);
  for (std::size_t g = 0; g < 4; ++g)
    EXPECT_NEAR(mean[g], 0.5 * (table[2 * g].capture_ratio + table[2 * g + 1].capture_ratio), 1e-12) << g;
  EXPECT_EQ(r.read_strings("/observables/impact_sweep/by_carrier/carrier_name"),
            (std::vector<std::string>{"round", "round", "long", "long"}));
  // The posed mesh: centred on the centre of mass (body frame = world frame).
  const io::StoredCarrier stored = io::read_carrier(carrier_set(), "long");
  const auto v = r.read_doubles("/carriers/long/vertices");
  ASSERT_EQ(v.size(), 3 * stored.mesh.vertices.size());
  const auto posed = io::body_frame_mesh(stored);
  EXPECT_NEAR(v[0], posed.vertices[0][0], 1e-18);
  // The sub-spheres (body frame) lie inside the posed mesh: along every axis direction and along
  // each sphere's own direction, the mesh reaches at least as far as the inscribed sphere
  // (support functions; 1 % of the radius for the facets between the tangent vertices). A mesh
  // left in its own frame (off by the centroid and the principal rotation) fails this on the
  // elongated body.
  const auto& offs = stored.body.offsets;
  for (std::size_t k = 0; k < offs.size(); ++k) {
    std::vector<Eigen::Vector3d> dirs{Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                      -Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(), -Eigen::Vector3d::UnitZ()};
    if (offs[k].norm() > 0.0) dirs.push_back(offs[k].normalized());
    for (const auto& u : dirs)
      EXPECT_GE(dem::mesh_extent(posed, u), u.dot(offs[k]) + 0.99 * stored.body.radii[k]) << "sub-sphere " << k;
  }
  // Snapshots of the first impact: primaries and the sphere carrier's sub-spheres, and its name.
  EXPECT_EQ(r.dims("/particles/impact_0000/position/value")[1],
            20u + io::read_carrier(carrier_set(), "round").body.radii.size());
  EXPECT_EQ(r.read_string("/particles/impact_0000/carrier"), "round");

  const io::VtkExport e = io::export_vtk(out, scratch("multi_vtk"));
  EXPECT_EQ(e.meshes, 2);
  std::ifstream pvd(e.files.front());
  std::stringstream text;
  text << pvd.rdbuf();
  const std::string s = text.str();
  // The sphere carrier's mesh is indexed at every snapshot time of impact 0; the other is not.
  std::size_t at = 0, count = 0;
  while ((at = s.find("multi_carriers_round.vtp", at)) != std::string::npos) ++count, ++at;
  EXPECT_EQ(count, r.dims("/particles/impact_0000/position/value")[0]);
  EXPECT_EQ(s.find("multi_carriers_long.vtp"), std::string::npos);
  EXPECT_TRUE(fs::exists(scratch("multi_vtk") / "multi_carriers_long.vtp"));
  // The carrier set itself (meshes in its own layout, mesh/vertices_m and mesh/faces) exports too.
  EXPECT_EQ(io::export_vtk(carrier_set(), scratch("set_vtk")).meshes, 2);
}

TEST(ImpactCarriers, TableIdenticalForOneAndTwoThreads) {
  test_support::run_json(make_impact_command(), kQuickstart, scratch("m1.h5"), small(carrier_set().string()), 1);
  test_support::run_json(make_impact_command(), kQuickstart, scratch("m2.h5"), small(carrier_set().string()), 2);
  io::H5Reader a(scratch("m1.h5"));
  io::H5Reader b(scratch("m2.h5"));
  for (const char* col : {"damage_ratio", "capture_ratio", "largest_fragment_fraction", "normalised_peak_size",
                          "max_overlap_m", "direction", "carrier_descriptors"})
    EXPECT_EQ(a.read_doubles(std::string("/impacts/") + col), b.read_doubles(std::string("/impacts/") + col)) << col;
  EXPECT_EQ(a.read_ints("/impacts/fragment_sizes"), b.read_ints("/impacts/fragment_sizes"));
  EXPECT_EQ(a.read_ints("/impacts/steps"), b.read_ints("/impacts/steps"));
  EXPECT_EQ(a.read_ints("/impacts/carrier_id"), b.read_ints("/impacts/carrier_id"));
  EXPECT_EQ(a.read_doubles("/observables/impact_sweep/by_carrier/largest_fragment_fraction/q75"),
            b.read_doubles("/observables/impact_sweep/by_carrier/largest_fragment_fraction/q75"));
}

TEST(ImpactCarriers, CarriersConfigIsBuiltOnTheFly) {
  const fs::path out = scratch("fly.h5");
  const std::string json = test_support::run_json(make_impact_command(), kQuickstart, out,
                                                  small(carriers_config().string(), {"carrier.names=[\"1\"]",
                                                                                     "impact.speeds=[1.0]"}),
                                                  1);
  EXPECT_EQ(json_number(json, "n_impacts"), 2.0);
  EXPECT_NE(json.find("\"carrier_names\": \"long\""), std::string::npos) << json;  // id 1
  EXPECT_TRUE(fs::exists(scratch("fly_carriers.h5")));
  // Seeded: the set built on the fly is the stored one.
  EXPECT_EQ(io::read_carrier(scratch("fly_carriers.h5"), "long").body.radii,
            io::read_carrier(carrier_set(), "long").body.radii);
}

TEST(ImpactCarriers, UnknownCarrierOfACarriersConfigBuildsNothing) {
  // The names are checked against the config's [carriers.<name>] tables before the set is built:
  // the error names the .toml, and neither the intermediate set nor the result is written.
  const fs::path out = scratch("fly_bad.h5");
  fs::remove(out);
  fs::remove(scratch("fly_bad_carriers.h5"));
  try {
    test_support::run_json(make_impact_command(), kQuickstart, out,
                           small(carriers_config().string(), {"carrier.names=[\"long\", \"cube\", \"5\"]"}), 1);
    FAIL() << "an unknown carrier must be refused";
  } catch (const config::InputError& e) {
    const std::string what = e.what();
    for (const std::string& part : {carriers_config().string(), std::string("carrier.names"), std::string("'cube'"),
                                    std::string("'5'"), std::string("round, long")})
      EXPECT_NE(what.find(part), std::string::npos) << part << " not in: " << what;
  }
  EXPECT_FALSE(fs::exists(scratch("fly_bad_carriers.h5")));
  EXPECT_FALSE(fs::exists(out));
}

TEST(ImpactCarriers, UnknownCarrierNameIsALocatedError) {
  const Command cmd = make_impact_command();
  const fs::path cfg_file = scratch("unknown.toml");
  std::ofstream(cfg_file) << "job = \"impact\"\n[carrier]\nset = \"" << carrier_set().string()
                          << "\"\nnames = [\"long\", \"cube\", \"7\"]\n[impact]\nspeeds = [\"1 m/s\"]\nn_directions = 1\n";
  try {
    test_support::run_json(cmd, cfg_file, scratch("unknown.h5"), {"agglomerate.n_primaries=10"}, 1);
    FAIL() << "an unknown carrier must be refused";
  } catch (const config::InputError& e) {
    const std::string what = e.what();
    for (const std::string& part : {cfg_file.filename().string(), std::string("carrier.names"), std::string("'cube'"),
                                    std::string("'7'"), carrier_set().string(), std::string("round, long")})
      EXPECT_NE(what.find(part), std::string::npos) << part << " not in: " << what;
  }
  EXPECT_FALSE(fs::exists(scratch("unknown.h5")));
}

}  // namespace
TEST(ImpactCarriers, FailedRunLeavesNoBuiltSet) {
  // The set of a carriers config is built before the agglomerate; an agglomerate that cannot come
  // to rest in its max_steps fails the run (exit 1), and the set built for it goes too.
  const fs::path out = scratch("fly_fail.h5");
  fs::remove(out);
  fs::remove(scratch("fly_fail_carriers.h5"));
  std::vector<std::string> args{"impact", kQuickstart.string(), "-o", out.string(), "--quiet"};
  for (const auto& s : small(carriers_config().string(), {"carrier.names=[\"round\"]", "agglomerate.max_steps=10",
                                                           "agglomerate.relax_steps=0"}))
    args.insert(args.end(), {"--set", s});
  const auto r = test_support::admix(args);
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_FALSE(fs::exists(scratch("fly_fail_carriers.h5")));
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace admix::pipeline

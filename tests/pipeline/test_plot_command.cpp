// SPDX-License-Identifier: MIT
// `admix plot` for every kind of result, on small result files the tests write in the layouts
// of the commands (impact table, population balance, mixer observables, dispersion summary,
// carrier set): each PNG is written and not blank (checked by Debian's python3 independently of
// the plot code: spread of the pixel values and number of distinct colours), and bad input (a
// file of another kind, a truncated file, a text file) is a one-line error naming the file,
// exit code 2, no traceback and no folder left behind.
#include "pipeline/commands/registry.hpp"
#include "pipeline/io/h5.hpp"
#include "pipeline/io/impact_table.hpp"

#include <gtest/gtest.h>

#include "command_support.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <iterator>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace admix::pipeline {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const auto dir = fs::path(ADMIX_BINARY_DIR) / "test_output" / "plot_command";
  fs::create_directories(dir);
  return dir / name;
}

using test_support::admix;
using test_support::CliResult;

bool have_python() {
  static const bool ok =
      std::system("/usr/bin/python3 -c 'import matplotlib, h5py, scipy' > /dev/null 2>&1") == 0;
  return ok;
}

std::vector<double> linspace(double a, double b, int n) {
  std::vector<double> v;
  for (int i = 0; i < n; ++i) v.push_back(a + (b - a) * i / std::max(1, n - 1));
  return v;
}

// Two carriers x three speeds x five directions; capture falls with speed, more on "long".
fs::path impacts_file() {
  const auto p = scratch("impacts.h5");
  std::vector<records::ImpactRecord> rows;
  for (int c = 0; c < 2; ++c) {
    for (double v : {0.5, 2.0, 5.0}) {
      for (int d = 0; d < 5; ++d) {
        records::ImpactRecord r;
        r.carrier_id = c;
        r.carrier_name = c == 0 ? "round" : "long";
        r.speed_m_s = v;
        r.seed = static_cast<std::uint64_t>(100 * c + d);
        r.n_primaries = 40;
        r.primary_diameter_m = 5e-6;
        r.collision_number = 320.0 * v * v;
        r.gamma_ratio = 1.0;
        r.n_captured = std::max(0, 40 - static_cast<int>(v * (6 + 2 * c)) - d);
        r.capture_ratio = r.n_captured / 40.0;
        for (int left = 40 - r.n_captured; left > 0;) {
          const int s = std::min(left, 1 + (left + d) % 5);
          r.free_fragment_sizes.push_back(s);
          left -= s;
        }
        std::sort(r.free_fragment_sizes.begin(), r.free_fragment_sizes.end(), std::greater<>());
        r.fragment_sizes = r.free_fragment_sizes;
        if (r.n_captured > 0) r.fragment_sizes.insert(r.fragment_sizes.begin(), r.n_captured);
        std::sort(r.fragment_sizes.begin(), r.fragment_sizes.end(), std::greater<>());
        r.n_fragments = static_cast<int>(r.fragment_sizes.size());
        r.largest_fragment_fraction = r.fragment_sizes.front() / 40.0;
        r.largest_free_fragment_fraction = r.free_fragment_sizes.empty() ? 0.0 : r.free_fragment_sizes.front() / 40.0;
        r.normalised_peak_size = 1.0;
        r.steps = 1000;
        rows.push_back(r);
      }
    }
  }
  io::H5Writer w(p);
  io::write_impact_table(w, rows);
  w.commit();
  return p;
}

// One case: M, SAC and free fraction over 6 output times with a KMC twin; two carrier types on a
// 5-pivot load grid; f_ref = 2 Hz in the stored config (the time axis in s).
fs::path pbm_file() {
  const auto p = scratch("pbm.h5");
  io::H5Writer w(p);
  const std::string g = "/pbm/blend";
  const auto tau = linspace(0.0, 5.0, 6);
  std::vector<double> m, sac, free, se;
  for (double t : tau) {
    m.push_back(1.0 - std::exp(-0.5 * t));
    sac.push_back(20.0 * (1.0 - std::exp(-0.4 * t)));
    free.push_back(std::exp(-0.3 * t));
    se.push_back(0.01);
  }
  w.write(g + "/time", tau);
  w.attribute(g + "/time", "unit", std::string("reference times (tau = f_ref t)"));
  w.write(g + "/mixing_index", m);
  w.write(g + "/sac_percent", sac);
  w.write(g + "/free_fraction", free);
  const std::vector<double> pivots{0, 1, 2, 4, 8};
  w.write(g + "/carrier_pivots", pivots);
  std::vector<double> dist;
  for (std::size_t i = 0; i < tau.size(); ++i) {
    const double s = std::min(1.0, tau[i] / 5.0);
    for (double share : {0.6, 0.4})
      for (std::size_t k = 0; k < pivots.size(); ++k)
        dist.push_back(share * (k == 0 ? 1.0 - s : s / 4.0));
  }
  w.write(g + "/carrier_distribution", dist, {tau.size(), 2 * pivots.size()});
  w.attribute(g, "n_carriers", 1e9);
  w.write(g + "/kmc/time", tau);
  w.write(g + "/kmc/mixing_index/mean", m);
  w.write(g + "/kmc/mixing_index/std_error", se);
  w.write(g + "/kmc/sac_percent/mean", sac);
  w.write(g + "/kmc/sac_percent/std_error", se);
  w.write(g + "/kmc/free_fraction/mean", free);
  w.write(g + "/kmc/free_fraction/std_error", se);
  w.attribute(g + "/kmc", "replicates", std::int64_t{8});
  w.attribute(g + "/kmc", "n_carriers", std::int64_t{50});
  w.write("/parameters/config_resolved", std::string("job = 'pbm'\nreference_frequency = 2.0\n"));
  w.write("/parameters/config_verbatim",
          std::string("job = \"pbm\"\n[population.carriers.smooth]\nfraction = 0.6\n[population.carriers.rough]\n"
                      "fraction = 0.4\n"));
  w.commit();
  return p;
}

// A mixer run in the layout of `admix mix`: settling to 1 ms, then mixing; St and Lambda for the map.
fs::path mix_file(const std::string& name, double st, double lambda, const std::string& regime, double rate) {
  const auto p = scratch(name);
  io::H5Writer w(p);
  const auto t = linspace(0.0, 5e-3, 6);
  std::vector<std::int64_t> step;
  for (std::size_t i = 0; i < t.size(); ++i) step.push_back(static_cast<std::int64_t>(1000 * i));
  auto series = [&](const std::string& n, auto f, const std::string& unit) {
    std::vector<double> v;
    for (double x : t) v.push_back(f(x));
    const std::string g = "/observables/mix/" + n;
    w.write(g + "/step", step);
    w.write(g + "/time", t);
    w.write(g + "/value", v);
    if (!unit.empty()) w.attribute(g + "/value", "unit", unit);
  };
  auto after = [](double x) { return std::max(0.0, x - 1e-3); };
  series("mixing_index", [&](double x) { return 1.0 - std::exp(-rate * after(x)); }, "");
  series("sac_percent", [&](double x) { return 10.0 * (1.0 - std::exp(-rate * after(x))); }, "%");
  series("coated_fraction", [&](double x) { return 1.0 - std::exp(-rate * after(x)); }, "");
  series("damage_ratio", [&](double x) { return 0.2 * after(x) / 4e-3; }, "");
  series("coordination_ratio", [&](double x) { return 1.0 - 0.1 * after(x) / 4e-3; }, "");
  series("free_fraction", [&](double x) { return std::exp(-rate * after(x)); }, "");
  series("contacts_drug_drug", [&](double x) { return 400.0 - 2e4 * after(x); }, "");
  series("contacts_drug_carrier", [&](double x) { return 5e4 * after(x); }, "");
  series("contacts_carrier_carrier", [](double x) { return 3.0 + 1e3 * x; }, "");
  series("free_clusters", [&](double x) { return 20.0 - 1e3 * after(x); }, "");
  series("largest_free_cluster", [](double) { return 20.0; }, "");
  series("carrier_lumps", [](double) { return 1.0; }, "");
  series("wall_work", [&](double x) { return 1e-9 * after(x) / 1e-3; }, "J");
  series("stokes_number", [&](double x) { return st * after(x) / 4e-3; }, "");
  series("ke_translational_carrier", [](double x) { return 1e-12 * (1.0 + 1e3 * x); }, "J");
  series("ke_rotational_carrier", [](double x) { return 1e-13 * (1.0 + 1e3 * x); }, "J");
  series("ke_translational_drug", [](double x) { return 1e-15 * (1.0 + 1e3 * x); }, "J");
  series("ke_rotational_drug", [](double) { return 0.0; }, "J");
  series("a_new_observable", [](double x) { return x * x; }, "m");
  std::vector<std::int64_t> load;
  for (std::size_t i = 0; i < t.size(); ++i)
    for (int c = 0; c < 12; ++c) load.push_back(static_cast<std::int64_t>(i * (c % 4)));
  w.write("/observables/mix/load/value", load, {t.size(), 12});
  const std::string cs = "/observables/mix/collision_stats/speed_by_class/";
  const std::vector<double> edges{0.0, 0.05, 0.1, 0.2, 0.5, 1.0};
  for (const auto& [cls, n] : std::map<std::string, std::int64_t>{{"carrier-carrier", 40}, {"carrier-wall", 90}}) {
    w.write(cs + cls + "/bin_edges_m_s", edges);
    w.write(cs + cls + "/probability", std::vector<double>{0.1, 0.4, 0.3, 0.2, 0.0});
    w.write(cs + cls + "/n_events", n);
  }
  w.write("/mix/summary/regime", regime);
  w.write("/mix/summary/stokes_number", st);
  w.write("/mix/summary/lambda", lambda);
  w.write("/mix/summary/drive_start_s", 1e-3);
  w.commit();
  return p;
}

fs::path dispersion_file() {
  const auto p = scratch("dispersion.h5");
  io::H5Writer w(p);
  const std::string g = "/dispersion/summary";
  w.write(g + "/carrier_names", std::vector<std::string>{"round", "long"});
  w.write(g + "/speeds_m_s", std::vector<double>{2.0, 4.0, 7.0});
  w.write(g + "/dispersion_ratio", std::vector<double>{0.1, 0.3, 0.6, 0.05, 0.2, 0.45}, {2, 3});
  w.write(g + "/energy_ratio", std::vector<double>{50, 200, 610, 40, 160, 490}, {2, 3});
  w.commit();
  return p;
}

// Two carriers, octahedra of 40 um and (stretched) 60 um, each filled with three sub-spheres.
fs::path carriers_file() {
  const auto p = scratch("carriers.h5");
  io::H5Writer w(p);
  w.write("/carriers/names", std::vector<std::string>{"round", "long"});
  const std::vector<std::int64_t> faces{0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5};
  for (const auto& [name, sx] : std::map<std::string, double>{{"round", 1.0}, {"long", 1.5}}) {
    const double r = 20e-6;
    const std::vector<double> v{sx * r, 0, 0, -sx * r, 0, 0, 0, r, 0, 0, -r, 0, 0, 0, r, 0, 0, -r};
    const std::string g = "/carriers/" + name;
    w.write(g + "/mesh/vertices_m", v, {6, 3});
    w.write(g + "/mesh/faces", faces, {8, 3});
    w.write(g + "/multisphere/offsets_m", std::vector<double>{-sx * 6e-6, 0, 0, 0, 0, 0, sx * 6e-6, 0, 0}, {3, 3});
    w.write(g + "/multisphere/radii_m", std::vector<double>{8e-6, 10e-6, 8e-6});
    w.write(g + "/metrics/equivalent_diameter_m", 2 * r * std::cbrt(sx));
    w.write(g + "/metrics/sphericity", sx == 1.0 ? 0.85 : 0.8);
  }
  w.commit();
  return p;
}

struct Inputs {
  fs::path impacts, pbm, mix_a, mix_b, dispersion, carriers;
};

const Inputs& inputs() {
  static const Inputs in{impacts_file(),
                         pbm_file(),
                         mix_file("mix_a.h5", 40.0, 1.5, "sufficient", 800.0),
                         mix_file("mix_b.h5", 2.0, 0.5, "insufficient-jamming", 300.0),
                         dispersion_file(),
                         carriers_file()};
  return in;
}

// Per PNG below `root` ("<folder>/<name>"): the standard deviation of its RGB values and its
// number of distinct colours, read by matplotlib's PNG reader (not the code under test), for all
// plots in one interpreter start.
std::map<std::string, std::pair<double, int>> pixel_stats(const fs::path& root) {
  const auto out = scratch("pixels.txt");
  const std::string cmd =
      "/usr/bin/python3 -c \"import sys, os, numpy as np, matplotlib.image as im\n"
      "for d in sorted(os.listdir(sys.argv[1])):\n"
      "    for n in sorted(os.listdir(os.path.join(sys.argv[1], d))):\n"
      "        a = (im.imread(os.path.join(sys.argv[1], d, n))[..., :3] * 255).astype(np.int64)\n"
      "        print(d + '/' + n, float(a.std() / 255), np.unique(a[..., 0] * 65536 + a[..., 1] * 256 + a[..., 2]).size)\" '" +
      root.string() + "' > '" + out.string() + "'";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::map<std::string, std::pair<double, int>> stats;
  std::ifstream in(out);
  std::string name;
  double sd = 0;
  int colours = 0;
  while (in >> name >> sd >> colours) stats[name] = {sd, colours};
  return stats;
}

// Runs `admix plot KIND FILES -o ROOT/KIND --json`; returns the PNG names it should have written.
std::vector<std::string> plot_into(const fs::path& root, const std::string& kind, const std::vector<fs::path>& files,
                                   const std::vector<std::string>& expected, const std::vector<std::string>& extra = {}) {
  std::vector<std::string> args{"plot", kind};
  for (const auto& f : files) args.push_back(f.string());
  args.insert(args.end(), {"-o", (root / kind).string(), "--json"});
  args.insert(args.end(), extra.begin(), extra.end());
  const CliResult r = admix(args);
  EXPECT_EQ(r.code, 0) << kind << ": " << r.err;
  EXPECT_NE(r.out.find("\"n_plots\": " + std::to_string(expected.size())), std::string::npos) << r.out;
  EXPECT_EQ(r.err.find("Traceback"), std::string::npos) << r.err;
  std::vector<std::string> names;
  for (const auto& n : expected) names.push_back(kind + "/" + n);
  return names;
}

TEST(PlotCommand, EveryResultKindGivesNonBlankPngs) {
  if (!have_python()) GTEST_SKIP() << "/usr/bin/python3 lacks matplotlib, h5py or scipy";
  const Inputs& in = inputs();
  const auto root = scratch("plots");
  fs::remove_all(root);
  fs::create_directories(root);
  std::vector<std::string> expected;
  auto add = [&](std::vector<std::string> names) { expected.insert(expected.end(), names.begin(), names.end()); };
  add(plot_into(root, "impacts", {in.impacts}, {"impacts_capture_delta.png", "impacts_fragments.png"},
                {"--x", "delta"}));
  add(plot_into(root, "pbm", {in.pbm}, {"pbm_blend_blend.png", "pbm_blend_load.png"}));
  add(plot_into(root, "mix", {in.mix_a},
                {"mix_blend.png", "mix_structure.png", "mix_energy.png", "mix_collisions.png", "mix_other.png"}));
  add(plot_into(root, "compare", {in.mix_a, in.mix_b, in.pbm}, {"compare.png"}));
  add(plot_into(root, "regime-map", {in.mix_a, in.mix_b}, {"regime_map.png"}));
  add(plot_into(root, "dispersion", {in.dispersion}, {"dispersion.png"}));
  add(plot_into(root, "carriers", {in.carriers}, {"carriers_gallery.png", "carriers_sections.png"}));
  const auto stats = pixel_stats(root);
  EXPECT_EQ(stats.size(), expected.size()) << "PNGs other than the listed ones were written";
  for (const auto& name : expected) {
    const auto it = stats.find(name);
    ASSERT_NE(it, stats.end()) << name << " missing";
    EXPECT_GT(it->second.first, 0.03) << name << ": nearly one colour";
    EXPECT_GT(it->second.second, 50) << name << ": too few colours to hold a plot";
  }
}

// The error, the exit code 2 and nothing written: no output folder, no temporary folder.
void expect_refused(const std::string& kind, const fs::path& file, const std::string& says) {
  const auto dir = scratch("refused_" + kind);
  fs::remove_all(dir);
  const CliResult r = admix({"plot", kind, file.string(), "-o", dir.string()});
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find(file.string()), std::string::npos) << "the error must name the file: " << r.err;
  EXPECT_NE(r.err.find(says), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("Traceback"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir)) << "an output folder was left behind";
  for (const auto& e : fs::directory_iterator(dir.parent_path()))
    EXPECT_EQ(e.path().filename().string().find(".refused_" + kind + ".tmp"), std::string::npos)
        << "temporary folder left behind: " << e.path();
}

TEST(PlotCommand, WrongKindTruncatedOrForeignFilesAreLocatedInputErrors) {
  if (!have_python()) GTEST_SKIP() << "/usr/bin/python3 lacks matplotlib, h5py or scipy";
  const Inputs& in = inputs();
  // A population balance asked for as impacts: the message says what the file holds instead.
  expect_refused("impacts", in.pbm, "population balance");
  // The first half of a result file, as a killed copy leaves it.
  const auto cut = scratch("truncated.h5");
  {
    std::ifstream src(in.impacts, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(src)), std::istreambuf_iterator<char>());
    std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  }
  expect_refused("impacts", cut, "cannot open HDF5 file (truncated or damaged?)");
  const auto text = scratch("notes.h5");
  std::ofstream(text) << "not an HDF5 file\n";
  expect_refused("mix", text, "not an HDF5 file");
  // A missing file is refused before Python starts.
  const CliResult r = admix({"plot", "pbm", scratch("absent.h5").string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("absent.h5: no such file"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace admix::pipeline

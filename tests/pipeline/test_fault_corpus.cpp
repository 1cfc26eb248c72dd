// SPDX-License-Identifier: MIT
// The bad-input corpus: one case per class of bad input (a config problem the schema finds, a
// rule across keys, conflicting keys, an input file missing, truncated, not HDF5 or of the wrong
// kind, an output that cannot be written, a bad command line). Each case runs as `admix config
// check` (config cases) and as the run itself, both in this process, and must exit with code 2,
// name the problem where it is (file:line:col and key, or the file), leave the folder as it was
// (nothing written, the earlier result at -o byte for byte) and, for config cases, report the same
// problem from check and run.
#include "command_support.hpp"

#include "pipeline/commands/registry.hpp"
#include "pipeline/io/h5.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <regex>
#include <set>
#include <sstream>

namespace fs = std::filesystem;
namespace ts = admix::pipeline::test_support;

namespace {

const std::string kEarlier = "an earlier result: must survive every failed run\n";

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void write(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

// Every file below `dir` with its bytes.
std::map<std::string, std::string> contents(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    out[fs::relative(e.path(), dir).string()] = e.is_regular_file() ? slurp(e.path()) : std::string("<folder>");
  return out;
}

// An HDF5 file holding one dataset under `group` (a file of the wrong kind for every reader
// that wants something else).
void write_hdf5(const fs::path& p, const std::string& group) {
  admix::pipeline::io::H5Writer w(p);
  w.write(group + "/x", std::vector<double>{1.0, 2.0, 3.0});
  w.commit();
}

// A real HDF5 file cut in half (its signature is intact).
void write_truncated_hdf5(const fs::path& p) {
  write_hdf5(p, "/agglomerate");
  const std::string bytes = slurp(p);
  write(p, bytes.substr(0, bytes.size() / 2));
}

// Every "error:" line names where: file:line:col (line > 0), a --set, or a file and a key.
::testing::AssertionResult all_located(const std::string& err) {
  static const std::regex located(R"(^error: (--set |[^:\s][^:]*:[1-9][0-9]*:[0-9]+: |[^:\s][^:]*: key '))");
  std::istringstream lines(err);
  int errors = 0;
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("error:", 0) != 0) continue;
    ++errors;
    if (!std::regex_search(line, located)) return ::testing::AssertionFailure() << "not located: " << line;
  }
  if (errors == 0) return ::testing::AssertionFailure() << "no error line in: " << err;
  return ::testing::AssertionSuccess();
}

const std::string kCollide = "job = \"collide\"\nmode = \"impact\"\nspeed = \"0.1 m/s\"\n[projectile]\nradius = \"2.5 um\"\n";
const std::string kAgglomerate = "job = \"agglomerate\"\n[agglomerate]\nn_primaries = 10\n";
const std::string kImpact = "job = \"impact\"\n[agglomerate]\nn_primaries = 10\n[impact]\nspeeds = [1.0]\nn_directions = 2\n";
const std::string kDispersion =
    "job = \"dispersion\"\n[carrier]\nradius = \"20 um\"\n[dispersion]\nn_drug = 20\nspeeds = [2.0]\n";
const std::string kPbm =
    "job = \"pbm\"\n[output]\ntimes = [1.0]\n[population]\nn_carriers = 1e12\n[population.carriers.lactose]\n"
    "first_layer_capacity = -1.0\n[population.clusters]\nsizes = [20]\nper_carrier = [2.0]\n[rates]\nimpact = 1.0\n"
    "[[kernels.groups]]\nn_primaries = 20\ncapture_family = \"zero_one_inflated_beta\"\ncapture_p1 = 1.0\n";
const std::string kCarriers = "job = \"carriers\"\n[carriers.a]\nshape = \"sphere\"\n";

struct Case {
  Case(std::string name_, std::string config_, std::vector<std::string> expect_,
       std::function<void(const fs::path&)> setup_ = nullptr, std::vector<std::string> run_ = {}, bool check_ = true)
      : name(std::move(name_)), config(std::move(config_)), expect(std::move(expect_)), setup(std::move(setup_)),
        run(std::move(run_)), check(check_) {}
  std::string name;
  std::string config;               // the config text (empty: the case takes no config)
  std::vector<std::string> expect;  // in the run's stderr (and check's); "@" stands for the case's folder
  std::function<void(const fs::path&)> setup;  // extra files in the case's folder
  std::vector<std::string> run;     // the run's arguments ("@" the folder, "CFG" the config); empty: JOB CFG -o OUT
  bool check;                       // also `admix config check CFG`
};

std::string with_dir(std::string s, const fs::path& dir) {
  for (std::size_t at; (at = s.find('@')) != std::string::npos;) s.replace(at, 1, dir.string());
  return s;
}

std::vector<Case> corpus() {
  const std::string impact_with = "job = \"impact\"\n[impact]\nspeeds = [1.0]\n[agglomerate]\n";  // file on line 5
  return {
      // The schema.
      {"toml_syntax", kCollide + "density = \n", {"toml_syntax.toml:6:"}},
      {"unknown_key", kCollide + "colour = 3\n", {"unknown_key.toml:6:1: key 'projectile.colour': unknown key"}},
      {"wrong_type", kCollide + "density = true\n", {"wrong_type.toml:6:11: key 'projectile.density'"}},
      {"out_of_range", kCollide + "poisson_ratio = 0.7\n", {"out_of_range.toml:6:17: key 'projectile.poisson_ratio'"}},
      {"bad_unit", kCollide + "density = \"5 kg\"\n", {"bad_unit.toml:6:11: key 'projectile.density': bad quantity"}},
      {"duplicate_key", kCollide + "radius = 1e-6\n", {"duplicate_key.toml:6:"}},
      {"not_finite", "job = \"collide\"\nspeed = nan\n", {"not_finite.toml:2:9: key 'speed': value is not finite"}},
      {"bad_choice", "job = \"collide\"\nmode = \"bounce\"\n", {"bad_choice.toml:2:8: key 'mode': 'bounce' is not one of"}},
      {"empty_config", "# nothing here\n", {"empty_config.toml:1:1: the config is empty"}, nullptr, {"run", "CFG"}},
      {"unknown_job", "job = \"nope\"\n", {"unknown_job.toml:1:1: key 'job': no subcommand runs job 'nope' (jobs: "},
       nullptr, {"run", "CFG"}},
      {"job_not_a_string", "job = 3\n", {"job_not_a_string.toml:1:7: key 'job': expected a string"}, nullptr,
       {"run", "CFG"}},
      {"missing_job", "[projectile]\nradius = 1e-6\n", {"missing_job.toml:1:1: key 'job'"}, nullptr, {"run", "CFG"}},
      {"integer_beyond_32_bits", "job = \"agglomerate\"\n[agglomerate]\nn_primaries = 4294967316\n",
       {"integer_beyond_32_bits.toml:3:15: key 'agglomerate.n_primaries': value 4294967316 must be <= 2147483647"}},
      {"integer_1e12", "job = \"agglomerate\"\n[agglomerate]\nn_primaries = 1000000000000\n",
       {"integer_1e12.toml:3:15: key 'agglomerate.n_primaries': value 1000000000000 must be <= 2147483647"}},
      {"float_for_integer", "job = \"agglomerate\"\n[agglomerate]\nn_primaries = 1e12\n",
       {"float_for_integer.toml:3:15: key 'agglomerate.n_primaries': expected an integer, got a float"}},
      {"impact_empty_speeds", "job = \"impact\"\n[impact]\nspeeds = []\n",
       {"impact_empty_speeds.toml:3:10: key 'impact.speeds': needs at least 1 entry"}},
      {"impact_directions_not_triples", kImpact + "directions = [1.0, 0.0]\n",
       {"impact_directions_not_triples.toml:7:14: key 'impact.directions': needs at least 3 entries"}},
      {"pbm_empty_times", [] { std::string t = kPbm; t.replace(t.find("[1.0]"), 5, "[]"); return t; }(),
       {"pbm_empty_times.toml:3:9: key 'output.times': needs at least 1 entry"}},
      {"pbm_unsorted_times", [] { std::string t = kPbm; t.replace(t.find("[1.0]"), 5, "[2.0, 1.0]"); return t; }(),
       {"pbm_unsorted_times.toml:3:9: key 'output.times': entries must increase"}},
      // Rules across keys.
      {"impact_zero_direction", kImpact + "direction = [0.0, 0.0, 0.0]\n",
       {"impact_zero_direction.toml:7:13: key 'impact.direction': needs three numbers, not all zero"}},
      {"impact_direction_and_directions", kImpact + "direction = [1.0, 0.0, 0.0]\ndirections = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0]\n",
       {"impact_direction_and_directions.toml:7:13: key 'impact.direction': conflicts with impact.directions"}},
      {"impact_more_directions_than_listed", kImpact + "directions = [1.0, 0.0, 0.0]\n",
       {"impact_more_directions_than_listed.toml:6:16: key 'impact.n_directions': exceeds the 1 directions"}},
      {"collide_dt_above_rayleigh", kCollide + "[dt]\n", {}},  // replaced below
      {"impact_dt_above_rayleigh", kImpact + "dt = \"1 s\"\n",
       {"impact_dt_above_rayleigh.toml:7:6: key 'impact.dt': 1 s is not below the Rayleigh time"}},
      {"agglomerate_target_packing", kAgglomerate + "target_packing_fraction = 0.1\n",
       {"agglomerate_target_packing.toml:4:27: key 'agglomerate.target_packing_fraction': must be 0 (off) or in [0.2, 0.64]"}},
      {"agglomerate_pull_without_adhesion", kAgglomerate + "pull_fraction = 0.1\n[primary]\nwork_of_adhesion = 0.0\n",
       {"agglomerate_pull_without_adhesion.toml:4:17: key 'agglomerate.pull_fraction': a centripetal pull"}},
      {"collide_sweep_bracket", "job = \"collide\"\nmode = \"sweep\"\n[sweep]\nv_min = \"2 m/s\"\nv_max = \"1 m/s\"\n",
       {"collide_sweep_bracket.toml:5:9: key 'sweep.v_max': the sweep needs v_min < v_max"}},
      {"pbm_fractions_sum", kPbm + "[population.carriers.lactose2]\nid = 1\nfraction = 0.5\n"
                                   "[population.carriers.lactose]\n",
       {}},  // replaced below
      {"pbm_check_lengths", kPbm + "[check]\nquantities = [\"mean_load\"]\nexpected = [1.0, 2.0]\n",
       {"pbm_check_lengths.toml:19:12: key 'check.expected': 2 expected values for 1 quantities"}},
      {"pbm_one_draw", kPbm + "[uncertainty]\ndraws = 1\n",
       {"pbm_one_draw.toml:18:9: key 'uncertainty.draws': a band needs at least 2 draws"}},
      {"carriers_modes_values", kCarriers + "shape = \"spectrum\"\n", {}},  // replaced below
      {"carriers_semi_axes_on_sphere", kCarriers + "semi_axes = [\"20 um\", \"10 um\", \"10 um\"]\n",
       {"carriers_semi_axes_on_sphere.toml:4:13: key 'carriers.a.semi_axes': semi_axes belong to shape = \"ellipsoid\""}},
      {"carriers_none", "job = \"carriers\"\nseed = 2\n", {"carriers_none.toml: key 'carriers': no [carriers.<name>] table"}},
      {"dispersion_empty_speeds", "job = \"dispersion\"\n[dispersion]\nspeeds = []\n",
       {"dispersion_empty_speeds.toml:3:10: key 'dispersion.speeds': needs at least 1 entry"}},
      {"dispersion_load_beyond_shell", "job = \"dispersion\"\n[carrier]\nradius = \"20 um\"\n[dispersion]\nn_drug = 100000\n",
       {"dispersion_load_beyond_shell.toml:5:10: key 'dispersion.n_drug': 100000 drug particles do not fit the placement "
        "shell of a 20 um carrier: it holds at most about 1108"}},
      {"dispersion_crush_fraction", kDispersion + "crush_fraction = 0.6\n",
       {"dispersion_crush_fraction.toml:7:18: key 'dispersion.crush_fraction': must be below 0.5"}},
      {"dispersion_units_with_drug_table", "job = \"dispersion\"\n[drug]\nradius = \"1 um\"\n[dispersion]\nunits_from = \"@/mix.h5\"\n",
       {"dispersion_units_with_drug_table.toml:2:", "key 'drug': with dispersion.units_from",
        "dispersion_units_with_drug_table.toml:5:14: key 'dispersion.units_from': @/mix.h5: no such file"}},
      {"fit_no_families", "job = \"fit\"\nfamilies = []\n", {"fit_no_families.toml:2:12: key 'families': needs at least 1 entry"}},
      // Conflicting keys.
      {"agglomerate_file_and_n_primaries", impact_with + "file = \"@/agg.h5\"\nn_primaries = 20\n",
       {"agglomerate_file_and_n_primaries.toml:6:15: key 'agglomerate.n_primaries': conflicts with agglomerate.file"},
       [](const fs::path& d) { write_hdf5(d / "agg.h5", "/agglomerate"); }},
      {"carrier_set_and_radius", "job = \"impact\"\n[carrier]\nset = \"@/set.toml\"\nradius = \"40 um\"\n",
       {"carrier_set_and_radius.toml:4:10: key 'carrier.radius': conflicts with carrier.set"},
       [](const fs::path& d) { write(d / "set.toml", kCarriers); }},
      {"kernels_file_and_groups", kPbm + "[kernels]\nfile = \"@/kernels.h5\"\n",
       {"kernels_file_and_groups.toml:13:", "key 'kernels.groups': conflicts with kernels.file"},
       [](const fs::path& d) { write_hdf5(d / "kernels.h5", "/kernels"); }},
      // Input files.
      {"agglomerate_file_missing", impact_with + "file = \"@/none.h5\"\n",
       {"agglomerate_file_missing.toml:5:8: key 'agglomerate.file': @/none.h5: no such file"}},
      {"agglomerate_file_not_hdf5", impact_with + "file = \"@/text.h5\"\n",
       {"agglomerate_file_not_hdf5.toml:5:8: key 'agglomerate.file': @/text.h5: not an HDF5 file"},
       [](const fs::path& d) { write(d / "text.h5", "x = 1\n"); }},
      {"agglomerate_file_truncated", impact_with + "file = \"@/cut.h5\"\n",
       {"agglomerate_file_truncated.toml:5:8: key 'agglomerate.file': @/cut.h5: cannot open HDF5 file (truncated or damaged?)"},
       [](const fs::path& d) { write_truncated_hdf5(d / "cut.h5"); }},
      {"agglomerate_file_wrong_kind", impact_with + "file = \"@/pbm.h5\"\n",
       {"agglomerate_file_wrong_kind.toml:5:8: key 'agglomerate.file': ", "has no group /agglomerate"},
       [](const fs::path& d) { write_hdf5(d / "pbm.h5", "/pbm"); }},
      {"carrier_set_missing", "job = \"impact\"\n[carrier]\nset = \"@/none.h5\"\n",
       {"carrier_set_missing.toml:3:7: key 'carrier.set': @/none.h5: file not found"}},
      {"carrier_set_wrong_kind", "job = \"impact\"\n[carrier]\nset = \"@/agg.h5\"\n",
       {"carrier_set_wrong_kind.toml:3:7: key 'carrier.set': ", "not a carrier set"},
       [](const fs::path& d) { write_hdf5(d / "agg.h5", "/agglomerate"); }},
      {"carrier_set_unknown_name", "job = \"impact\"\n[carrier]\nset = \"@/set.toml\"\nnames = [\"cube\"]\n",
       {"carrier_set_unknown_name.toml:4:9: key 'carrier.names': @/set.toml: unknown carrier 'cube' (the set has: a)"},
       [](const fs::path& d) { write(d / "set.toml", kCarriers); }},
      {"carrier_set_config_bad", "job = \"impact\"\n[carrier]\nset = \"@/set.toml\"\n",
       {"@/set.toml:3:1: key 'carriers.a.colour': unknown key"},
       [](const fs::path& d) { write(d / "set.toml", "job = \"carriers\"\n[carriers.a]\ncolour = 1\n"); }},
      {"pbm_kernels_file_missing", "job = \"pbm\"\n[output]\ntimes = [1.0]\n[kernels]\nfile = \"@/none.h5\"\n",
       {"pbm_kernels_file_missing.toml:5:8: key 'kernels.file': no such file"}},
      {"fit_input_missing", "job = \"fit\"\ninputs = [\"@/none.h5\"]\n",
       {"fit_input_missing.toml:2:10: key 'inputs': @/none.h5: no such impact table"}},
      {"fit_input_wrong_kind", "job = \"fit\"\ninputs = [\"@/agg.h5\"]\n",
       {"fit_input_wrong_kind.toml:2:10: key 'inputs': @/agg.h5: no impact table"},
       [](const fs::path& d) { write_hdf5(d / "agg.h5", "/agglomerate"); }},
      {"pipeline_stage_config_missing", "job = \"pipeline\"\n[impact]\nconfig = \"@/none.toml\"\n",
       {"pipeline_stage_config_missing.toml:3:10: key 'impact.config': @/none.toml: no such config file"}, nullptr,
       {"pipeline", "CFG", "-o", "@/stages"}},
      {"pipeline_stage_config_bad", "job = \"pipeline\"\n[agglomerate]\nconfig = \"@/agg.toml\"\n",
       {"@/agg.toml:3:15: key 'agglomerate.n_primaries': value 0 must be >= 1"},
       [](const fs::path& d) { write(d / "agg.toml", "job = \"agglomerate\"\n[agglomerate]\nn_primaries = 0\n"); },
       {"pipeline", "CFG", "-o", "@/stages"}},
      {"set_unknown_key", kCollide, {"error: --set colour=3: key 'colour': unknown key"}, nullptr,
       {"collide", "CFG", "--set", "colour=3", "-o", "@/out.h5"}, false},
      {"set_bad_value", kCollide, {"error: --set speed=-1: key 'speed': value -1 m/s must be > 0 m/s"}, nullptr,
       {"collide", "CFG", "--set", "speed=-1", "-o", "@/out.h5"}, false},
      // Outputs.
      {"output_is_a_folder", kCollide, {"output @/sub: is a folder"}, [](const fs::path& d) { fs::create_directory(d / "sub"); },
       {"collide", "CFG", "-o", "@/sub"}, false},
      {"output_folder_missing", kCollide, {"output @/none/out.h5: no such folder @/none"}, nullptr,
       {"collide", "CFG", "-o", "@/none/out.h5"}, false},
      // Inputs on the command line.
      {"export_vtk_not_hdf5", "", {"error: @/text.h5: not an HDF5 file"},
       [](const fs::path& d) { write(d / "text.h5", "x = 1\n"); }, {"export-vtk", "@/text.h5", "-o", "@/vtk"}, false},
      {"export_vtk_truncated", "", {"error: @/cut.h5: cannot open HDF5 file (truncated or damaged?)"},
       [](const fs::path& d) { write_truncated_hdf5(d / "cut.h5"); }, {"export-vtk", "@/cut.h5", "-o", "@/vtk"}, false},
      {"export_vtk_wrong_kind", "", {"error: @/pbm.h5: no /particles or /carriers meshes to export"},
       [](const fs::path& d) { write_hdf5(d / "pbm.h5", "/pbm"); }, {"export-vtk", "@/pbm.h5", "-o", "@/vtk"}, false},
      {"plot_truncated", "", {"error: @/cut.h5: cannot open HDF5 file (truncated or damaged?)"},
       [](const fs::path& d) { write_truncated_hdf5(d / "cut.h5"); }, {"plot", "kernels", "@/cut.h5", "-o", "@/plots"}, false},
      {"plot_not_hdf5", "", {"error: @/text.h5: not an HDF5 file"}, [](const fs::path& d) { write(d / "text.h5", "x\n"); },
       {"plot", "impacts", "@/text.h5", "-o", "@/plots"}, false},
      {"fit_table_not_hdf5", "", {"error: @/text.h5: not an HDF5 file"}, [](const fs::path& d) { write(d / "text.h5", "x\n"); },
       {"fit", "@/text.h5", "-o", "@/out.h5"}, false},
  };
}

// Cases whose text is easiest to state after the list.
void patch(std::vector<Case>& cases) {
  for (Case& c : cases) {
    if (c.name == "collide_dt_above_rayleigh") {
      c.config = kCollide.substr(0, kCollide.find("[projectile]")) + "dt = \"1 s\"\n[projectile]\nradius = \"2.5 um\"\n";
      c.expect = {"collide_dt_above_rayleigh.toml:4:6: key 'dt': 1 s is not below the Rayleigh time"};
    } else if (c.name == "pbm_fractions_sum") {
      std::string t = kPbm;
      t.replace(t.find("first_layer_capacity = -1.0\n"), 28, "first_layer_capacity = -1.0\nfraction = 0.5\n");
      c.config = t;
      c.expect = {"pbm_fractions_sum.toml:6:", "key 'population.carriers': carrier type fractions sum to 0.5, not 1"};
    } else if (c.name == "carriers_modes_values") {
      c.config = "job = \"carriers\"\n[carriers.a]\nmodes = [2, 3]\nvalues = [0.1]\n";
      c.expect = {"carriers_modes_values.toml:4:10: key 'carriers.a.values': 1 values for 2 modes"};
    }
  }
}

TEST(FaultCorpus, EveryClassExitsWithCode2LocatedAndWritesNothing) {
  std::vector<Case> cases = corpus();
  patch(cases);
  EXPECT_GE(cases.size(), 40u);
  std::set<std::string> names;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    ASSERT_TRUE(names.insert(c.name).second) << "two cases named " << c.name;
    const fs::path dir = ts::scratch_file("fault_corpus", c.name);
    fs::remove_all(dir);
    fs::create_directories(dir);
    const fs::path cfg = dir / (c.name + ".toml");
    if (!c.config.empty()) write(cfg, with_dir(c.config, dir));
    if (c.setup) c.setup(dir);
    write(dir / "out.h5", kEarlier);
    const auto before = contents(dir);

    std::vector<std::string> args = c.run;
    if (args.empty()) {
      const std::string job = c.config.substr(7, c.config.find('"', 7) - 7);
      args = {job, "CFG", "-o", "@/out.h5"};
    }
    for (auto& a : args) a = a == "CFG" ? cfg.string() : with_dir(a, dir);
    const auto run = ts::admix(args);
    EXPECT_EQ(run.code, 2) << run.err;
    for (const auto& e : c.expect) EXPECT_NE(run.err.find(with_dir(e, dir)), std::string::npos) << e << "\nnot in:\n" << run.err;
    EXPECT_NE(run.err.find("nothing was written"), std::string::npos) << run.err;
    EXPECT_EQ(run.err.find("Traceback"), std::string::npos) << run.err;
    if (c.check) {
      EXPECT_TRUE(all_located(run.err));
    }
    EXPECT_EQ(contents(dir), before) << "the failed run changed its folder";
    EXPECT_EQ(slurp(dir / "out.h5"), kEarlier);

    if (c.check && !c.config.empty()) {
      const auto check = ts::admix({"config", "check", cfg.string()});
      EXPECT_EQ(check.code, 2) << check.err;
      for (const auto& e : c.expect)
        EXPECT_NE(check.err.find(with_dir(e, dir)), std::string::npos) << e << "\nnot in check's:\n" << check.err;
      EXPECT_TRUE(all_located(check.err));
      EXPECT_EQ(contents(dir), before);
    }
  }
}

// A file with several problems of different kinds (schema, rule across keys, input file) lists
// them all in one round, from check and from the run alike.
TEST(FaultCorpus, OneRoundReportsEveryProblem) {
  const fs::path dir = ts::scratch_file("fault_corpus", "one_round");
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path cfg = dir / "four.toml";
  write(cfg, "job = \"impact\"\n[agglomerate]\nfile = \"" + (dir / "none.h5").string() +
                 "\"\n[impact]\nspeeds = []\ndirection = [0.0, 0.0, 0.0]\ngap = -1.0\n[carrier]\nset = \"" +
                 (dir / "none_set.h5").string() + "\"\n");
  for (const std::vector<std::string>& args : {std::vector<std::string>{"config", "check", cfg.string()},
                                               std::vector<std::string>{"impact", cfg.string(), "-o", (dir / "o.h5").string()}}) {
    const auto r = ts::admix(args);
    EXPECT_EQ(r.code, 2);
    for (const char* where : {"four.toml:3:8: key 'agglomerate.file'", "four.toml:5:10: key 'impact.speeds'",
                                     "four.toml:6:13: key 'impact.direction'", "four.toml:7:7: key 'impact.gap'",
                                     "four.toml:9:7: key 'carrier.set'"})
      EXPECT_NE(r.err.find(where), std::string::npos) << where << " not in:\n" << r.err;
    EXPECT_NE(r.err.find("admix: 5 input errors"), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(dir / "o.h5"));
}

}  // namespace

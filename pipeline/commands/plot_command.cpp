// SPDX-License-Identifier: MIT
// `admix plot WHAT FILE... [-o DIR] [--x speed|delta]`: PNG plots of results, drawn by
// pipeline/plots/admix_plot.py with Debian's matplotlib, h5py and scipy under /usr/bin/python3
// (the python3 first on the PATH may be another interpreter without them).
//   kernels     KERNELS.h5   per carrier and speed: fitted distributions against the data
//   impacts     IMPACTS.h5   capture and largest fragment against V or Delta; fragment sizes
//   pbm         PBM.h5       M, SAC, free fraction against time; the load distribution
//   mix         MIX.h5       the mixer's time series, f(V) per collision class, carrier loads
//   compare     FILE...      mixer runs and population balances overlaid (M, SAC, free drug)
//   regime-map  MIX.h5...    the St-Lambda map of mixer runs
//   dispersion  DISP.h5      dispersion ratio against V and the energy ratio eta
//   carriers    FILE.h5      a gallery of carrier surfaces and their central sections
// The script writes into a fresh temporary folder beside the output folder; only when it has
// finished are the PNGs moved into place, so a failed plot (a wrong kind of file, a truncated
// one) leaves nothing behind, not even an empty folder. Its one-line message names the file.
// JSON: n_plots, output (the folder), files (the PNG names, comma-separated).
#include "pipeline/commands/registry.hpp"
#include "pipeline/io/h5.hpp"
#include "pipeline/io/staged_folder.hpp"
#include "pipeline/plots/run_script.hpp"

#include <CLI/CLI.hpp>
#include <fmt/format.h>


#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <system_error>

namespace admix::pipeline {
namespace {

namespace fs = std::filesystem;

struct PlotArgs {
  std::string what;
  std::vector<std::string> files;
  std::string x = "speed";
};

using plots::kPython;

// The plot kinds and what each takes; the order is that of `admix plot --help`.
const std::vector<std::string>& plot_kinds() {
  static const std::vector<std::string> kinds{"kernels", "impacts", "pbm", "mix", "compare",
                                              "regime-map", "dispersion", "carriers"};
  return kinds;
}

// Removes the temporary folder on every way out of run_plot.
std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

// The script's message. It prints one line itself; should Python fail before its handler runs (a
// broken installation), keep only the last line of what it printed, never a traceback.
std::string script_message(const std::string& err, int code) {
  std::string s = trimmed(err);
  if (s.find("Traceback") != std::string::npos) {
    const auto nl = s.rfind('\n');
    s = fmt::format("the plot script failed (exit code {}): {}", code, nl == std::string::npos ? s : s.substr(nl + 1));
  }
  return s.empty() ? fmt::format("the plot script failed with exit code {}", code) : s;
}

// The HDF5 signature, at offset 0 or, after a user block, at 512, 1024, 2048, ... A file without it
// is refused before Python starts (a config or a CSV given by mistake).
bool has_hdf5_signature(const fs::path& p) {
  static constexpr char kSignature[8] = {'\x89', 'H', 'D', 'F', '\r', '\n', '\x1a', '\n'};
  std::ifstream in(p, std::ios::binary);
  const auto size = static_cast<std::uintmax_t>(fs::file_size(p));
  for (std::uintmax_t at = 0; at + 8 <= size; at = at == 0 ? 512 : 2 * at) {
    char head[8] = {};
    in.seekg(static_cast<std::streamoff>(at));
    if (!in.read(head, 8)) return false;
    if (std::equal(head, head + 8, kSignature)) return true;
  }
  return false;
}

fs::path default_folder(const PlotArgs& args) {
  const fs::path first(args.files.front());
  if (args.files.size() == 1) return first.parent_path() / (first.stem().string() + "_plots");
  return first.parent_path() / (args.what + "_plots");
}

int run_plot(const PlotArgs& args, const CommonOptions& opts) {
  for (const auto& f : args.files) {
    if (!fs::exists(f)) throw std::invalid_argument(fmt::format("{}: no such file", f));
    if (!fs::is_regular_file(f)) throw std::invalid_argument(fmt::format("{}: not a file", f));
    if (!has_hdf5_signature(f))
      throw std::invalid_argument(fmt::format("{}: not an HDF5 file (admix results are HDF5)", f));
    const io::H5Reader opened(f);  // a truncated or damaged file is refused here, before Python starts
  }
  const fs::path script = fs::path(ADMIX_SOURCE_DIR) / "pipeline" / "plots" / "admix_plot.py";
  if (!fs::exists(script)) throw std::runtime_error(fmt::format("plot script {} is missing", script.string()));
  if (!fs::exists(kPython))
    throw std::runtime_error(fmt::format("{} is missing (install python3-matplotlib, python3-h5py and python3-scipy)", kPython));
  const fs::path dir = opts.output.empty() ? default_folder(args) : opts.output;
  const io::StagedFolder tmp(dir);
  std::vector<std::string> script_args{args.what, tmp.path().string(), "--x", args.x};
  script_args.insert(script_args.end(), args.files.begin(), args.files.end());
  const plots::ScriptRun run = plots::run_python(script, script_args, tmp.path());
  if (run.code == 2) throw std::invalid_argument(script_message(run.err, run.code));
  if (run.code != 0) throw std::runtime_error(script_message(run.err, run.code));

  std::vector<std::string> names;
  std::istringstream listed(run.out);
  for (std::string line; std::getline(listed, line);)
    if (!line.empty() && fs::path(line).extension() == ".png" && fs::exists(tmp.path() / line)) names.push_back(line);
  if (names.empty()) throw std::runtime_error("the plot script wrote no PNG");
  tmp.publish(names);
  std::string text, joined;
  for (const auto& n : names) {
    text += (dir / n).string() + "\n";
    joined += (joined.empty() ? "" : ",") + n;
  }
  JsonLine json;
  json.add("n_plots", static_cast<std::int64_t>(names.size())).add("output", dir.string()).add("files", joined);
  emit(opts, json, (opts.quiet ? std::string() : text) +
                       fmt::format("wrote {} plot{} to {}", names.size(), names.size() == 1 ? "" : "s", dir.string()));
  return 0;
}

}  // namespace

Command make_plot_command() {
  auto args = std::make_shared<PlotArgs>();
  Command c;
  c.name = "plot";
  c.help = "PNG plots of results: plot kernels|impacts|pbm|mix|dispersion|carriers FILE, plot compare FILE..., "
           "plot regime-map MIX.h5...";
  c.extra_options = [args](CLI::App& app) {
    app.add_option("WHAT", args->what,
                   "kernels (fits against data), impacts (capture and fragments against V or Delta), pbm (M, SAC, "
                   "free drug, loads), mix (mixer time series), compare (mixer and PBM results overlaid), "
                   "regime-map (St-Lambda map of mixer runs), dispersion (against V and eta), carriers (gallery)")
        ->required()
        ->check(CLI::IsMember(plot_kinds()));
    app.add_option("FILE", args->files, "result files (HDF5); compare and regime-map take several")->required();
    app.add_option("--x", args->x, "impacts: horizontal axis, speed (V in m/s) or delta (collision number)")
        ->check(CLI::IsMember({"speed", "delta"}));
    app.footer("Output: -o DIR (default: <file stem>_plots beside the file; <what>_plots for several files).");
  };
  c.run_without_config = [args](const CommonOptions& opts) { return run_plot(*args, opts); };
  return c;
}

}  // namespace admix::pipeline

// SPDX-License-Identifier: MIT
// `admix plot kernels KERNELS.h5 [-o DIR]`: one PNG per kernel group (capture ratio and
// largest-fragment histograms with the fitted distribution and the BCa interval of the mean,
// fragment sizes with the power law), drawn by pipeline/plots/plot_kernels.py with Debian's
// matplotlib and h5py under /usr/bin/python3 (DESIGN.md §2: the python3 on the PATH may lack them).
// JSON: n_plots, output (the folder).
#include "pipeline/commands/registry.hpp"

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <spawn.h>
#include <sys/wait.h>

#include <filesystem>
#include <memory>
#include <stdexcept>

extern char** environ;

namespace admix::pipeline {
namespace {

struct PlotArgs {
  std::string what;
  std::string file;
};

constexpr const char* kPython = "/usr/bin/python3";

int run_plot(const PlotArgs& args, const CommonOptions& opts) {
  if (!std::filesystem::exists(args.file)) throw std::invalid_argument(fmt::format("{}: no such file", args.file));
  const std::filesystem::path script = std::filesystem::path(ADMIX_SOURCE_DIR) / "pipeline" / "plots" / "plot_kernels.py";
  if (!std::filesystem::exists(script)) throw std::runtime_error(fmt::format("plot script {} is missing", script.string()));
  if (!std::filesystem::exists(kPython)) throw std::runtime_error(fmt::format("{} is missing (install python3-matplotlib and python3-h5py)", kPython));
  std::filesystem::path dir = opts.output;
  if (dir.empty()) {
    dir = std::filesystem::path(args.file);
    dir.replace_extension("");
    dir += "_plots";
  }
  std::filesystem::create_directories(dir);
  std::vector<std::string> argv_s{kPython, script.string(), args.file, dir.string()};
  if (opts.quiet || opts.json) argv_s.emplace_back("--quiet");
  std::vector<char*> argv;
  for (auto& s : argv_s) argv.push_back(s.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, kPython, nullptr, nullptr, argv.data(), environ) != 0) {
    throw std::runtime_error(fmt::format("cannot start {}", kPython));
  }
  int status = 0;
  if (waitpid(pid, &status, 0) < 0 || !WIFEXITED(status)) throw std::runtime_error("the plot script did not finish");
  const int code = WEXITSTATUS(status);
  if (code == 2) throw std::invalid_argument(fmt::format("{}: no kernel sets to plot", args.file));
  if (code != 0) throw std::runtime_error(fmt::format("the plot script failed with exit code {}", code));
  std::int64_t n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().extension() == ".png") ++n;
  JsonLine json;
  json.add("n_plots", n).add("output", dir.string());
  emit(opts, json, fmt::format("wrote {} plots to {}", n, dir.string()));
  return 0;
}

}  // namespace

Command make_plot_command() {
  auto args = std::make_shared<PlotArgs>();
  Command c;
  c.name = "plot";
  c.help = "plots of results: plot kernels KERNELS.h5 (histograms with fitted densities and intervals)";
  c.extra_options = [args](CLI::App& app) {
    app.add_option("WHAT", args->what, "what to plot")->required()->check(CLI::IsMember({"kernels"}));
    app.add_option("FILE", args->file, "result file (HDF5)")->required();
  };
  c.run_without_config = [args](const CommonOptions& opts) { return run_plot(*args, opts); };
  return c;
}

}  // namespace admix::pipeline

// SPDX-License-Identifier: MIT
// `admix export-vtk RESULT.h5 [-o DIR]`: particle snapshots and carrier meshes for ParaView.
// The files are written into a staged folder (io::StagedFolder) and moved into DIR at the end.
#include "pipeline/commands/registry.hpp"
#include "pipeline/io/particle_snapshots.hpp"
#include "pipeline/io/staged_folder.hpp"

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <memory>

namespace admix::pipeline {

Command make_export_vtk_command() {
  auto input = std::make_shared<std::string>();
  Command c;
  c.name = "export-vtk";
  c.help = "write .vtp particles (radius, species, velocity) and carrier meshes with a .pvd time index";
  c.extra_options = [input](CLI::App& app) {
    app.add_option("RESULT", *input, "an admix HDF5 result file")->required()->check(CLI::ExistingFile);
  };
  c.run_without_config = [input](const CommonOptions& opts) {
    const std::filesystem::path in(*input);
    const std::filesystem::path dir = opts.output.empty() ? in.parent_path() / (in.stem().string() + "_vtk") : opts.output;
    // Written into a staged folder and moved into place at the end: a file of the wrong kind (or
    // truncated) leaves no folder behind.
    const io::StagedFolder staged(dir);
    const io::VtkExport e = io::export_vtk(in, staged.path());
    std::vector<std::string> names;
    for (const auto& f : e.files) names.push_back(f.filename().string());
    staged.publish(names);
    const std::filesystem::path pvd = dir / names.front();
    JsonLine j;
    j.add("pvd", pvd.string()).add("frames", e.frames).add("meshes", e.meshes);
    emit(opts, j, fmt::format("wrote {} particle frames and {} meshes; open {} in ParaView", e.frames, e.meshes,
                              pvd.string()));
    return 0;
  };
  return c;
}

}  // namespace admix::pipeline

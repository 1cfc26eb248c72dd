// SPDX-License-Identifier: MIT
// The subcommands of `admix`. Each lives in its own pipeline/commands/<name>_command.cpp, which
// defines its make_<name>_command(); registry.cpp lists them once.
#pragma once

#include "pipeline/commands/command.hpp"

#include <filesystem>
#include <vector>

namespace admix::pipeline {

// One declaration per subcommand (keep alphabetical); each is defined in
// pipeline/commands/<name>_command.cpp.
Command make_agglomerate_command();
Command make_carriers_command();
Command make_collide_command();
Command make_compare_command();
Command make_config_command();
Command make_dispersion_command();
Command make_export_vtk_command();
Command make_fit_command();
Command make_impact_command();
Command make_merge_command();
Command make_mix_command();
Command make_pipeline_command();
Command make_plan_command();
Command make_pbm_command();
Command make_plot_command();

// Every subcommand, in the order `admix --help` shows them.
std::vector<Command> all_commands();
// The subcommand named `name`, or nullptr.
const Command* find_command(const std::string& name);

// The subcommand that runs the config's top-level `job`; an unknown job is an InputError at its
// line, listing the jobs.
const Command* command_for_job(const std::filesystem::path& config_file);

// The result file must be writable before any work is done: a folder in its place, a missing
// parent folder or one without write permission is bad input (std::invalid_argument: exit 2,
// nothing written), not a failure after the whole run.
void check_output_file(const std::filesystem::path& out);

// Runs the command line. Exit codes: 0 success, 1 failed run, 2 bad input (all problems listed).
int run_cli(int argc, char** argv);

}  // namespace admix::pipeline

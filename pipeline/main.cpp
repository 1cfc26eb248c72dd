// SPDX-License-Identifier: MIT
// admix: the command-line entry. Each subcommand is registered in pipeline/commands/registry.cpp.
#include "pipeline/commands/registry.hpp"

int main(int argc, char** argv) { return admix::pipeline::run_cli(argc, argv); }

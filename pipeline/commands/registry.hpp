// SPDX-License-Identifier: MIT
// The subcommands of `admix`. Each lives in its own pipeline/commands/<name>_command.cpp and is
// listed once in registry.cpp.
#pragma once

namespace CLI {
class App;
}

namespace admix::pipeline {

int run_cli(int argc, char** argv);

}  // namespace admix::pipeline

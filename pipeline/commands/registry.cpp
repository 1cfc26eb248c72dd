// SPDX-License-Identifier: MIT
// The one table of admix subcommands (STYLE.md: one registry, no lists kept in sync by hand).
#include "pipeline/commands/registry.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>

namespace admix::pipeline {

int run_cli(int argc, char** argv) {
  CLI::App app{"admix: multi-scale simulator of adhesive mixing for dry powder inhalers"};
  app.set_version_flag("--version", std::string(ADMIX_VERSION));
  app.require_subcommand(1);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  return 0;
}

}  // namespace admix::pipeline

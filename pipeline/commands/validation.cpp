// SPDX-License-Identifier: MIT
// One validation for `admix config check` and the run (see validation.hpp).
#include "pipeline/commands/validation.hpp"

#include <algorithm>

namespace admix::pipeline {

config::Config validated(const Command& cmd, config::Loaded loaded) {
  std::vector<config::Diagnostic> all = std::move(loaded.errors);
  if (cmd.validate) {
    std::vector<config::Diagnostic> more;
    try {
      more = cmd.validate(loaded.config);
    } catch (const config::InputError& e) {
      more = e.diagnostics();
    } catch (const std::out_of_range&) {
      // A required key is missing, so the checks stopped; that key is reported already.
      if (all.empty()) throw;
    }
    for (auto& d : more) {
      const bool known = !d.key.empty() && std::any_of(all.begin(), all.end(), [&](const config::Diagnostic& e) {
        return e.key == d.key && e.file == d.file;
      });
      if (!known) all.push_back(std::move(d));
    }
  }
  if (!all.empty()) throw config::InputError(std::move(all));
  return std::move(loaded.config);
}

config::Config load_validated(const Command& cmd, const config::Schema& schema, const std::filesystem::path& file,
                              const std::vector<std::string>& overrides) {
  return validated(cmd, config::load_config_collect(schema, file, overrides));
}

}  // namespace admix::pipeline

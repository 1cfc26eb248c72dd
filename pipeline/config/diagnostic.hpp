// SPDX-License-Identifier: MIT
// Input errors: each names its file, line, column and key; they are collected and reported
// together, and the command line exits with code 2 (see pipeline/commands/registry.cpp).
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace admix::pipeline::config {

struct Diagnostic {
  std::string file;  // config file, "--set" for command-line overrides, or an item name
  int line = 0;      // 1-based; 0 when unknown
  int column = 0;
  std::string key;   // dotted key path, when there is one
  std::string message;

  // "file:line:col: key 'a.b': message"
  std::string to_string() const;
};

class InputError : public std::runtime_error {
 public:
  explicit InputError(std::vector<Diagnostic> diagnostics);
  explicit InputError(Diagnostic diagnostic);
  const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }

 private:
  std::vector<Diagnostic> diagnostics_;
};

}  // namespace admix::pipeline::config

// SPDX-License-Identifier: MIT
#include "command_support.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace admix::pipeline::test_support {

std::string run_json(const Command& cmd, const std::filesystem::path& config_file, const std::filesystem::path& out,
                     const std::vector<std::string>& overrides, int threads) {
  const config::Config cfg = config::load_config(cmd.schema(), config_file, overrides);
  CommonOptions opts;
  opts.config_file = config_file;
  opts.output = out;
  opts.json = true;
  opts.quiet = true;
  opts.threads = threads;
  ::testing::internal::CaptureStdout();
  int rc = -1;
  try {
    rc = cmd.run(cfg, opts);
  } catch (...) {
    ::testing::internal::GetCapturedStdout();
    throw;
  }
  const std::string text = ::testing::internal::GetCapturedStdout();
  EXPECT_EQ(rc, 0);
  const auto start = text.rfind('{');
  return start == std::string::npos ? std::string() : text.substr(start);
}

double json_number(const std::string& json, const std::string& key) {
  const std::string tag = "\"" + key + "\":";
  const auto p = json.find(tag);
  if (p == std::string::npos) {
    ADD_FAILURE() << "no " << key << " in " << json;
    return std::nan("");
  }
  return std::stod(json.substr(p + tag.size()));
}

std::filesystem::path scratch_file(const std::string& folder, const std::string& name) {
  const std::filesystem::path dir = std::filesystem::path(ADMIX_BINARY_DIR) / "test_scratch" / folder;
  std::filesystem::create_directories(dir);
  return dir / name;
}

}  // namespace admix::pipeline::test_support

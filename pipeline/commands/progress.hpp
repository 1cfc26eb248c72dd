// SPDX-License-Identifier: MIT
// Progress of long runs: on a terminal a single updating line with rate and ETA; otherwise a
// plain log line at most every `log_interval_s` seconds (DESIGN.md §9).
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

namespace admix::pipeline {

class Progress {
 public:
  Progress(std::string label, std::int64_t total, bool quiet = false, double log_interval_s = 10.0);
  ~Progress();
  // Thread-safe; call with the number of finished units.
  void update(std::int64_t done);
  void finish();

 private:
  std::string label_;
  std::int64_t total_;
  bool quiet_, tty_, finished_ = false;
  double log_interval_s_;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace admix::pipeline

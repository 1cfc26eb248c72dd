// SPDX-License-Identifier: MIT
#include "pipeline/commands/progress.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <mutex>
#include <unistd.h>

namespace admix::pipeline {
namespace {
std::mutex progress_mutex;

std::string clock_text(double s) {
  if (!(s >= 0) || s > 1e7) return "--:--";
  const long t = static_cast<long>(s + 0.5);
  return t >= 3600 ? fmt::format("{}:{:02}:{:02}", t / 3600, (t / 60) % 60, t % 60) : fmt::format("{:02}:{:02}", t / 60, t % 60);
}
}  // namespace

Progress::Progress(std::string label, std::int64_t total, bool quiet, double log_interval_s)
    : label_(std::move(label)), total_(total), quiet_(quiet), tty_(isatty(fileno(stderr)) != 0),
      log_interval_s_(log_interval_s), start_(std::chrono::steady_clock::now()), last_(start_) {}

Progress::~Progress() { finish(); }

void Progress::update(std::int64_t done) {
  if (quiet_ || total_ <= 0) return;
  const std::lock_guard lock(progress_mutex);
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_).count();
  if (since < (tty_ ? 0.2 : log_interval_s_) && done < total_) return;
  last_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double frac = static_cast<double>(done) / static_cast<double>(total_);
  const double eta = frac > 0 ? elapsed * (1.0 - frac) / frac : -1.0;
  const std::string text = fmt::format("{}: {}/{} ({:.0f}%), elapsed {}, ETA {}", label_, done, total_, 100.0 * frac,
                                       clock_text(elapsed), clock_text(eta));
  if (tty_) std::fprintf(stderr, "\r%s\033[K", text.c_str());
  else std::fprintf(stderr, "%s\n", text.c_str());
  std::fflush(stderr);
}

void Progress::finish() {
  if (finished_) return;
  finished_ = true;
  if (quiet_ || total_ <= 0) return;
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const std::lock_guard lock(progress_mutex);
  std::fprintf(stderr, "%s%s: done in %s\n", tty_ ? "\r\033[K" : "", label_.c_str(), clock_text(elapsed).c_str());
}

}  // namespace admix::pipeline

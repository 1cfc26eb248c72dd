// SPDX-License-Identifier: MIT
// Registry of temporary files removed on SIGINT and SIGTERM (temp_files.hpp). The table is fixed
// storage so that the handler touches no allocator: a slot's path is written before its flag is
// raised, and the handler reads only raised slots.
#include "pipeline/io/temp_files.hpp"

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstring>
#include <mutex>
#include <system_error>
#include <vector>

namespace admix::pipeline::io {
namespace {

constexpr int kSlots = 64;
constexpr std::size_t kPathMax = 4096;
char g_paths[kSlots][kPathMax];
std::atomic<bool> g_used[kSlots];
std::mutex g_mutex;

extern "C" void remove_and_reraise(int sig) {
  for (int i = 0; i < kSlots; ++i)
    if (g_used[i].load(std::memory_order_acquire)) ::unlink(g_paths[i]);
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

}  // namespace

void register_temp_file(const std::filesystem::path& path) {
  const std::string s = path.string();
  if (s.size() >= kPathMax) return;
  const std::lock_guard<std::mutex> lock(g_mutex);
  for (int i = 0; i < kSlots; ++i) {
    if (g_used[i].load(std::memory_order_relaxed)) continue;
    std::memcpy(g_paths[i], s.c_str(), s.size() + 1);
    g_used[i].store(true, std::memory_order_release);
    return;
  }
}

void unregister_temp_file(const std::filesystem::path& path) {
  const std::string s = path.string();
  const std::lock_guard<std::mutex> lock(g_mutex);
  for (int i = 0; i < kSlots; ++i)
    if (g_used[i].load(std::memory_order_relaxed) && std::strcmp(g_paths[i], s.c_str()) == 0) {
      g_used[i].store(false, std::memory_order_release);
      return;
    }
}

namespace {
std::vector<std::filesystem::path> g_byproducts;  // guarded by g_mutex
}  // namespace

void register_byproduct(const std::filesystem::path& path) {
  register_temp_file(path);
  const std::lock_guard<std::mutex> lock(g_mutex);
  g_byproducts.push_back(path);
}

void discard_byproducts() {
  std::vector<std::filesystem::path> files;
  {
    const std::lock_guard<std::mutex> lock(g_mutex);
    files.swap(g_byproducts);
  }
  for (const auto& f : files) {
    std::error_code ec;
    std::filesystem::remove(f, ec);
    unregister_temp_file(f);
  }
}

void keep_byproducts() {
  std::vector<std::filesystem::path> files;
  {
    const std::lock_guard<std::mutex> lock(g_mutex);
    files.swap(g_byproducts);
  }
  for (const auto& f : files) unregister_temp_file(f);
}

void remove_temp_files_on_signal() {
  static std::once_flag once;
  std::call_once(once, [] {
    std::signal(SIGINT, remove_and_reraise);
    std::signal(SIGTERM, remove_and_reraise);
  });
}

}  // namespace admix::pipeline::io

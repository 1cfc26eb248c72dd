// SPDX-License-Identifier: MIT
// Append-only journal of a sweep's finished tasks (sweep_journal.hpp), on POSIX file calls:
// O_APPEND and one write per entry, so that entries are never rewritten.
#include "pipeline/io/sweep_journal.hpp"

#include "pipeline/commands/command.hpp"
#include "pipeline/io/temp_files.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <fmt/format.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>

namespace admix::pipeline::io {
namespace {

constexpr const char* kHeader = "admix sweep journal 1\n";
constexpr std::uint64_t kEntryMagic = 0x5952544e45584d41ull;  // "AMXENTRY"

template <class T>
void put(std::string& out, const T& v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof v);
}

std::string header_bytes(const std::string& command, std::uint64_t hash, std::int64_t tasks) {
  std::string h = kHeader;
  h += command + "\n";
  put(h, hash);
  put(h, tasks);
  return h;
}

void write_all(int fd, const std::string& bytes, const std::filesystem::path& file) {
  std::size_t at = 0;
  while (at < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + at, bytes.size() - at);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw std::runtime_error(fmt::format("cannot write the sweep journal {}: {}", file.string(), std::strerror(errno)));
    at += static_cast<std::size_t>(n);
  }
}

int open_append(const std::filesystem::path& file) {
  const int fd = ::open(file.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error(fmt::format("cannot open the sweep journal {}: {}", file.string(), std::strerror(errno)));
  return fd;
}

}  // namespace

SweepJournal::SweepJournal(std::filesystem::path file, const std::string& command, std::uint64_t hash,
                           std::int64_t tasks)
    : file_(std::move(file)) {
  const std::filesystem::path tmp = file_.string() + ".tmp-" + std::to_string(::getpid());
  {
    const TempFileGuard guard(tmp);
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) throw std::runtime_error(fmt::format("cannot create the sweep journal {}: {}", tmp.string(), std::strerror(errno)));
    try {
      write_all(fd, header_bytes(command, hash, tasks), tmp);
    } catch (...) {
      ::close(fd);
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      throw;
    }
    ::close(fd);
    std::filesystem::rename(tmp, file_);
  }
  fd_ = open_append(file_);
}

SweepJournal::SweepJournal(std::filesystem::path file, const std::string& command, std::uint64_t hash,
                           std::int64_t tasks, std::map<std::int64_t, std::vector<std::uint8_t>>& finished)
    : file_(std::move(file)) {
  std::ifstream in(file_, std::ios::binary);
  if (!in) throw std::invalid_argument(fmt::format("{}: cannot read the sweep journal", file_.string()));
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string head = header_bytes(command, hash, tasks);
  if (bytes.rfind(kHeader, 0) != 0) throw std::invalid_argument(fmt::format("{}: not an admix sweep journal", file_.string()));
  if (bytes.compare(std::strlen(kHeader), command.size() + 1, command + "\n") != 0)
    throw std::invalid_argument(fmt::format("{}: a journal of another command (this is `admix {}`)", file_.string(), command));
  if (bytes.size() < head.size() || bytes.compare(0, head.size(), head) != 0)
    throw std::invalid_argument(fmt::format(
        "{}: the journal was written for another sweep (the resolved configs, or the shares of --shard, differ); resume "
        "with the config, --set and --shard of the run",
        file_.string()));
  // Whole entries, up to the first torn or corrupt one.
  std::size_t at = head.size(), good = at;
  auto take = [&](auto& v) {
    if (bytes.size() - at < sizeof v) return false;
    std::memcpy(&v, bytes.data() + at, sizeof v);
    at += sizeof v;
    return true;
  };
  for (;;) {
    std::uint64_t magic = 0, n = 0, check = 0;
    std::int64_t task = 0;
    if (!take(magic) || magic != kEntryMagic || !take(task) || !take(n) || n > bytes.size() - at) break;
    const std::string_view body(bytes.data() + at, static_cast<std::size_t>(n));
    at += static_cast<std::size_t>(n);
    if (!take(check) || check != fnv1a(body) || task < 0 || task >= tasks) break;
    finished[task].assign(body.begin(), body.end());
    good = at;
  }
  if (good < bytes.size()) std::filesystem::resize_file(file_, good);  // drop the torn tail before appending
  fd_ = open_append(file_);
}

SweepJournal::~SweepJournal() {
  if (fd_ >= 0) ::close(fd_);
}

void SweepJournal::append(std::int64_t task, const std::vector<std::uint8_t>& outcome) {
  std::string entry;
  entry.reserve(outcome.size() + 32);
  put(entry, kEntryMagic);
  put(entry, task);
  put(entry, static_cast<std::uint64_t>(outcome.size()));
  entry.append(reinterpret_cast<const char*>(outcome.data()), outcome.size());
  put(entry, fnv1a(std::string_view(reinterpret_cast<const char*>(outcome.data()), outcome.size())));
  const std::lock_guard<std::mutex> lock(mutex_);
  write_all(fd_, entry, file_);
}

void SweepJournal::remove() {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  std::error_code ec;
  std::filesystem::remove(file_, ec);
}

}  // namespace admix::pipeline::io

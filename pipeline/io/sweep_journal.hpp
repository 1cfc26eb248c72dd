// SPDX-License-Identifier: MIT
// The journal of a sweep (impacts, dispersion carriers): each task's outcome is stored as soon as
// it finishes, so that a run killed at any moment keeps what it finished and `--resume JOURNAL`
// runs only the rest. The journal lies beside the result (<result>.ckpt) and is removed once the
// result is committed.
//
// Layout: the header line "admix sweep journal 1\n", the command's name, the hash of the sweep
// (its resolved config and share: a journal resumes only the same sweep) and the task count,
// then one entry per finished task, appended:
//   u64 magic, i64 task, u64 n, n bytes of outcome, u64 FNV-1a of those bytes.
// The header is written under a temporary name and renamed into place; an entry is appended with
// one write and never touched again, so a kill leaves at most a torn last entry, which the
// reader recognises by its length or checksum and drops (and a resumed run cuts off).
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace admix::pipeline::io {

class SweepJournal {
 public:
  // Starts a journal at `file`, replacing one of an earlier run there.
  SweepJournal(std::filesystem::path file, const std::string& command, std::uint64_t hash, std::int64_t tasks);
  // Continues the journal at `file`: fills `finished` (task -> outcome bytes) from its whole
  // entries. Throws std::invalid_argument (bad input, exit 2) naming the file when it is not a
  // journal, or one of another command, config or share.
  SweepJournal(std::filesystem::path file, const std::string& command, std::uint64_t hash, std::int64_t tasks,
               std::map<std::int64_t, std::vector<std::uint8_t>>& finished);
  ~SweepJournal();
  SweepJournal(const SweepJournal&) = delete;
  SweepJournal& operator=(const SweepJournal&) = delete;

  // Appends one finished task (thread-safe). Throws std::runtime_error when the write fails.
  void append(std::int64_t task, const std::vector<std::uint8_t>& outcome);
  // Closes and deletes the journal (the result that replaces it is committed).
  void remove();
  const std::filesystem::path& path() const { return file_; }

 private:
  std::filesystem::path file_;
  int fd_ = -1;
  std::mutex mutex_;
};

}  // namespace admix::pipeline::io

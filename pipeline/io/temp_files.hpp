// SPDX-License-Identifier: MIT
// Temporary files that a SIGINT or SIGTERM must not leave behind. Results are written under a
// temporary name and renamed into place (H5Writer, checkpoints); while such a file exists it is
// registered here, and the handler installed by remove_temp_files_on_signal() unlinks every
// registered file (unlink is async-signal-safe) and ends the process with the signal's default
// action, so an interrupted run leaves its earlier results and no partial file.
#pragma once

#include <filesystem>

namespace admix::pipeline::io {

// Registers a temporary file (up to 64 at once, paths up to 4095 bytes; beyond that the file is
// simply not removed on a signal). Thread-safe.
void register_temp_file(const std::filesystem::path& path);
void unregister_temp_file(const std::filesystem::path& path);

// Installs the SIGINT and SIGTERM handler (once; later calls do nothing).
void remove_temp_files_on_signal();

// Files a run writes beside its result before the result itself (a carrier set built from a
// carriers config into <stem>_carriers.h5): the command line removes them when the run fails
// (discard_byproducts) and keeps them when it succeeds (keep_byproducts); a signal removes them
// while they are registered. Thread-safe.
void register_byproduct(const std::filesystem::path& path);
void discard_byproducts();
void keep_byproducts();

// Scoped registration.
class TempFileGuard {
 public:
  explicit TempFileGuard(std::filesystem::path path) : path_(std::move(path)) { register_temp_file(path_); }
  ~TempFileGuard() { unregister_temp_file(path_); }
  TempFileGuard(const TempFileGuard&) = delete;
  TempFileGuard& operator=(const TempFileGuard&) = delete;

 private:
  std::filesystem::path path_;
};

}  // namespace admix::pipeline::io

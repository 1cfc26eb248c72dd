// SPDX-License-Identifier: MIT
// The sweep journal (pipeline/io/sweep_journal.hpp): entries come back bit for bit; a torn last
// entry (a kill in the middle of its write) is dropped and cut off, so that the entries appended
// after a resume are read again; a journal of another sweep or command is refused.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "command_support.hpp"
#include "pipeline/io/sweep_journal.hpp"

namespace admix::pipeline::io {
namespace {

namespace fs = std::filesystem;

std::vector<std::uint8_t> blob(std::size_t n, std::uint8_t seed) {
  std::vector<std::uint8_t> v(n);
  for (std::size_t k = 0; k < n; ++k) v[k] = static_cast<std::uint8_t>(seed + 31 * k);
  return v;
}

TEST(SweepJournal, TornTailIsDroppedAndResumedEntriesFollow) {
  const fs::path f = test_support::scratch_file("sweep_journal", "j.ckpt");
  {
    SweepJournal j(f, "impact", 42, 10);
    j.append(3, blob(100, 1));
    j.append(0, blob(0, 2));  // an empty outcome is still an entry
    j.append(7, blob(5000, 3));
  }
  const auto whole = fs::file_size(f);
  {
    // A fourth entry, torn as a kill during its write leaves it.
    std::map<std::int64_t, std::vector<std::uint8_t>> first;
    SweepJournal j(f, "impact", 42, 10, first);
    EXPECT_EQ(first.size(), 3u);
    j.append(9, blob(300, 4));
  }
  fs::resize_file(f, fs::file_size(f) - 150);
  std::map<std::int64_t, std::vector<std::uint8_t>> got;
  {
    SweepJournal j(f, "impact", 42, 10, got);
    ASSERT_EQ(got.size(), 3u);
    EXPECT_EQ(got[3], blob(100, 1));
    EXPECT_TRUE(got[0].empty());
    EXPECT_EQ(got[7], blob(5000, 3));
    EXPECT_EQ(fs::file_size(f), whole);  // the torn entry is cut off
    j.append(9, blob(300, 5));
  }
  got.clear();
  SweepJournal again(f, "impact", 42, 10, got);
  ASSERT_EQ(got.size(), 4u);
  EXPECT_EQ(got[9], blob(300, 5));

  // A flipped byte inside an entry fails its checksum: that entry and the rest are dropped.
  {
    std::fstream io(f, std::ios::in | std::ios::out | std::ios::binary);
    io.seekp(static_cast<std::streamoff>(whole) - 10);
    io.put('\x7f');
  }
  got.clear();
  SweepJournal flipped(f, "impact", 42, 10, got);
  EXPECT_EQ(got.size(), 2u);
  EXPECT_FALSE(got.count(7));
}

TEST(SweepJournal, AnotherSweepOrCommandIsRefused) {
  const fs::path f = test_support::scratch_file("sweep_journal", "other.ckpt");
  { SweepJournal j(f, "impact", 42, 10); }
  std::map<std::int64_t, std::vector<std::uint8_t>> got;
  EXPECT_THROW(SweepJournal(f, "impact", 43, 10, got), std::invalid_argument);
  EXPECT_THROW(SweepJournal(f, "impact", 42, 11, got), std::invalid_argument);
  EXPECT_THROW(SweepJournal(f, "dispersion", 42, 10, got), std::invalid_argument);
  std::ofstream(test_support::scratch_file("sweep_journal", "text.ckpt")) << "not a journal\n";
  EXPECT_THROW(SweepJournal(test_support::scratch_file("sweep_journal", "text.ckpt"), "impact", 42, 10, got),
               std::invalid_argument);
}

}  // namespace
}  // namespace admix::pipeline::io

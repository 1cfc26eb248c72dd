// SPDX-License-Identifier: MIT
// HDF5 (1.10, C API) for admix results. A result file is written under a temporary name beside
// its final path and renamed by commit(), so a failed run never leaves a half-written file over
// an earlier result. Groups are created on demand from slash paths ("/impacts/speed_m_s").
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace admix::pipeline::io {

using hid = std::int64_t;  // hid_t, without pulling hdf5.h into every includer

class H5Writer {
 public:
  explicit H5Writer(std::filesystem::path final_path);
  ~H5Writer();  // closes; removes the temporary file unless committed
  H5Writer(const H5Writer&) = delete;
  H5Writer& operator=(const H5Writer&) = delete;

  void group(const std::string& path);
  bool exists(const std::string& path) const;
  // Datasets. `dims` empty: one-dimensional of data.size(). Row-major (C) order.
  void write(const std::string& path, const std::vector<double>& data, std::vector<std::size_t> dims = {});
  void write(const std::string& path, const std::vector<std::int64_t>& data, std::vector<std::size_t> dims = {});
  void write(const std::string& path, const std::vector<int>& data, std::vector<std::size_t> dims = {});
  void write(const std::string& path, const std::vector<std::string>& data);
  void write(const std::string& path, const std::string& text);  // scalar string
  void write(const std::string& path, double value);             // scalar
  void write(const std::string& path, std::int64_t value);

  // Appends one frame to an extendable dataset of shape [n_frames, frame_dims...] (H5MD
  // time series: /particles/<g>/position/value, .../step, .../time).
  void append(const std::string& path, const std::vector<double>& frame, std::vector<std::size_t> frame_dims = {});
  void append(const std::string& path, std::int64_t value);

  void attribute(const std::string& object_path, const std::string& name, double value);
  void attribute(const std::string& object_path, const std::string& name, std::int64_t value);
  void attribute(const std::string& object_path, const std::string& name, const std::string& value);
  void attribute(const std::string& object_path, const std::string& name, const std::vector<std::int64_t>& value);

  // Flush, close and rename to the final path. After commit() the writer is closed.
  void commit();
  const std::filesystem::path& final_path() const { return final_; }
  hid file() const { return file_; }

 private:
  void ensure_parent(const std::string& path);
  std::filesystem::path final_, temp_;
  hid file_ = -1;
  bool committed_ = false;
};

class H5Reader {
 public:
  explicit H5Reader(const std::filesystem::path& path);
  ~H5Reader();
  H5Reader(const H5Reader&) = delete;
  H5Reader& operator=(const H5Reader&) = delete;

  bool exists(const std::string& path) const;
  std::vector<std::size_t> dims(const std::string& path) const;
  std::vector<double> read_doubles(const std::string& path) const;
  std::vector<std::int64_t> read_ints(const std::string& path) const;
  std::vector<std::string> read_strings(const std::string& path) const;
  std::string read_string(const std::string& path) const;
  std::vector<std::string> children(const std::string& group_path) const;
  bool has_attribute(const std::string& object_path, const std::string& name) const;
  double attribute_double(const std::string& object_path, const std::string& name) const;
  std::int64_t attribute_int(const std::string& object_path, const std::string& name) const;
  std::string attribute_string(const std::string& object_path, const std::string& name) const;
  const std::filesystem::path& path() const { return path_; }
  hid file() const { return file_; }

 private:
  std::filesystem::path path_;
  hid file_ = -1;
};

}  // namespace admix::pipeline::io

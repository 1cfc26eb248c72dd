// SPDX-License-Identifier: MIT
// HDF5 (1.10, C API) for admix results. A result file is written under a temporary name beside
// its final path and renamed by commit(), so a failed run never leaves a half-written file over
// an earlier result. Groups are created on demand from slash paths ("/impacts/speed_m_s").
// Units: a numeric dataset whose name ends in an SI suffix (speed_m_s, radius_m, wall_s, ...;
// see unit_for_name) gets a `unit` attribute in the H5MD 1.1 units syntax ("m s-1") when it is
// written; an explicit attribute(path, "unit", ...) afterwards replaces it.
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
  // Opaque bytes (uint8), e.g. the encoded outcomes of a sweep shard.
  void write_bytes(const std::string& path, const std::vector<std::uint8_t>& data);
  void write(const std::string& path, const std::string& text);  // scalar string
  void write(const std::string& path, double value);             // scalar
  void write(const std::string& path, std::int64_t value);

  // Appends one frame to an extendable dataset of shape [n_frames, frame_dims...] (H5MD
  // time series: /particles/<g>/position/value, .../step, .../time).
  void append(const std::string& path, const std::vector<double>& frame, std::vector<std::size_t> frame_dims = {});
  void append(const std::string& path, std::int64_t value);
  // One scalar frame: the dataset has shape [n_frames] (H5MD `time`).
  void append_scalar(const std::string& path, double value);

  void attribute(const std::string& object_path, const std::string& name, double value);
  void attribute(const std::string& object_path, const std::string& name, std::int64_t value);
  void attribute(const std::string& object_path, const std::string& name, const std::string& value);
  void attribute(const std::string& object_path, const std::string& name, const std::vector<std::int64_t>& value);
  // Fixed-length string attributes, scalar or of rank 1 (H5MD mandates them for the /h5md
  // metadata and for box/boundary).
  void attribute_fixed(const std::string& object_path, const std::string& name, const std::string& value);
  void attribute_fixed(const std::string& object_path, const std::string& name, const std::vector<std::string>& value);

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

// The H5MD unit string of a dataset named with an SI suffix: "_m" -> "m", "_m_s" -> "m s-1",
// "_s" and "_seconds" -> "s", "_N", "_J", "_kg", "_Pa", "_hz" -> "Hz", "_m2" -> "m+2",
// "_m3" -> "m+3", "_J_m2" -> "J m-2", "_kg_m3" -> "kg m-3", "_kg_m2" -> "kg m+2",
// "_kg_m_s" -> "kg m s-1", "_rad_s" -> "rad s-1", "_per_s" -> "s-1"; "" for any other name
// (dimensionless quantities, counts, or names that do not say).
std::string unit_for_name(const std::string& dataset_name);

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
  std::vector<std::uint8_t> read_bytes(const std::string& path) const;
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

// SPDX-License-Identifier: MIT
// HDF5 writer/reader (see h5.hpp), on the explicitly versioned C API names of HDF5 1.10
// (H5Dcreate2, H5Acreate2, H5Gopen2, H5Eset_auto2) so that API-compatibility macros do not matter.
#include "pipeline/io/h5.hpp"

#include "pipeline/io/temp_files.hpp"

#include <hdf5.h>

#include <fmt/format.h>

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <system_error>
#include <unistd.h>
#include <utility>

namespace admix::pipeline::io {
namespace {

// HDF5 prints its own error stack by default; we report errors ourselves.
struct SilenceHdf5 {
  SilenceHdf5() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }
};
const SilenceHdf5 silence_hdf5;

[[noreturn]] void fail(const std::string& what, const std::string& path, const std::filesystem::path& file) {
  throw std::runtime_error(fmt::format("HDF5: cannot {} '{}' in {}", what, path, file.string()));
}

// RAII for HDF5 identifiers.
class Handle {
 public:
  Handle(hid_t id, herr_t (*closer)(hid_t)) : id_(id), closer_(closer) {}
  ~Handle() {
    if (id_ >= 0) closer_(id_);
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& o) noexcept : id_(o.id_), closer_(o.closer_) { o.id_ = -1; }
  Handle& operator=(Handle&&) = delete;
  hid_t get() const { return id_; }
  bool ok() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*closer_)(hid_t);
};

Handle space(const std::vector<hsize_t>& dims) {
  if (dims.empty()) return {H5Screate(H5S_SCALAR), H5Sclose};
  return {H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose};
}

Handle vlen_string_type() {
  Handle t(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(t.get(), H5T_VARIABLE);
  H5Tset_cset(t.get(), H5T_CSET_UTF8);
  return t;
}

std::vector<hsize_t> to_hsize(const std::vector<std::size_t>& dims, std::size_t n) {
  if (dims.empty()) return {static_cast<hsize_t>(n)};
  std::vector<hsize_t> out(dims.begin(), dims.end());
  std::size_t total = 1;
  for (auto d : dims) total *= d;
  if (total != n) throw std::invalid_argument(fmt::format("HDF5: data of {} values does not fit dims of {}", n, total));
  return out;
}

bool link_exists(hid_t file, const std::string& path) {
  // Check each prefix: H5Lexists fails on a missing intermediate group.
  std::size_t pos = 0;
  while ((pos = path.find('/', pos + 1)) != std::string::npos)
    if (H5Lexists(file, path.substr(0, pos).c_str(), H5P_DEFAULT) <= 0) return false;
  return H5Lexists(file, path.c_str(), H5P_DEFAULT) > 0;
}

template <class T>
void write_dataset(hid_t file, const std::filesystem::path& fname, const std::string& path, hid_t type,
                   const T* data, const std::vector<hsize_t>& dims) {
  Handle sp = space(dims);
  Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  hsize_t total = 1;
  for (auto d : dims) total *= d;
  if (!dims.empty() && total > 4096) {  // chunk and compress large arrays
    std::vector<hsize_t> chunk(dims);
    hsize_t c = total;
    for (std::size_t i = 0; i < chunk.size() && c > 65536; ++i) {
      while (chunk[i] > 1 && c > 65536) {
        c /= chunk[i];
        chunk[i] = (chunk[i] + 1) / 2;
        c *= chunk[i];
      }
    }
    H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data());
    H5Pset_deflate(dcpl.get(), 4);
  }
  if (link_exists(file, path)) H5Ldelete(file, path.c_str(), H5P_DEFAULT);
  Handle ds(H5Dcreate2(file, path.c_str(), type, sp.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT), H5Dclose);
  if (!ds.ok()) fail("create dataset", path, fname);
  if (total > 0 && H5Dwrite(ds.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0) fail("write dataset", path, fname);
}

Handle open_object(hid_t file, const std::string& path, const std::filesystem::path& fname) {
  Handle o(H5Oopen(file, path.c_str(), H5P_DEFAULT), H5Oclose);
  if (!o.ok()) fail("open object", path, fname);
  return o;
}

void write_attribute(hid_t file, const std::filesystem::path& fname, const std::string& obj, const std::string& name,
                     hid_t type, const void* data, const std::vector<hsize_t>& dims) {
  Handle o = open_object(file, obj, fname);
  if (H5Aexists(o.get(), name.c_str()) > 0) H5Adelete(o.get(), name.c_str());
  Handle sp = space(dims);
  Handle a(H5Acreate2(o.get(), name.c_str(), type, sp.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!a.ok() || H5Awrite(a.get(), type, data) < 0) fail("write attribute " + name + " of", obj, fname);
}

Handle fixed_string_type(std::size_t length) {
  Handle t(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(t.get(), length > 0 ? length : 1);
  H5Tset_strpad(t.get(), H5T_STR_NULLPAD);
  H5Tset_cset(t.get(), H5T_CSET_ASCII);
  return t;
}

// The unit attribute of the H5MD 1.1 units module: scalar, variable-length, ASCII.
void write_unit(hid_t file, const std::filesystem::path& fname, const std::string& path) {
  const auto slash = path.rfind('/');
  const std::string unit = unit_for_name(slash == std::string::npos ? path : path.substr(slash + 1));
  if (unit.empty()) return;
  Handle t(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(t.get(), H5T_VARIABLE);
  H5Tset_cset(t.get(), H5T_CSET_ASCII);
  const char* p = unit.c_str();
  write_attribute(file, fname, path, "unit", t.get(), &p, {});
}

}  // namespace

std::string unit_for_name(const std::string& name) {
  // Longest suffixes first, so that "_kg_m_s" is not read as "_m_s" and "_m_s" not as "_s".
  static const std::pair<const char*, const char*> kSuffixes[] = {
      {"_kg_m_s", "kg m s-1"}, {"_kg_m3", "kg m-3"}, {"_kg_m2", "kg m+2"}, {"_rad_s", "rad s-1"},
      {"_J_m2", "J m-2"},      {"_per_s", "s-1"},    {"_m_s", "m s-1"},    {"_seconds", "s"},
      {"_m2", "m+2"},          {"_m3", "m+3"},       {"_kg", "kg"},        {"_Pa", "Pa"},
      {"_hz", "Hz"},           {"_Hz", "Hz"},        {"_m", "m"},          {"_s", "s"},
      {"_N", "N"},             {"_J", "J"},
  };
  for (const auto& [suffix, unit] : kSuffixes) {
    const std::string sfx(suffix);
    if (name.size() > sfx.size() && name.compare(name.size() - sfx.size(), sfx.size(), sfx) == 0) return unit;
  }
  return {};
}

// ---------------------------------------------------------------------------------------------
H5Writer::H5Writer(std::filesystem::path final_path) : final_(std::move(final_path)) {
  if (final_.has_parent_path()) {
    std::error_code ec;
    std::filesystem::create_directories(final_.parent_path(), ec);
  }
  temp_ = final_;
  temp_ += fmt::format(".tmp-{}", static_cast<long>(getpid()));
  register_temp_file(temp_);  // removed if a signal ends the run before commit()
  file_ = H5Fcreate(temp_.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (file_ < 0) {
    unregister_temp_file(temp_);
    throw std::runtime_error(fmt::format("HDF5: cannot create {}", temp_.string()));
  }
}

H5Writer::~H5Writer() {
  if (file_ >= 0) H5Fclose(file_);
  if (!committed_) {
    std::error_code ec;
    std::filesystem::remove(temp_, ec);
  }
  unregister_temp_file(temp_);
}

void H5Writer::group(const std::string& path) {
  std::size_t pos = 0;
  while (pos != std::string::npos) {
    pos = path.find('/', pos + 1);
    const std::string prefix = path.substr(0, pos);
    if (prefix.empty() || prefix == "/") continue;
    if (H5Lexists(file_, prefix.c_str(), H5P_DEFAULT) > 0) continue;
    Handle g(H5Gcreate2(file_, prefix.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
    if (!g.ok()) fail("create group", prefix, final_);
  }
}

bool H5Writer::exists(const std::string& path) const { return link_exists(file_, path); }

void H5Writer::ensure_parent(const std::string& path) {
  const auto slash = path.rfind('/');
  if (slash != std::string::npos && slash > 0) group(path.substr(0, slash));
}

void H5Writer::write(const std::string& path, const std::vector<double>& data, std::vector<std::size_t> dims) {
  ensure_parent(path);
  write_dataset(file_, final_, path, H5T_NATIVE_DOUBLE, data.data(), to_hsize(dims, data.size()));
  write_unit(file_, final_, path);
}
void H5Writer::write(const std::string& path, const std::vector<std::int64_t>& data, std::vector<std::size_t> dims) {
  ensure_parent(path);
  write_dataset(file_, final_, path, H5T_NATIVE_INT64, data.data(), to_hsize(dims, data.size()));
  write_unit(file_, final_, path);
}
void H5Writer::write_bytes(const std::string& path, const std::vector<std::uint8_t>& data) {
  ensure_parent(path);
  write_dataset(file_, final_, path, H5T_NATIVE_UINT8, data.data(), to_hsize({}, data.size()));
}
void H5Writer::write(const std::string& path, const std::vector<int>& data, std::vector<std::size_t> dims) {
  ensure_parent(path);
  write_dataset(file_, final_, path, H5T_NATIVE_INT, data.data(), to_hsize(dims, data.size()));
  write_unit(file_, final_, path);
}
void H5Writer::write(const std::string& path, const std::vector<std::string>& data) {
  ensure_parent(path);
  std::vector<const char*> ptrs;
  for (const auto& s : data) ptrs.push_back(s.c_str());
  Handle t = vlen_string_type();
  write_dataset(file_, final_, path, t.get(), ptrs.data(), {static_cast<hsize_t>(data.size())});
}
void H5Writer::write(const std::string& path, const std::string& text) {
  ensure_parent(path);
  const char* p = text.c_str();
  Handle t = vlen_string_type();
  write_dataset(file_, final_, path, t.get(), &p, {});
}
void H5Writer::write(const std::string& path, double value) {
  ensure_parent(path);
  write_dataset(file_, final_, path, H5T_NATIVE_DOUBLE, &value, {});
  write_unit(file_, final_, path);
}
void H5Writer::write(const std::string& path, std::int64_t value) {
  ensure_parent(path);
  write_dataset(file_, final_, path, H5T_NATIVE_INT64, &value, {});
  write_unit(file_, final_, path);
}

namespace {
void append_frame(hid_t file, const std::filesystem::path& fname, const std::string& path, hid_t type, const void* data,
                  const std::vector<hsize_t>& frame) {
  std::vector<hsize_t> dims{1};
  dims.insert(dims.end(), frame.begin(), frame.end());
  if (!link_exists(file, path)) {
    std::vector<hsize_t> maxdims(dims);
    maxdims[0] = H5S_UNLIMITED;
    Handle sp(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), maxdims.data()), H5Sclose);
    Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    std::vector<hsize_t> chunk(dims);
    H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data());
    H5Pset_deflate(dcpl.get(), 4);
    Handle ds(H5Dcreate2(file, path.c_str(), type, sp.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT), H5Dclose);
    if (!ds.ok() || H5Dwrite(ds.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0) fail("append to", path, fname);
    write_unit(file, fname, path);
    return;
  }
  Handle ds(H5Dopen2(file, path.c_str(), H5P_DEFAULT), H5Dclose);
  if (!ds.ok()) fail("open", path, fname);
  Handle old_space(H5Dget_space(ds.get()), H5Sclose);
  std::vector<hsize_t> cur(dims.size());
  if (H5Sget_simple_extent_ndims(old_space.get()) != static_cast<int>(dims.size())) fail("append (rank differs) to", path, fname);
  H5Sget_simple_extent_dims(old_space.get(), cur.data(), nullptr);
  for (std::size_t i = 1; i < dims.size(); ++i)
    if (cur[i] != dims[i]) fail("append (frame shape differs) to", path, fname);
  std::vector<hsize_t> grown(cur);
  grown[0] += 1;
  if (H5Dset_extent(ds.get(), grown.data()) < 0) fail("extend", path, fname);
  Handle fs(H5Dget_space(ds.get()), H5Sclose);
  std::vector<hsize_t> start(dims.size(), 0);
  start[0] = cur[0];
  H5Sselect_hyperslab(fs.get(), H5S_SELECT_SET, start.data(), nullptr, dims.data(), nullptr);
  Handle ms(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
  if (H5Dwrite(ds.get(), type, ms.get(), fs.get(), H5P_DEFAULT, data) < 0) fail("append to", path, fname);
}
}  // namespace

void H5Writer::append(const std::string& path, const std::vector<double>& frame, std::vector<std::size_t> frame_dims) {
  ensure_parent(path);
  append_frame(file_, final_, path, H5T_NATIVE_DOUBLE, frame.data(), to_hsize(frame_dims, frame.size()));
}
void H5Writer::append(const std::string& path, std::int64_t value) {
  ensure_parent(path);
  append_frame(file_, final_, path, H5T_NATIVE_INT64, &value, {});
}
void H5Writer::append_scalar(const std::string& path, double value) {
  ensure_parent(path);
  append_frame(file_, final_, path, H5T_NATIVE_DOUBLE, &value, {});
}

void H5Writer::attribute(const std::string& obj, const std::string& name, double value) {
  group(obj);
  write_attribute(file_, final_, obj, name, H5T_NATIVE_DOUBLE, &value, {});
}
void H5Writer::attribute(const std::string& obj, const std::string& name, std::int64_t value) {
  group(obj);
  write_attribute(file_, final_, obj, name, H5T_NATIVE_INT64, &value, {});
}
void H5Writer::attribute(const std::string& obj, const std::string& name, const std::string& value) {
  group(obj);
  const char* p = value.c_str();
  Handle t = vlen_string_type();
  write_attribute(file_, final_, obj, name, t.get(), &p, {});
}
void H5Writer::attribute(const std::string& obj, const std::string& name, const std::vector<std::int64_t>& value) {
  group(obj);
  write_attribute(file_, final_, obj, name, H5T_NATIVE_INT64, value.data(), {static_cast<hsize_t>(value.size())});
}

void H5Writer::attribute_fixed(const std::string& obj, const std::string& name, const std::string& value) {
  group(obj);
  Handle t = fixed_string_type(value.size());
  write_attribute(file_, final_, obj, name, t.get(), value.c_str(), {});
}
void H5Writer::attribute_fixed(const std::string& obj, const std::string& name, const std::vector<std::string>& value) {
  group(obj);
  std::size_t width = 1;
  for (const auto& v : value) width = std::max(width, v.size());
  std::vector<char> buffer(value.size() * width, '\0');
  for (std::size_t i = 0; i < value.size(); ++i) value[i].copy(buffer.data() + i * width, value[i].size());
  Handle t = fixed_string_type(width);
  write_attribute(file_, final_, obj, name, t.get(), buffer.data(), {static_cast<hsize_t>(value.size())});
}

void H5Writer::commit() {
  if (committed_) return;
  if (H5Fflush(file_, H5F_SCOPE_GLOBAL) < 0 || H5Fclose(file_) < 0) {
    file_ = -1;
    throw std::runtime_error(fmt::format("HDF5: cannot finish {}", temp_.string()));
  }
  file_ = -1;
  std::error_code ec;
  std::filesystem::rename(temp_, final_, ec);
  if (ec) throw std::runtime_error(fmt::format("cannot rename {} to {}: {}", temp_.string(), final_.string(), ec.message()));
  committed_ = true;
}

// ---------------------------------------------------------------------------------------------
H5Reader::H5Reader(const std::filesystem::path& path) : path_(path) {
  // An input that is missing, not HDF5 or cannot be opened (truncated) is bad input (exit 2).
  if (!std::filesystem::exists(path)) throw std::invalid_argument(fmt::format("{}: no such file", path.string()));
  if (H5Fis_hdf5(path.c_str()) <= 0) throw std::invalid_argument(fmt::format("{}: not an HDF5 file", path.string()));
  file_ = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file_ < 0)
    throw std::invalid_argument(fmt::format("{}: cannot open HDF5 file (truncated or damaged?)", path.string()));
}

H5Reader::~H5Reader() {
  if (file_ >= 0) H5Fclose(file_);
}

bool H5Reader::exists(const std::string& path) const { return path == "/" || link_exists(file_, path); }

std::vector<std::size_t> H5Reader::dims(const std::string& path) const {
  Handle ds(H5Dopen2(file_, path.c_str(), H5P_DEFAULT), H5Dclose);
  if (!ds.ok()) fail("open dataset", path, path_);
  Handle sp(H5Dget_space(ds.get()), H5Sclose);
  const int n = H5Sget_simple_extent_ndims(sp.get());
  std::vector<hsize_t> d(static_cast<std::size_t>(std::max(n, 0)));
  if (n > 0) H5Sget_simple_extent_dims(sp.get(), d.data(), nullptr);
  return {d.begin(), d.end()};
}

namespace {
template <class T>
std::vector<T> read_numbers(hid_t file, const std::filesystem::path& fname, const std::string& path, hid_t type) {
  Handle ds(H5Dopen2(file, path.c_str(), H5P_DEFAULT), H5Dclose);
  if (!ds.ok()) fail("open dataset", path, fname);
  Handle sp(H5Dget_space(ds.get()), H5Sclose);
  const hssize_t n = H5Sget_simple_extent_npoints(sp.get());
  std::vector<T> out(static_cast<std::size_t>(std::max<hssize_t>(n, 0)));
  if (n > 0 && H5Dread(ds.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0) fail("read dataset", path, fname);
  return out;
}
}  // namespace

std::vector<double> H5Reader::read_doubles(const std::string& path) const {
  return read_numbers<double>(file_, path_, path, H5T_NATIVE_DOUBLE);
}
std::vector<std::int64_t> H5Reader::read_ints(const std::string& path) const {
  return read_numbers<std::int64_t>(file_, path_, path, H5T_NATIVE_INT64);
}

std::vector<std::uint8_t> H5Reader::read_bytes(const std::string& path) const {
  return read_numbers<std::uint8_t>(file_, path_, path, H5T_NATIVE_UINT8);
}

std::vector<std::string> H5Reader::read_strings(const std::string& path) const {
  Handle ds(H5Dopen2(file_, path.c_str(), H5P_DEFAULT), H5Dclose);
  if (!ds.ok()) fail("open dataset", path, path_);
  Handle sp(H5Dget_space(ds.get()), H5Sclose);
  const hssize_t n = H5Sget_simple_extent_npoints(sp.get());
  std::vector<char*> raw(static_cast<std::size_t>(std::max<hssize_t>(n, 0)), nullptr);
  Handle t = vlen_string_type();
  if (n > 0 && H5Dread(ds.get(), t.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, raw.data()) < 0) fail("read strings", path, path_);
  std::vector<std::string> out;
  for (char* p : raw) out.emplace_back(p ? p : "");
  if (n > 0) H5Dvlen_reclaim(t.get(), sp.get(), H5P_DEFAULT, raw.data());
  return out;
}

std::string H5Reader::read_string(const std::string& path) const {
  const auto v = read_strings(path);
  if (v.size() != 1) fail("read a single string from", path, path_);
  return v[0];
}

std::vector<std::string> H5Reader::children(const std::string& group_path) const {
  Handle g(H5Gopen2(file_, group_path.c_str(), H5P_DEFAULT), H5Gclose);
  if (!g.ok()) fail("open group", group_path, path_);
  H5G_info_t info;
  H5Gget_info(g.get(), &info);
  std::vector<std::string> out;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    const ssize_t len = H5Lget_name_by_idx(g.get(), ".", H5_INDEX_CRT_ORDER, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    if (len < 0) {
      // Creation order is not tracked by default: fall back to name order.
      const ssize_t l2 = H5Lget_name_by_idx(g.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
      std::string name(static_cast<std::size_t>(l2), '\0');
      H5Lget_name_by_idx(g.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, name.data(), name.size() + 1, H5P_DEFAULT);
      out.push_back(name);
      continue;
    }
    std::string name(static_cast<std::size_t>(len), '\0');
    H5Lget_name_by_idx(g.get(), ".", H5_INDEX_CRT_ORDER, H5_ITER_INC, i, name.data(), name.size() + 1, H5P_DEFAULT);
    out.push_back(name);
  }
  return out;
}

bool H5Reader::has_attribute(const std::string& obj, const std::string& name) const {
  if (!exists(obj)) return false;
  Handle o = open_object(file_, obj, path_);
  return H5Aexists(o.get(), name.c_str()) > 0;
}

namespace {
Handle open_attribute(hid_t file, const std::filesystem::path& fname, const std::string& obj, const std::string& name) {
  Handle o = open_object(file, obj, fname);
  Handle a(H5Aopen(o.get(), name.c_str(), H5P_DEFAULT), H5Aclose);
  if (!a.ok()) fail("open attribute " + name + " of", obj, fname);
  return a;
}
}  // namespace

double H5Reader::attribute_double(const std::string& obj, const std::string& name) const {
  Handle a = open_attribute(file_, path_, obj, name);
  double v = 0;
  if (H5Aread(a.get(), H5T_NATIVE_DOUBLE, &v) < 0) fail("read attribute " + name + " of", obj, path_);
  return v;
}
std::int64_t H5Reader::attribute_int(const std::string& obj, const std::string& name) const {
  Handle a = open_attribute(file_, path_, obj, name);
  std::int64_t v = 0;
  if (H5Aread(a.get(), H5T_NATIVE_INT64, &v) < 0) fail("read attribute " + name + " of", obj, path_);
  return v;
}
std::string H5Reader::attribute_string(const std::string& obj, const std::string& name) const {
  Handle a = open_attribute(file_, path_, obj, name);
  Handle stored(H5Aget_type(a.get()), H5Tclose);
  if (H5Tget_class(stored.get()) == H5T_STRING && H5Tis_variable_str(stored.get()) == 0) {
    // A fixed-length string (the H5MD metadata): read its bytes, drop the padding.
    const std::size_t size = H5Tget_size(stored.get());
    Handle sp(H5Aget_space(a.get()), H5Sclose);
    const hssize_t n = std::max<hssize_t>(1, H5Sget_simple_extent_npoints(sp.get()));
    std::vector<char> buffer(size * static_cast<std::size_t>(n) + 1, '\0');
    if (H5Aread(a.get(), stored.get(), buffer.data()) < 0) fail("read attribute " + name + " of", obj, path_);
    return std::string(buffer.data(), strnlen(buffer.data(), size));
  }
  Handle t = vlen_string_type();
  char* p = nullptr;
  if (H5Aread(a.get(), t.get(), &p) < 0) fail("read attribute " + name + " of", obj, path_);
  std::string s = p ? p : "";
  H5free_memory(p);
  return s;
}

}  // namespace admix::pipeline::io

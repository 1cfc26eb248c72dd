// SPDX-License-Identifier: MIT
#include "h5_diff_support.hpp"

#include <hdf5.h>

#include <cstring>
#include <map>
#include <stdexcept>

namespace admix::pipeline::test_support {
namespace {

herr_t collect(hid_t, const char* name, const H5O_info_t* info, void* data) {
  if (info->type == H5O_TYPE_DATASET) static_cast<std::vector<std::string>*>(data)->push_back(std::string("/") + name);
  return 0;
}

std::vector<std::string> datasets(hid_t file) {
  std::vector<std::string> out;
  H5Ovisit2(file, H5_INDEX_NAME, H5_ITER_NATIVE, collect, &out, H5O_INFO_BASIC);
  return out;
}

// Shape, type class and contents as comparable bytes (variable-length strings by value).
std::string contents(hid_t file, const std::string& path) {
  const hid_t ds = H5Dopen2(file, path.c_str(), H5P_DEFAULT);
  const hid_t type = H5Dget_type(ds);
  const hid_t space = H5Dget_space(ds);
  const int rank = H5Sget_simple_extent_ndims(space);
  std::vector<hsize_t> dims(static_cast<std::size_t>(std::max(rank, 0)));
  if (rank > 0) H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  const auto n = static_cast<std::size_t>(H5Sget_simple_extent_npoints(space));
  std::string out = std::to_string(H5Tget_class(type)) + ":" + std::to_string(rank);
  for (hsize_t d : dims) out += "x" + std::to_string(d);
  out += ";";
  if (H5Tget_class(type) == H5T_STRING && H5Tis_variable_str(type) > 0) {
    std::vector<char*> raw(n, nullptr);
    const hid_t mem = H5Tcopy(type);  // the file's own string type: no character-set conversion
    if (n > 0 && H5Dread(ds, mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, raw.data()) < 0)
      throw std::runtime_error("diff_h5: cannot read the strings of " + path);
    for (char* p : raw) out += std::string(p ? p : "") + '\0';
    if (n > 0) H5Dvlen_reclaim(mem, space, H5P_DEFAULT, raw.data());
    H5Tclose(mem);
  } else {
    const hid_t mem = H5Tget_native_type(type, H5T_DIR_ASCEND);
    std::string bytes(n * H5Tget_size(mem), '\0');
    if (n > 0 && H5Dread(ds, mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data()) < 0)
      throw std::runtime_error("diff_h5: cannot read " + path);
    out += bytes;
    H5Tclose(mem);
  }
  H5Sclose(space);
  H5Tclose(type);
  H5Dclose(ds);
  return out;
}

std::string last_component(const std::string& path) { return path.substr(path.rfind('/') + 1); }

}  // namespace

std::string H5Diff::report() const {
  std::string s = std::to_string(compared) + " datasets compared";
  for (const auto& p : differing) s += "\n  differs: " + p;
  for (const auto& p : only_in_a) s += "\n  only in the first: " + p;
  for (const auto& p : only_in_b) s += "\n  only in the second: " + p;
  return s;
}

const std::set<std::string>& timing_names() {
  static const std::set<std::string> names{"wall_s", "engine_seconds", "engine_cpu_seconds", "particle_steps_per_s",
                                           "build_s", "impacts_s"};
  return names;
}

H5Diff diff_h5(const std::filesystem::path& a, const std::filesystem::path& b, const std::set<std::string>& ignore) {
  const hid_t fa = H5Fopen(a.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const hid_t fb = H5Fopen(b.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (fa < 0 || fb < 0) {
    if (fa >= 0) H5Fclose(fa);
    if (fb >= 0) H5Fclose(fb);
    throw std::runtime_error("diff_h5: cannot open " + (fa < 0 ? a : b).string());
  }
  H5Diff d;
  const auto la = datasets(fa), lb = datasets(fb);
  const std::set<std::string> sa(la.begin(), la.end()), sb(lb.begin(), lb.end());
  for (const auto& p : sa) {
    if (!sb.count(p)) {
      d.only_in_a.push_back(p);
      continue;
    }
    if (ignore.count(last_component(p))) continue;
    ++d.compared;
    if (contents(fa, p) != contents(fb, p)) d.differing.push_back(p);
  }
  for (const auto& p : sb)
    if (!sa.count(p)) d.only_in_b.push_back(p);
  H5Fclose(fa);
  H5Fclose(fb);
  return d;
}

}  // namespace admix::pipeline::test_support

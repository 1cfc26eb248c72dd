// SPDX-License-Identifier: MIT
// Binary STL and ASCII OFF writers. Files are written beside their final name and renamed, so a
// failed run never leaves a truncated mesh over an earlier one.
#include "pipeline/io/mesh_io.hpp"

#include <array>
#include <bit>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <stdexcept>

namespace admix::pipeline::io {
namespace {

void put_u32(std::ofstream& out, std::uint32_t v) {
  const unsigned char b[4] = {static_cast<unsigned char>(v), static_cast<unsigned char>(v >> 8),
                              static_cast<unsigned char>(v >> 16), static_cast<unsigned char>(v >> 24)};
  out.write(reinterpret_cast<const char*>(b), 4);
}

void put_f32(std::ofstream& out, double v) { put_u32(out, std::bit_cast<std::uint32_t>(static_cast<float>(v))); }

std::filesystem::path temp_of(const std::filesystem::path& file) {
  std::filesystem::path t = file;
  t += ".tmp";
  return t;
}

void finish(std::ofstream& out, const std::filesystem::path& tmp, const std::filesystem::path& file) {
  out.close();
  if (!out) throw std::runtime_error("cannot write mesh file " + tmp.string());
  std::filesystem::rename(tmp, file);
}

}  // namespace

void write_stl(const std::filesystem::path& file, const dem::shapes::TriangleMesh& mesh, const std::string& header) {
  const auto tmp = temp_of(file);
  std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error("cannot open mesh file " + tmp.string());
  // The header must not start with "solid" or readers take the file for ASCII STL.
  std::array<char, 80> head{};
  const std::string text = "admix " + header;
  std::memcpy(head.data(), text.data(), std::min(text.size(), head.size()));
  out.write(head.data(), head.size());
  put_u32(out, static_cast<std::uint32_t>(mesh.faces.size()));
  for (const auto& f : mesh.faces) {
    const auto& a = mesh.vertices[f[0]];
    const auto& b = mesh.vertices[f[1]];
    const auto& c = mesh.vertices[f[2]];
    const auto n = (b - a).cross(c - a).normalized();
    for (int k = 0; k < 3; ++k) put_f32(out, n[k]);
    for (const auto* v : {&a, &b, &c}) {
      for (int k = 0; k < 3; ++k) put_f32(out, (*v)[k]);
    }
    const char attr[2] = {0, 0};
    out.write(attr, 2);
  }
  finish(out, tmp, file);
}

void write_off(const std::filesystem::path& file, const dem::shapes::TriangleMesh& mesh) {
  const auto tmp = temp_of(file);
  std::ofstream out(tmp, std::ios::trunc);
  if (!out) throw std::runtime_error("cannot open mesh file " + tmp.string());
  out.precision(9);
  out << "OFF\n" << mesh.vertices.size() << ' ' << mesh.faces.size() << " 0\n";
  for (const auto& v : mesh.vertices) out << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
  for (const auto& f : mesh.faces) out << "3 " << f[0] << ' ' << f[1] << ' ' << f[2] << '\n';
  finish(out, tmp, file);
}

}  // namespace admix::pipeline::io

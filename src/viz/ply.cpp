// write_ply: the header in text, then the vertex and face records packed
// byte by byte in little-endian order, whatever the host's byte order.
#include "cpatch/viz/ply.hpp"

#include "output_file.hpp"

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace cpatch::viz {
namespace {

void put_u32(std::vector<unsigned char>& out, std::uint32_t x) {
  for (int k = 0; k < 4; ++k) out.push_back(static_cast<unsigned char>(x >> (8 * k)));
}

void put_f32(std::vector<unsigned char>& out, float f) {
  std::uint32_t x = 0;
  std::memcpy(&x, &f, sizeof x);
  put_u32(out, x);
}

std::string header(std::size_t vertices, std::size_t faces) {
  return "ply\nformat binary_little_endian 1.0\ncomment cpatch scene: sensor frame, metres\n"
         "element vertex " + std::to_string(vertices) +
         "\nproperty float x\nproperty float y\nproperty float z\n"
         "property uchar red\nproperty uchar green\nproperty uchar blue\n"
         "element face " + std::to_string(faces) + "\nproperty list uchar int vertex_indices\nend_header\n";
}

std::vector<unsigned char> body(const PlyScene& scene) {
  std::vector<unsigned char> out;
  out.reserve(15 * scene.vertices.size() + 13 * scene.triangles.size());
  for (std::size_t i = 0; i < scene.vertices.size(); ++i) {
    for (int k = 0; k < 3; ++k) put_f32(out, scene.vertices[i][k]);
    out.push_back(scene.colours[i].r);
    out.push_back(scene.colours[i].g);
    out.push_back(scene.colours[i].b);
  }
  for (const auto& t : scene.triangles) {
    out.push_back(3);
    for (const int k : t) put_u32(out, static_cast<std::uint32_t>(k));
  }
  return out;
}

}  // namespace

bool write_ply(const PlyScene& scene, const std::string& path, std::string* error) {
  std::string why;
  if (!scene.validate(&why)) return detail::fail(error, "write_ply: " + path + ": " + why);
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (!file) return detail::fail(error, "write_ply: cannot open " + path + " for writing: " + std::strerror(errno));
  const std::string head = header(scene.vertices.size(), scene.triangles.size());
  const std::vector<unsigned char> data = body(scene);
  bool ok = std::fwrite(head.data(), 1, head.size(), file) == head.size();
  ok = ok && (data.empty() || std::fwrite(data.data(), 1, data.size(), file) == data.size());
  ok = std::fflush(file) == 0 && ok;
  const int write_errno = errno;
  ok = std::fclose(file) == 0 && ok;
  if (ok) return true;
  detail::remove_partial_output(path);
  return detail::fail(error, "write_ply: cannot write " + path + ": " + std::strerror(write_errno));
}

}  // namespace cpatch::viz

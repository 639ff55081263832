// PCD reading and writing through PCL, converted to cpatch's own cloud type.
#include "cpatch/pcl/pcd_io.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <pcl/PCLPointCloud2.h>
#include <pcl/common/io.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>

#include "quiet_pcl.hpp"

namespace cpatch {
namespace {

using detail::QuietPcl;

const pcl::PCLPointField* find_field(const pcl::PCLPointCloud2& c, const char* name) {
  for (const auto& f : c.fields) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

/// Reads field `f` of point `i` as double, whatever its stored type.
double read_scalar(const pcl::PCLPointCloud2& c, const pcl::PCLPointField& f, std::size_t i) {
  const std::uint8_t* p = c.data.data() + i * c.point_step + f.offset;
  switch (f.datatype) {
    case pcl::PCLPointField::FLOAT32: { float v; std::memcpy(&v, p, 4); return v; }
    case pcl::PCLPointField::FLOAT64: { double v; std::memcpy(&v, p, 8); return v; }
    case pcl::PCLPointField::UINT32: { std::uint32_t v; std::memcpy(&v, p, 4); return v; }
    case pcl::PCLPointField::INT32: { std::int32_t v; std::memcpy(&v, p, 4); return v; }
    case pcl::PCLPointField::UINT16: { std::uint16_t v; std::memcpy(&v, p, 2); return v; }
    case pcl::PCLPointField::INT16: { std::int16_t v; std::memcpy(&v, p, 2); return v; }
    case pcl::PCLPointField::UINT8: return *p;
    case pcl::PCLPointField::INT8: return static_cast<std::int8_t>(*p);
    default: return std::numeric_limits<double>::quiet_NaN();
  }
}

/// What a PCD header claims, as read by parse_header.
struct HeaderClaims {
  std::size_t fields = 0, types = 0;
  std::vector<long> sizes, counts, width, height, points;
  std::string kind;               ///< ascii, binary or binary_compressed
  std::uintmax_t data_offset = 0;  ///< where the data starts
};

/// Reads every remaining word of `ls` as a whole integer in [lo, hi].
bool read_ints(std::istringstream& ls, long lo, long hi, std::vector<long>* out) {
  out->clear();
  for (std::string w; ls >> w;) {
    char* end = nullptr;
    errno = 0;
    const long v = std::strtol(w.c_str(), &end, 10);
    if (end == w.c_str() || *end != '\0' || errno == ERANGE || v < lo || v > hi) return false;
    out->push_back(v);
  }
  return !out->empty();
}

/// Parses the header up to DATA strictly: only comments and known keywords,
/// each at most once, numbers that are whole integers (SIZE 1/2/4/8, COUNT
/// >= 1). PCL's own parser takes "-4junk" as -4 and a missing number as 0,
/// and readHeader then allocates POINTS * point_step bytes (16 GB for a
/// negative SIZE) before anything can check it.
bool parse_header(std::istream& in, HeaderClaims* h) {
  std::set<std::string> seen;
  std::string line;
  for (int k = 0; k < 64 && std::getline(in, line); ++k) {
    std::istringstream ls(line);
    std::string key;
    if (!(ls >> key) || key[0] == '#') continue;
    if (key == "COLUMNS") key = "FIELDS";
    if (!seen.insert(key).second) return false;
    auto words = [&ls] { std::size_t n = 0; for (std::string w; ls >> w;) ++n; return n; };
    bool ok = true;
    if (key == "VERSION" || key == "VIEWPOINT") continue;
    if (key == "FIELDS") h->fields = words();
    else if (key == "TYPE") h->types = words();
    else if (key == "SIZE") ok = read_ints(ls, 1, 8, &h->sizes);
    else if (key == "COUNT") ok = read_ints(ls, 1, 1L << 20, &h->counts);
    else if (key == "WIDTH") ok = read_ints(ls, 0, 0xffffffffL, &h->width) && h->width.size() == 1;
    else if (key == "HEIGHT") ok = read_ints(ls, 0, 0xffffffffL, &h->height) && h->height.size() == 1;
    else if (key == "POINTS") ok = read_ints(ls, 0, 0xffffffffL, &h->points) && h->points.size() == 1;
    else if (key == "DATA") {
      ls >> h->kind;
      const std::streamoff at = in.tellg();
      h->data_offset = at < 0 ? 0 : std::uintmax_t(at);
      return at >= 0;
    } else ok = false;
    if (!ok) return false;
  }
  return false;
}

/// Checks the header before PCL sees the file: PCL 1.13's reader crashes on
/// some files that are no PCD at all and allocates whatever the header
/// claims. Requires FIELDS / SIZE / TYPE (/ COUNT) of one length, SIZE values
/// of real types, WIDTH, POINTS, a known DATA kind, and data the file can hold.
bool plausible_header(const std::string& path, std::uintmax_t file_size, std::string* why) {
  std::ifstream in(path, std::ios::binary);
  HeaderClaims h;
  *why = "not a PCD file (no valid header: FIELDS, SIZE, TYPE, WIDTH, POINTS, DATA)";
  if (!parse_header(in, &h)) return false;
  if (h.kind != "ascii" && h.kind != "binary" && h.kind != "binary_compressed") return false;
  if (h.fields == 0 || h.sizes.size() != h.fields || h.types != h.fields) return false;
  if (!h.counts.empty() && h.counts.size() != h.fields) return false;
  if (h.width.empty() || h.points.empty()) return false;  // HEIGHT is optional in old files: PCL assumes 1
  std::uintmax_t step = 0;
  for (std::size_t i = 0; i < h.fields; ++i) {
    if (h.sizes[i] != 1 && h.sizes[i] != 2 && h.sizes[i] != 4 && h.sizes[i] != 8) return false;
    step += std::uintmax_t(h.sizes[i]) * std::uintmax_t(h.counts.empty() ? 1 : h.counts[i]);
  }
  const std::uintmax_t grid = std::uintmax_t(h.width[0]) * std::uintmax_t(h.height.empty() ? 1 : h.height[0]);
  const std::uintmax_t points = std::max(grid, std::uintmax_t(h.points[0]));
  const std::uintmax_t bytes = points * step;
  const std::uintmax_t body = file_size > h.data_offset ? file_size - h.data_offset : 0;
  const bool fits = h.kind == "ascii" ? points <= body : h.kind == "binary" ? bytes <= body : bytes / 100 <= body;
  if (fits && bytes < (std::uintmax_t(1) << 32)) return true;
  *why = "the header claims " + std::to_string(points) + " points (" + std::to_string(bytes) +
         " bytes), more than the file's " + std::to_string(body) + " data bytes hold";
  return false;
}

/// True when `bytes` (and the field's own type size) from the field's offset lie inside a point.
bool field_fits(const pcl::PCLPointCloud2& c, const pcl::PCLPointField& f, std::size_t bytes) {
  const std::size_t own = static_cast<std::size_t>(pcl::getFieldSize(f.datatype));
  return std::uint64_t(f.offset) + std::max(bytes, own) <= c.point_step;
}

/// Checks the field layout PCL derived from the header, before PCL reads the
/// data. PCL 1.13's PCDReader::readHeader takes each field's offset and the
/// point_step from the SIZE values (later COUNT lines recompute them from
/// those) but each field's type from TYPE, and a second FIELDS line resets
/// every type to FLOAT32 while the SIZE values stay; a negative SIZE or COUNT
/// wraps the unsigned offsets. PCDReader::readBodyASCII then stores every
/// value at point * point_step + offset + c * sizeof(type) without bounds
/// checks: past the end of the data buffer (heap corruption that glibc
/// reports later as "double free or corruption") or anywhere (segfault).
/// Accept only what a consistent header gives: known types, COUNT >= 1, the
/// fields packed in order, point_step their sum.
bool consistent_layout(const pcl::PCLPointCloud2& c, std::string* why) {
  std::uint64_t offset = 0;
  for (const auto& f : c.fields) {
    const int size = pcl::getFieldSize(f.datatype);
    if (size == 0) {
      *why = "field " + f.name + " has no valid SIZE/TYPE pair";
      return false;
    }
    if (f.count < 1 || f.count > (1u << 20) || f.offset != offset) {
      *why = "field " + f.name + " has an inconsistent layout (offset " + std::to_string(f.offset) + ", count " +
             std::to_string(f.count) + "; SIZE, TYPE and COUNT disagree)";
      return false;
    }
    offset += std::uint64_t(f.count) * std::uint64_t(size);
  }
  if (offset != c.point_step) {
    *why = "the fields take " + std::to_string(offset) + " bytes a point, the header's SIZE and COUNT say " +
           std::to_string(c.point_step);
    return false;
  }
  return true;
}

}  // namespace

const char* to_string(PcdStatus s) {
  switch (s) {
    case PcdStatus::kOk: return "ok";
    case PcdStatus::kFileNotFound: return "file_not_found";
    case PcdStatus::kMalformed: return "malformed";
    case PcdStatus::kMissingXyz: return "missing_xyz";
    case PcdStatus::kNotOrganized: return "not_organized";
    case PcdStatus::kWriteFailed: return "write_failed";
  }
  return "unknown";
}

PcdReadResult read_pcd(const std::string& path, const PcdReadOptions& options) {
  PcdReadResult r;
  auto fail = [&](PcdStatus s, const std::string& why) {
    r.status = s;
    r.message = path + ": " + why;
    r.cloud = OrganizedCloud{};
    return r;
  };
  if (!std::ifstream(path).good()) return fail(PcdStatus::kFileNotFound, "cannot open file");
  // PCL 1.13's PCDReader dereferences a null mapping on an empty file
  // (segfault) and reads directories as files: refuse both before it runs.
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return fail(PcdStatus::kMalformed, "not a regular file");
  const std::uintmax_t file_size = std::filesystem::file_size(path, ec);
  if (ec || file_size == 0) return fail(PcdStatus::kMalformed, "file is empty");
  std::string why;
  if (!plausible_header(path, file_size, &why)) return fail(PcdStatus::kMalformed, why);

  pcl::PCLPointCloud2 blob;
  {
    QuietPcl quiet;
    pcl::PCDReader reader;
    int code = -1;
    try {
      // PCL 1.13's read() crashes (getFieldsList on an empty field list,
      // PCL issue #5854) when the header declares no fields: read the header
      // first and refuse such files.
      Eigen::Vector4f origin;
      Eigen::Quaternionf orientation;
      int version = 0, data_type = 0;
      unsigned int data_idx = 0;
      code = reader.readHeader(path, blob, origin, orientation, version, data_type, data_idx);
      if (code < 0) {
        return fail(PcdStatus::kMalformed, "not a readable PCD file (PCL reader code " + std::to_string(code) + ")");
      }
      if (blob.fields.empty()) return fail(PcdStatus::kMalformed, "the header declares no FIELDS");
      if (!consistent_layout(blob, &why)) return fail(PcdStatus::kMalformed, why);
      // PCL allocates what the header claims before reading: a 100-byte file
      // saying WIDTH 2000000000 would take gigabytes. The data must fit the file
      // (ascii: a point needs at least one byte; binary_compressed: LZF
      // expands at most ~100x here, far beyond real clouds).
      const std::uintmax_t size = std::filesystem::file_size(path, ec);
      const std::uintmax_t points = std::uintmax_t(blob.width) * blob.height;
      const std::uintmax_t bytes = points * blob.point_step;
      const std::uintmax_t body = size > data_idx ? size - data_idx : 0;
      const bool fits = data_type == 0 ? points <= body : data_type == 1 ? bytes <= body : bytes / 100 <= body;
      if (fits && data_type == 2) {
        // binary_compressed: two uint32 (compressed, uncompressed size) lead
        // the data; PCL allocates the uncompressed size unchecked (4 GB for
        // 0xffffffff): it must be the header's size, the compressed part in the file.
        std::uint32_t sizes[2] = {0, 0};
        std::ifstream in(path, std::ios::binary);
        in.seekg(std::streamoff(data_idx));
        in.read(reinterpret_cast<char*>(sizes), sizeof sizes);
        if (!in || sizes[1] != bytes || std::uintmax_t(sizes[0]) + 8 > body) {
          return fail(PcdStatus::kMalformed, "binary_compressed sizes (" + std::to_string(sizes[0]) + ", " +
                                                 std::to_string(sizes[1]) + ") disagree with the header (" +
                                                 std::to_string(bytes) + " bytes) or the file");
        }
      }
      if (ec || !fits) {
        return fail(PcdStatus::kMalformed, "the header claims " + std::to_string(points) + " points (" +
                                               std::to_string(bytes) + " bytes), more than the file's " +
                                               std::to_string(body) + " data bytes hold");
      }
      code = reader.read(path, blob);
    } catch (const std::exception& e) {
      return fail(PcdStatus::kMalformed, std::string("not a readable PCD file (") + e.what() + ")");
    }
    if (code < 0) return fail(PcdStatus::kMalformed, "not a readable PCD file (PCL reader code " + std::to_string(code) + ")");
  }
  const std::size_t n = static_cast<std::size_t>(blob.width) * blob.height;
  if (blob.data.size() < n * blob.point_step) return fail(PcdStatus::kMalformed, "data section is shorter than the header says");
  const auto* fx = find_field(blob, "x");
  const auto* fy = find_field(blob, "y");
  const auto* fz = find_field(blob, "z");
  if (!fx || !fy || !fz) return fail(PcdStatus::kMissingXyz, "no x, y, z fields");
  for (const auto* f : {fx, fy, fz}) {
    if (!field_fits(blob, *f, 4)) return fail(PcdStatus::kMalformed, "field " + f->name + " lies outside the point");
  }
  if (options.require_organized && blob.height <= 1) {
    return fail(PcdStatus::kNotOrganized, "cloud is not organized (height " + std::to_string(blob.height) +
                                              ", width " + std::to_string(blob.width) + "); an organized grid is required");
  }

  OrganizedCloud& c = r.cloud;
  c.width = static_cast<int>(blob.width);
  c.height = static_cast<int>(blob.height);
  c.points.resize(n);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t i = 0; i < n; ++i) {
    Vec3f p(float(read_scalar(blob, *fx, i)), float(read_scalar(blob, *fy, i)), float(read_scalar(blob, *fz, i)));
    c.points[i] = p.allFinite() ? p : Vec3f::Constant(nan);
  }
  const pcl::PCLPointField* fc = find_field(blob, "rgb");
  if (!fc) fc = find_field(blob, "rgba");
  if (options.read_colors && fc && field_fits(blob, *fc, 4)) {
    c.colors.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      std::uint32_t v;
      std::memcpy(&v, blob.data.data() + i * blob.point_step + fc->offset, 4);
      c.colors[i] = {std::uint8_t((v >> 16) & 0xff), std::uint8_t((v >> 8) & 0xff), std::uint8_t(v & 0xff)};
    }
  }
  const auto* fl = find_field(blob, "label");
  if (options.read_labels && fl && field_fits(blob, *fl, 1)) {
    c.labels.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double v = read_scalar(blob, *fl, i);
      // A float or 64-bit label field can hold any value; only those a
      // uint32 holds are labels (the cast of the others is undefined).
      const bool label = v >= 0 && v <= double(std::numeric_limits<std::uint32_t>::max());  // false for NaN
      c.labels[i] = label ? static_cast<std::uint32_t>(v) : 0u;
    }
  }
  return r;
}

PcdWriteResult write_pcd(const std::string& path, const OrganizedCloud& cloud) {
  PcdWriteResult r;
  std::string why;
  if (!cloud.validate(&why)) {
    r.status = PcdStatus::kWriteFailed;
    r.message = path + ": " + why;
    return r;
  }
  pcl::PCLPointCloud2 blob;
  blob.width = static_cast<std::uint32_t>(cloud.width);
  blob.height = static_cast<std::uint32_t>(cloud.height);
  blob.is_dense = false;
  auto add_field = [&](const char* name, std::uint8_t type) {
    pcl::PCLPointField f;
    f.name = name;
    f.offset = blob.point_step;
    f.datatype = type;
    f.count = 1;
    blob.fields.push_back(f);
    blob.point_step += 4;
  };
  add_field("x", pcl::PCLPointField::FLOAT32);
  add_field("y", pcl::PCLPointField::FLOAT32);
  add_field("z", pcl::PCLPointField::FLOAT32);
  if (cloud.has_colors()) add_field("rgb", pcl::PCLPointField::FLOAT32);
  if (cloud.has_labels()) add_field("label", pcl::PCLPointField::UINT32);
  blob.row_step = blob.point_step * blob.width;
  blob.data.resize(static_cast<std::size_t>(blob.row_step) * blob.height);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    std::uint8_t* p = blob.data.data() + i * blob.point_step;
    std::memcpy(p, cloud.points[i].data(), 12);
    std::size_t off = 12;
    if (cloud.has_colors()) {
      const auto& c = cloud.colors[i];
      const std::uint32_t v = (std::uint32_t(c[0]) << 16) | (std::uint32_t(c[1]) << 8) | c[2];
      std::memcpy(p + off, &v, 4);
      off += 4;
    }
    if (cloud.has_labels()) std::memcpy(p + off, &cloud.labels[i], 4);
  }
  QuietPcl quiet;
  pcl::PCDWriter writer;
  if (writer.writeBinary(path, blob) < 0) {
    r.status = PcdStatus::kWriteFailed;
    r.message = path + ": cannot write file";
  }
  return r;
}

}  // namespace cpatch

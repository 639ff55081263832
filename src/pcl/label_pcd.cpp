// Label-only organized PCD files (pcl::Label layout).
#include "cpatch/pcl/label_pcd.hpp"

#include <cstring>
#include <exception>

#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>

#include "quiet_pcl.hpp"

namespace cpatch {

PcdWriteResult write_label_pcd(const std::string& path, int width, int height, Span<const std::uint32_t> labels) {
  PcdWriteResult r;
  auto fail = [&](const std::string& why) {
    r.status = PcdStatus::kWriteFailed;
    r.message = path + ": " + why;
    return r;
  };
  if (width <= 0 || height <= 0) {
    return fail("label image size must be positive, got " + std::to_string(width) + "x" + std::to_string(height));
  }
  const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  if (labels.size() != n) {
    return fail("label image has " + std::to_string(labels.size()) + " labels, expected width*height = " + std::to_string(n));
  }
  pcl::PCLPointCloud2 blob;
  blob.width = static_cast<std::uint32_t>(width);
  blob.height = static_cast<std::uint32_t>(height);
  blob.is_dense = true;
  pcl::PCLPointField f;
  f.name = "label";
  f.offset = 0;
  f.datatype = pcl::PCLPointField::UINT32;
  f.count = 1;
  blob.fields.push_back(f);
  blob.point_step = 4;
  blob.row_step = blob.point_step * blob.width;
  blob.data.resize(n * 4);
  std::memcpy(blob.data.data(), labels.data(), n * 4);
  detail::QuietPcl quiet;
  pcl::PCDWriter writer;
  try {
    if (writer.writeBinary(path, blob) < 0) return fail("cannot write file");
  } catch (const std::exception& e) {
    return fail(std::string("cannot write file (") + e.what() + ")");
  }
  return r;
}

}  // namespace cpatch

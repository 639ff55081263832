#pragma once
/// \file
/// Label images as organized PCD files whose only field is `label` (uint32),
/// the layout of pcl::PointCloud<pcl::Label>: what `cpatch segment
/// --labels-out` writes (0 = no object, 1..K = objects). Compiled in
/// cpatch::pcl; this header includes no PCL header.

#include <cstdint>
#include <string>

#include "cpatch/core/span.hpp"
#include "cpatch/pcl/pcd_io.hpp"

namespace cpatch {

/// Writes `labels` (width*height entries, row-major) as a binary organized
/// PCD file. kWriteFailed with a message on a size mismatch or I/O error.
PcdWriteResult write_label_pcd(const std::string& path, int width, int height, Span<const std::uint32_t> labels);

}  // namespace cpatch

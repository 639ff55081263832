#pragma once
/// \file
/// PCD files to and from OrganizedCloud. Compiled in cpatch::pcl so that PCL's
/// headers stay out of every other translation unit; this header has none.
///
/// Errors never print (PCL's console output is silenced for the call) and
/// never throw: the result says what went wrong.

#include <string>

#include "cpatch/cloud/organized_cloud.hpp"

namespace cpatch {

enum class PcdStatus { kOk, kFileNotFound, kMalformed, kMissingXyz, kNotOrganized, kWriteFailed };

const char* to_string(PcdStatus s);

struct PcdReadOptions {
  bool require_organized = true;  ///< refuse clouds with height 1 (kNotOrganized)
  bool read_colors = true;        ///< read rgb / rgba into OrganizedCloud::colors when present
  /// read a `label` field into OrganizedCloud::labels when present; a value
  /// that is no label (negative, non-finite, above 2^32 - 1) reads as 0
  bool read_labels = true;
};

struct PcdReadResult {
  PcdStatus status = PcdStatus::kOk;
  std::string message;   ///< one line naming the file and the problem; empty on success
  OrganizedCloud cloud;  ///< the cloud (non-finite points become NaN)
  bool ok() const { return status == PcdStatus::kOk; }
};

/// Reads x, y, z (and rgb/rgba, label when present) from a PCD file.
PcdReadResult read_pcd(const std::string& path, const PcdReadOptions& options = {});

struct PcdWriteResult {
  PcdStatus status = PcdStatus::kOk;
  std::string message;
  bool ok() const { return status == PcdStatus::kOk; }
};

/// Writes x, y, z (plus rgb and label when the cloud has them) as a binary
/// organized PCD file.
PcdWriteResult write_pcd(const std::string& path, const OrganizedCloud& cloud);

}  // namespace cpatch

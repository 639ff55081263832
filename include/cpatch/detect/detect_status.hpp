#pragma once
/// \file
/// The status shared by the object detectors' results (Methods I-III).

namespace cpatch {

enum class DetectStatus {
  kOk,
  kInvalidOptions,  ///< an Options field is out of range (the message names it)
  kNotOrganized,    ///< the cloud is a single row; the detectors work on the pixel grid
  kNoValidPoints,   ///< every point is NaN (or too few are valid to do anything)
  kNoIntrinsics,    ///< the view has no intrinsics and the detector needs them
  kNoPlane,         ///< Method III: no dominant plane with enough inliers
  kNoTemplates,     ///< Method II: the template database is empty
};

inline const char* to_string(DetectStatus s) {
  switch (s) {
    case DetectStatus::kOk: return "ok";
    case DetectStatus::kInvalidOptions: return "invalid_options";
    case DetectStatus::kNotOrganized: return "not_organized";
    case DetectStatus::kNoValidPoints: return "no_valid_points";
    case DetectStatus::kNoIntrinsics: return "no_intrinsics";
    case DetectStatus::kNoPlane: return "no_plane";
    case DetectStatus::kNoTemplates: return "no_templates";
  }
  return "unknown";
}

}  // namespace cpatch

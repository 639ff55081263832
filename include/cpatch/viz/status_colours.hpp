#pragma once
/// \file
/// One colour per patch status, from the Okabe-Ito palette (distinguishable
/// with the common colour-vision deficiencies, and against the grey or
/// viridis depth backgrounds of cloud_images.hpp). The chosen grasp gets
/// the palette's bluish green and is also drawn thicker (overlay.hpp), so
/// it never depends on hue alone.

#include "cpatch/viz/image.hpp"
#include "cpatch/refine/patch_status.hpp"

namespace cpatch::viz {

inline Rgb8 status_colour(PatchStatus s) {
  switch (s) {
    case PatchStatus::kSelected: return {0, 158, 115};              // bluish green
    case PatchStatus::kAccepted: return {86, 180, 233};             // sky blue
    case PatchStatus::kRejectedFit: return {213, 94, 0};            // vermillion
    case PatchStatus::kRejectedOrientation: return {204, 121, 167};  // reddish purple
    case PatchStatus::kRejectedCurvature: return {240, 228, 66};    // yellow
    case PatchStatus::kUnreachable: return {0, 114, 178};           // blue
  }
  return {128, 128, 128};
}

}  // namespace cpatch::viz

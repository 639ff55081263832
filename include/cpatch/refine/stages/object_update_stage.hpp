#pragma once
/// \file
/// Step 14 as a refinement stage: update the object's radius from the chosen
/// patch ("the distance between the selected patch center and the valve
/// center"). The chosen patch is the kept candidate with the largest score
/// (the lowest seed on ties), normally the only one left after
/// MinTorqueStage; with none kept the stage does nothing. It drops nothing;
/// it writes CandidateSet::updated_object (the context's object with the new
/// radius).
///
/// Which distance (RadiusDistance):
/// - kToAxis (default): from the patch centre to the object's axis line,
///   i.e. the in-plane distance of the patch centre, projected onto the
///   plane through the centre perpendicular to the axis, from the centre.
///   A patch fitted on the front of a valve ring has its apex on the tube's
///   front line, which projects onto the ring's centre circle: this is the
///   ring radius R of the circle the hand travels on when it turns the
///   valve, the radius a circle detector estimates. Without an axis it
///   falls back to kEuclidean.
/// - kEuclidean: the 3-D distance, the paper's literal wording. For that
///   apex it is sqrt(R^2 + r^2) (r the tube radius), about 1.4 % above R
///   for a 2 cm tube on a 12 cm ring.
/// Neither is the outer radius R + r the paper measured its ground truth
/// against ("from the valve centre to the outer part of the ring").

#include <cmath>
#include <string>

#include "cpatch/refine/candidate.hpp"
#include "cpatch/refine/refine_context.hpp"

namespace cpatch {

enum class RadiusDistance : int { kToAxis = 0, kEuclidean = 1 };
inline constexpr const char* kRadiusDistanceNames[] = {"to_axis", "euclidean"};

/// The distance of `p` from the object under `mode` [m].
template <typename S>
S object_radius_at(const ObjectModel<S>& object, const Vec3<S>& p, RadiusDistance mode) {
  const CentreDirection d = mode == RadiusDistance::kToAxis ? CentreDirection::kInPlane : CentreDirection::kDirect;
  return vector_to_centre(object, p, d).norm();
}

struct ObjectUpdateStageOptions {
  RadiusDistance distance = RadiusDistance::kToAxis;

  bool validate(std::string* why = nullptr) const {
    const int d = static_cast<int>(distance);
    if (d < 0 || d > 1) {
      if (why) *why = "ObjectUpdateStageOptions.distance = " + std::to_string(d) + ", expected to_axis or euclidean";
      return false;
    }
    return true;
  }
  template <typename V>
  void visit_fields(V& v) {
    v("distance", distance, kRadiusDistanceNames);
  }
};

struct ObjectUpdateStage {
  ObjectUpdateStageOptions options;

  const char* name() const { return "object_update"; }
  bool validate(std::string* why) const { return options.validate(why); }

  template <typename S>
  void apply(CandidateSet<S>& set, const RefineContext<S>& context) const {
    const Candidate<S>* best = set.best();
    if (best == nullptr) return;
    ObjectModel<S> updated = context.object;
    updated.radius = object_radius_at(context.object, best->patch.center(), options.distance);
    set.updated_object = updated;
  }
};

}  // namespace cpatch

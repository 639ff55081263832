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
/// - kTubeAxis: from the axis of the tube under the patch, i.e. kToAxis of
///   the tube centre tube_under_patch() gives: p - rho n with the object's
///   tube radius rho when known, else the patch's centre of tight curvature
///   p + n / ky (n the normal, ky the tighter principal curvature, negative
///   for a tube bulging toward n). Wherever around the tube the patch's
///   points fell, that point lies on the ring's centre circle, so this is R
///   without kToAxis's assumption that the apex sits on the tube's front
///   line (off by up to the tube radius when it does not). Its error is that
///   of rho along n. Meant for rings, rims and handles; with no tube radius
///   and a flat or nearly flat patch it falls back to kToAxis.
/// None is the outer radius R + r the paper measured its ground truth
/// against ("from the valve centre to the outer part of the ring").

#include <cmath>
#include <optional>
#include <string>

#include "cpatch/refine/candidate.hpp"
#include "cpatch/refine/refine_context.hpp"
#include "cpatch/refine/tube_under_patch.hpp"

namespace cpatch {

enum class RadiusDistance : int { kToAxis = 0, kEuclidean = 1, kTubeAxis = 2 };
inline constexpr const char* kRadiusDistanceNames[] = {"to_axis", "euclidean", "tube_axis"};

/// The distance of point `p` from the object under kToAxis or kEuclidean [m].
template <typename S>
S object_radius_at(const ObjectModel<S>& object, const Vec3<S>& p, RadiusDistance mode) {
  const CentreDirection d = mode == RadiusDistance::kEuclidean ? CentreDirection::kDirect : CentreDirection::kInPlane;
  return vector_to_centre(object, p, d).norm();
}

/// The object's radius measured at `patch` under `mode` [m].
template <typename S>
S object_radius_at(const ObjectModel<S>& object, const Patch<S>& patch, RadiusDistance mode) {
  const S at_apex = object_radius_at(object, patch.center(), mode);
  if (mode != RadiusDistance::kTubeAxis) return at_apex;
  const std::optional<TubeUnderPatch<S>> tube = tube_under_patch(patch, object);
  return tube ? object_radius_at(object, tube->centre, RadiusDistance::kToAxis) : at_apex;
}

struct ObjectUpdateStageOptions {
  RadiusDistance distance = RadiusDistance::kToAxis;

  bool validate(std::string* why = nullptr) const {
    const int d = static_cast<int>(distance);
    if (d < 0 || d > 2) {
      if (why)
        *why = "ObjectUpdateStageOptions.distance = " + std::to_string(d) + ", expected to_axis, euclidean or tube_axis";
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
    updated.radius = object_radius_at(context.object, best->patch, options.distance);
    set.updated_object = updated;
  }
};

}  // namespace cpatch

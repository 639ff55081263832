#pragma once
/// \file
/// A simulated scene: the parts the renderer casts rays against, grouped into
/// objects that carry the ground truth (name, kind, pose, sizes, labels), and
/// the valves' exact geometry. Everything is in the world frame (z up by the
/// builders' convention) and in metres.
///
/// Labels (the rendered cloud's per-pixel `labels`) follow the convention of
/// the real Kinect frames under /work/shared/data/mosd, so evaluation code
/// runs on both:
/// - 0: no return (NaN point);
/// - 1-9: background structure (kLabelWall, kLabelFloor, kLabelTableTop, ...);
/// - foreground object k (k = 0, 1, ... in the order added) owns the labels
///   10 (k + 2) ... 10 (k + 2) + 9, one per part kind: label / 10 - 2 is the
///   object's number, label % 10 its part (see valve_model.hpp for a valve's).

#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "cpatch/core/rigid_transform.hpp"
#include "cpatch/core/types.hpp"
#include "cpatch/sim/poses.hpp"
#include "cpatch/sim/shapes.hpp"

namespace cpatch::sim {

using Rgb = std::array<std::uint8_t, 3>;

constexpr std::uint32_t kLabelNoReturn = 0;
constexpr std::uint32_t kLabelWall = 1;
constexpr std::uint32_t kLabelFloor = 2;
constexpr std::uint32_t kLabelTableTop = 3;
constexpr std::uint32_t kLabelTableLegs = 4;
constexpr std::uint32_t kLabelsPerObject = 10;

/// The first label of foreground object number k.
constexpr std::uint32_t object_label_base(std::size_t k) {
  return static_cast<std::uint32_t>(kLabelsPerObject * (k + 2));
}

enum class ObjectKind {
  kWall, kFloor, kTable,                       // background
  kValve, kPipe, kElbow, kBracket, kOccluder,  // plant
  kGauge, kSphere, kBox, kMug, kBowl, kCan,    // distractors and table objects
};

inline const char* to_string(ObjectKind k) {
  switch (k) {
    case ObjectKind::kWall: return "wall";
    case ObjectKind::kFloor: return "floor";
    case ObjectKind::kTable: return "table";
    case ObjectKind::kValve: return "valve";
    case ObjectKind::kPipe: return "pipe";
    case ObjectKind::kElbow: return "elbow";
    case ObjectKind::kBracket: return "bracket";
    case ObjectKind::kOccluder: return "occluder";
    case ObjectKind::kGauge: return "gauge";
    case ObjectKind::kSphere: return "sphere";
    case ObjectKind::kBox: return "box";
    case ObjectKind::kMug: return "mug";
    case ObjectKind::kBowl: return "bowl";
    case ObjectKind::kCan: return "can";
  }
  return "unknown";
}

/// One primitive placed in the world: what the renderer intersects.
struct Part {
  Shape shape;
  RigidTransformd T_world_part;
  std::uint32_t label = kLabelWall;  ///< written to the cloud where this part is hit
  Rgb color{{180, 180, 180}};        ///< base colour (shaded by the renderer)
  std::size_t object = 0;            ///< index into Scene::objects
};

/// Ground truth of one object (a group of parts).
struct ObjectInfo {
  std::string name;
  ObjectKind kind = ObjectKind::kBox;
  bool background = false;
  RigidTransformd T_world_object;       ///< the object's reference frame (documented per builder)
  std::uint32_t label_min = 0;          ///< its parts' labels lie in [label_min, label_max]
  std::uint32_t label_max = 0;
  std::map<std::string, double> sizes;  ///< named dimensions, e.g. "radius_m", "height_m"
};

/// The exact geometry of a valve wheel (see valve_model.hpp for the model).
/// `centre_world` is the centre of the ring's centre circle; the ring lies in
/// the plane through it perpendicular to `axis_world`.
struct ValveInstance {
  std::size_t object = 0;    ///< index into Scene::objects
  Vec3d centre_world = Vec3d::Zero();
  Vec3d axis_world = Vec3d::UnitY();  ///< unit, from the stem toward the wheel's front
  double ring_radius_m = 0.0;         ///< R: radius of the ring tube's centre circle
  double tube_radius_m = 0.0;         ///< r: ring thickness is 2 r
  int spoke_count = 0;
  int knob_count = 0;
  double outer_radius_m() const { return ring_radius_m + tube_radius_m; }  ///< the paper's "radius"
  double inner_radius_m() const { return ring_radius_m - tube_radius_m; }
};

struct Scene {
  std::string name;
  std::vector<Part> parts;
  std::vector<ObjectInfo> objects;
  std::vector<ValveInstance> valves;
  RigidTransformd T_world_sensor_default;  ///< the builder's suggested viewpoint
  std::size_t foreground_count = 0;        ///< foreground objects added so far (numbers their labels)

  /// Adds a background object with one fixed label in [1, 9]; returns its index.
  std::size_t add_background(std::string object_name, ObjectKind kind, std::uint32_t label,
                             const RigidTransformd& T_world_object = {}) {
    ObjectInfo info{std::move(object_name), kind, true, T_world_object, label, label, {}};
    objects.push_back(std::move(info));
    return objects.size() - 1;
  }
  /// Adds a foreground object; its parts get labels label_min + part.
  std::size_t add_object(std::string object_name, ObjectKind kind, const RigidTransformd& T_world_object) {
    const std::uint32_t base = object_label_base(foreground_count++);
    ObjectInfo info{std::move(object_name), kind, false, T_world_object, base, base + kLabelsPerObject - 1, {}};
    objects.push_back(std::move(info));
    return objects.size() - 1;
  }
  /// Adds a part to `object`: label label_min + part_id (background: the
  /// object's label, part_id ignored). Throws std::invalid_argument when
  /// `object` is not an index into objects or part_id is outside [0, 9].
  void add_part(std::size_t object, int part_id, const Shape& shape, const RigidTransformd& T_world_part, Rgb color) {
    if (object >= objects.size())
      throw std::invalid_argument("Scene::add_part: object " + std::to_string(object) + " does not exist");
    if (part_id < 0 || part_id >= static_cast<int>(kLabelsPerObject))
      throw std::invalid_argument("Scene::add_part: part_id " + std::to_string(part_id) + " outside [0, 9]");
    const ObjectInfo& info = objects[object];
    const std::uint32_t label = info.background ? info.label_min : info.label_min + static_cast<std::uint32_t>(part_id);
    parts.push_back(Part{shape, T_world_part, label, color, object});
  }

  /// False (reason in `why`) when a part is degenerate or badly placed, or
  /// an index or label is inconsistent.
  bool validate(std::string* why = nullptr) const {
    auto fail = [&](const std::string& m) {
      if (why) *why = m;
      return false;
    };
    for (std::size_t i = 0; i < parts.size(); ++i) {
      const Part& p = parts[i];
      std::string reason;
      if (!sim::validate(p.shape, &reason)) return fail("scene part " + std::to_string(i) + ": " + reason);
      if (!is_rigid(p.T_world_part))
        return fail("scene part " + std::to_string(i) + ": T_world_part is not a finite rigid transform");
      if (p.object >= objects.size()) return fail("scene part " + std::to_string(i) + ": object index out of range");
      const ObjectInfo& o = objects[p.object];
      if (p.label == kLabelNoReturn || p.label < o.label_min || p.label > o.label_max)
        return fail("scene part " + std::to_string(i) + ": label " + std::to_string(p.label) +
                    " outside its object's labels");
    }
    for (std::size_t i = 0; i < valves.size(); ++i) {
      const ValveInstance& v = valves[i];
      if (v.object >= objects.size()) return fail("scene valve " + std::to_string(i) + ": object index out of range");
      if (!(v.centre_world.allFinite() && v.axis_world.allFinite() && std::abs(v.axis_world.norm() - 1.0) < 1e-6))
        return fail("scene valve " + std::to_string(i) + ": centre or unit axis not finite");
      if (!(v.tube_radius_m > 0.0 && v.ring_radius_m > v.tube_radius_m))
        return fail("scene valve " + std::to_string(i) + ": needs ring_radius_m > tube_radius_m > 0");
    }
    if (!is_rigid(T_world_sensor_default)) return fail("scene T_world_sensor_default is not a finite rigid transform");
    return true;
  }
};

/// What a scene builder returns: the scene, or why the options were refused.
enum class SceneStatus { kOk, kInvalidOptions };

struct SceneResult {
  SceneStatus status = SceneStatus::kOk;
  std::string message;  ///< names the bad field; empty on success
  Scene scene;
  bool ok() const { return status == SceneStatus::kOk; }
};

inline SceneResult scene_error(std::string message) {
  SceneResult r;
  r.status = SceneStatus::kInvalidOptions;
  r.message = std::move(message);
  return r;
}

}  // namespace cpatch::sim

// Adding your own refinement stage.
//
// A stage is any type with a name() and an apply(CandidateSet&, const
// RefineContext&) that drops candidates with set.drop(...) or rescores them
// (cpatch/refine/stage.hpp). Here two user stages join the paper's stages:
//   - MinHeightStage drops patches lower than a height above the valve
//     centre (say the lower half of the wheel is blocked);
//   - PreferNearStage scores patches by their distance to a point (where the
//     hand is now), so the final selection takes the nearest one.
// The program renders a simulated valve, localizes patches on its ring and
// runs the stages in both pipeline forms: compile-time and built by name.
//
// Run: ./custom_refinement_stage

#include <cstdio>
#include <string>
#include <vector>

#include "cpatch/refine/refine.hpp"
#include "cpatch/sim/sim.hpp"

using namespace cpatch;

// ---- the user stages -------------------------------------------------------

struct MinHeightStage {
  struct Options {
    double min_height_m = 0.0;  ///< above the object centre, along the image's up (-y) [m]
    bool validate(std::string* why) const {
      if (std::isfinite(min_height_m)) return true;
      if (why) *why = "MinHeightStage.min_height_m must be finite";
      return false;
    }
    template <typename V>
    void visit_fields(V& v) {  // lets the registry set it by name
      v("min_height_m", min_height_m);
    }
  } options;

  const char* name() const { return "min_height"; }
  bool validate(std::string* why) const { return options.validate(why); }
  template <typename S>
  void apply(CandidateSet<S>& set, const RefineContext<S>& context) const {
    set.for_each_kept([&](Candidate<S>& c) {
      const double height = -double(c.patch.center().y() - context.object.centre.y());
      if (height < options.min_height_m) set.drop(c, DropReason::kCustom, height);
    });
  }
};

struct PreferNearStage {
  Vec3d point = Vec3d::Zero();  ///< sensor frame [m]
  const char* name() const { return "prefer_near"; }
  void apply(CandidateSet<double>& set, const RefineContext<double>&) const {
    set.for_each_kept([&](Candidate<double>& c) { c.score = -(c.patch.center() - point).norm(); });
  }
};

// ---- a frame to work on ----------------------------------------------------

struct Frame {
  OrganizedCloud cloud;
  ObjectModel<double> valve;
  NeighbourhoodList neighbourhoods;
};

/// A valve 1.2 m in front of the sensor; 16 seeds spread over the ring's
/// points, r-balls of 3 cm around them by brute force (a real node takes
/// seeds and neighbourhoods from the cloud module).
Frame make_frame() {
  Frame f;
  const sim::SceneResult scene = sim::make_valve_scene({});
  const PinholeIntrinsics K = PinholeIntrinsics::kinect_vga();
  const sim::RenderResult render = sim::render(scene.scene, scene.scene.T_world_sensor_default, K);
  const sim::ValveTruth v = sim::ground_truth(scene.scene, scene.scene.T_world_sensor_default, K, &render).valves[0];
  f.cloud = render.cloud;
  f.valve = ObjectModel<double>::circle(v.centre_sensor, v.normal_sensor, v.ring_radius_m);
  std::vector<std::uint32_t> ring;
  for (std::size_t i = 0; i < f.cloud.size(); ++i) {
    if (f.cloud.labels[i] == v.ring_label && f.cloud.points[i].allFinite()) ring.push_back(std::uint32_t(i));
  }
  const int seeds = 16;
  for (int s = 0; s < seeds && !ring.empty(); ++s) {
    const Vec3f c = f.cloud.points[ring[ring.size() * s / seeds]];
    std::vector<std::uint32_t> nb;
    for (std::size_t i = 0; i < f.cloud.size(); ++i) {
      if (f.cloud.points[i].allFinite() && (f.cloud.points[i] - c).norm() <= 0.03f) nb.push_back(std::uint32_t(i));
    }
    f.neighbourhoods.add(nb);
  }
  return f;
}

void print(const char* title, const CandidateSet<double>& set, const GraspAffordance<double>& g) {
  std::printf("%s\n", title);
  for (const StageReport& r : set.reports) {
    std::printf("  %-12s considered %2d, kept %2d\n", r.name.c_str(), r.considered, r.kept);
  }
  if (!g.found()) {
    std::printf("  no grasp: %s\n", g.message.c_str());
    return;
  }
  const Vec3d p = g.T_sensor_hand.translation;
  std::printf("  grasp on seed %d at (%.3f, %.3f, %.3f) m, score %.3f\n", g.seed, p.x(), p.y(), p.z(), g.score);
}

int main() {
  const Frame frame = make_frame();
  BatchLocalizationOptions lo;
  lo.threads = 2;
  lo.validation.neighbourhood_radius = 0.03;
  BatchLocalizer<double, float> localizer;
  BatchLocalizationResult<double> patches;
  localizer.localize(frame.cloud.points, DisparityRangeError::kinect(), frame.neighbourhoods, lo, &patches);
  if (!patches.ok()) {
    std::fprintf(stderr, "localization failed: %s\n", patches.message.c_str());
    return 1;
  }
  RefineContext<double> context;
  context.object = frame.valve;
  const Vec3d hand_now = frame.valve.centre + Vec3d(0.2, -0.1, 0.0);  // right of and above the valve

  // 1. Compile time: the user stages are just more template arguments.
  Pipeline<ValidationStage, GraspFrameStage, OrientationStage, CurvatureStage, MinHeightStage, PreferNearStage> p;
  p.stage<CurvatureStage>().options.hand_half_size_m = 0.03;
  p.stage<MinHeightStage>().options.min_height_m = 0.0;
  p.stage<PreferNearStage>().point = hand_now;
  CandidateSet<double> a = make_candidates(patches);
  print("compile-time pipeline:", a, refine_grasp(p, a, context));

  // 2. Runtime: register the user stages, build the sequence from names.
  StageRegistry<double> registry = builtin_stage_registry<double>();
  registry.add<MinHeightStage>("min_height");
  registry.add("prefer_near", [hand_now](const StageParameters&, AnyStage<double>* out, std::string*) {
    *out = PreferNearStage{hand_now};
    return true;
  });
  std::vector<StageSpec> specs;
  std::string why;
  for (const char* text : {"validation", "grasp_frame", "orientation", "curvature:hand_half_size_m=0.03",
                           "min_height:min_height_m=0.0", "prefer_near"}) {
    StageSpec spec;
    if (!parse_stage_spec(text, &spec, &why)) {
      std::fprintf(stderr, "%s\n", why.c_str());
      return 2;
    }
    specs.push_back(spec);
  }
  RuntimePipeline<double> runtime;
  if (!build_pipeline(registry, specs, &runtime, &why)) {
    std::fprintf(stderr, "%s\n", why.c_str());
    return 2;
  }
  CandidateSet<double> b = make_candidates(patches);
  print("runtime pipeline:", b, refine_grasp(runtime, b, context));
  return 0;
}

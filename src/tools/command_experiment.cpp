// `cpatch experiment valves`: the paper's Table 1 in simulation. 10 valves x
// 5 viewpoints (sim/experiment_set.hpp), the COMAN-like robot in front of
// each valve, the baseline (grasp on the detected circle) against the patch
// affordances, judged by the standard and strict success criteria
// (task/valve_evaluation.hpp). `--sets K` runs K such sets (consecutive
// seeds) and adds them up: one set is 50 trials, and whether the patches
// reach a given count on it is partly the draw.
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cli_args.hpp"
#include "cli_task_json.hpp"
#include "command_registry.hpp"
#include "cpatch/sim/experiment_set.hpp"
#include "cpatch/task/valve_evaluation.hpp"
#include "cpatch/task/valve_scenario.hpp"
#include "cpatch/task/valve_task.hpp"

namespace cpatch::tools {
namespace {

struct MethodOutcome {
  bool detected = false, grasp = false, standard = false, strict = false;
  double centre_mm = NAN, normal_deg = NAN, radius_mm = NAN, refined_radius_mm = NAN;
  GraspCheck check;
  double total_ms = 0;
  std::string failure;  ///< why there is no grasp
};

struct FrameOutcome {
  std::uint64_t set_seed = 0;  ///< the seed of the frame's experiment set
  sim::ExperimentFrame frame;
  double ring_radius = 0, tube_radius = 0;
  MethodOutcome method[2];  ///< 0 baseline, 1 patches
};

constexpr const char* kMethods[2] = {"baseline", "patches"};

double median(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

MethodOutcome evaluate(ValveTask& task, const ValveScenario& s) {
  MethodOutcome m;
  ValveTaskResult r;
  task.set_T_sensor_base(s.T_sensor_base);
  task.run(s.render.cloud, &r);
  m.total_ms = r.timings.get("total");
  if (!r.ok()) {
    m.failure = r.message;
    return m;
  }
  const ValveMatch match = match_valves(r, {s.truth.valves[0]})[0];
  m.detected = match.detection >= 0;
  if (!m.detected) {
    m.failure = "valve not detected";
    return m;
  }
  m.centre_mm = 1000 * match.centre_error_m;
  m.normal_deg = match.normal_error_deg;
  m.radius_mm = 1000 * match.radius_error_m;
  if (match.refined_radius_error_m) m.refined_radius_mm = 1000 * *match.refined_radius_error_m;
  const ValveTaskValve& v = r.valves[static_cast<std::size_t>(match.detection)];
  m.grasp = v.grasp.found();
  if (!m.grasp) {
    m.failure = v.grasp.message;
    return m;
  }
  m.check = *match.grasp;
  m.standard = m.check.standard;
  m.strict = m.check.strict;
  return m;
}

void write_csv(const std::string& path, const std::vector<FrameOutcome>& frames) {
  std::ofstream f(path);
  f << "seed,frame,valve,view,view_angle_deg,distance_m,ring_radius_m,tube_radius_m,method,detected,grasp,standard,"
       "strict,centre_error_mm,normal_error_deg,radius_error_mm,refined_radius_error_mm,ring_distance_mm,radial_error_mm,"
       "y_angle_deg,z_angle_deg,total_ms,failure\n";
  for (const FrameOutcome& o : frames) {
    for (int k = 0; k < 2; ++k) {
      const MethodOutcome& m = o.method[k];
      char line[1024];
      std::snprintf(line, sizeof line,
                    "%llu,%d,%d,%d,%g,%.4f,%.4f,%.4f,%s,%d,%d,%d,%d,%.3f,%.4f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,",
                    static_cast<unsigned long long>(o.set_seed), o.frame.index, o.frame.valve, o.frame.view,
                    o.frame.view_angle_deg, o.frame.distance_m,
                    o.ring_radius, o.tube_radius, kMethods[k], m.detected, m.grasp, m.standard, m.strict, m.centre_mm,
                    m.normal_deg, m.radius_mm, m.refined_radius_mm, 1000 * m.check.ring_distance_m,
                    1000 * m.check.radial_error_m, m.check.y_angle_deg, m.check.z_angle_deg, m.total_ms);
      std::string failure = m.failure;
      std::replace(failure.begin(), failure.end(), '"', '\'');
      f << line << '"' << failure << "\"\n";
    }
  }
}

/// Table 1: successes per viewpoint per method and criterion, plus medians;
/// `valves` is the trials per viewpoint (valves per set x sets).
ordered_json summarise(const std::vector<FrameOutcome>& frames, const std::vector<double>& views, int valves,
                       sim::ExperimentScenes scenes, std::uint64_t first_seed, int sets) {
  ordered_json j;
  j["scenes"] = sim::experiment_scenes_name(scenes);
  j["seed"] = first_seed;
  j["sets"] = sets;
  j["valves"] = valves;
  j["view_angles_deg"] = views;
  for (int k = 0; k < 2; ++k) {
    ordered_json per_view = ordered_json::array();
    int std_total = 0, strict_total = 0;
    std::vector<double> centre, normal, radius, refined, ms;
    for (std::size_t w = 0; w < views.size(); ++w) {
      int ns = 0, nx = 0, nd = 0;
      for (const FrameOutcome& o : frames) {
        if (o.frame.view != static_cast<int>(w)) continue;
        ns += o.method[k].standard, nx += o.method[k].strict, nd += o.method[k].detected;
      }
      per_view.push_back({{"view_angle_deg", views[w]}, {"standard", ns}, {"strict", nx}, {"detected", nd}});
      std_total += ns, strict_total += nx;
    }
    for (const FrameOutcome& o : frames) {
      const MethodOutcome& m = o.method[k];
      centre.push_back(m.centre_mm), normal.push_back(m.normal_deg), radius.push_back(std::abs(m.radius_mm));
      refined.push_back(std::abs(m.refined_radius_mm)), ms.push_back(m.total_ms);
    }
    auto num = [](double v) { return std::isfinite(v) ? ordered_json(v) : ordered_json(nullptr); };
    j[kMethods[k]] = {{"per_view", per_view},
                      {"standard", std_total},
                      {"strict", strict_total},
                      {"frames", frames.size()},
                      {"median_centre_error_mm", num(median(centre))},
                      {"median_normal_error_deg", num(median(normal))},
                      {"median_abs_radius_error_mm", num(median(radius))},
                      {"median_abs_refined_radius_error_mm", num(median(refined))},
                      {"median_total_ms", num(median(ms))},
                      {"max_total_ms", num(ms.empty() ? NAN : *std::max_element(ms.begin(), ms.end()))}};
  }
  return j;
}

void print_table(const ordered_json& s, const std::vector<double>& views) {
  const int valves = s["valves"].get<int>();
  const int sets = s["sets"].get<int>();
  std::printf("valve turning success (simulated Table 1, %s scenes), %d valves per viewpoint",
              s["scenes"].get<std::string>().c_str(), valves);
  if (sets > 1) std::printf(" (%d sets)", sets);
  std::printf("\n");
  std::printf("  %-18s", "viewpoint");
  for (const double a : views) std::printf(" %7.0f", a);
  std::printf("   total\n");
  for (const char* crit : {"standard", "strict"}) {
    for (int k = 0; k < 2; ++k) {
      const ordered_json& m = s[kMethods[k]];
      std::printf("  %-8s %-9s", kMethods[k], crit);
      for (const auto& w : m["per_view"]) {
        const std::string cell = std::to_string(w[crit].get<int>()) + "/" + std::to_string(valves);
        std::printf(" %7s", cell.c_str());
      }
      std::printf("  %2d/%zu\n", m[crit].get<int>(), m["frames"].get<std::size_t>());
    }
  }
  auto val = [](const ordered_json& v) { return v.is_null() ? NAN : v.get<double>(); };
  for (int k = 0; k < 2; ++k) {
    const ordered_json& m = s[kMethods[k]];
    std::printf("  %-8s median errors: centre %.1f mm, normal %.2f deg, |radius| %.1f mm", kMethods[k],
                val(m["median_centre_error_mm"]), val(m["median_normal_error_deg"]), val(m["median_abs_radius_error_mm"]));
    if (k == 1) std::printf(", |refined radius| %.1f mm", val(m["median_abs_refined_radius_error_mm"]));
    std::printf("; time median %.1f ms, max %.1f ms\n", val(m["median_total_ms"]), val(m["max_total_ms"]));
  }
}

int run_experiment(int argc, char** argv) {
  ArgParser args("experiment",
                 "experiment valves [--out DIR] [--seed N] [--sets K] [--scenes clean|plant-wall] [--progress] "
                 "[--hand-radius R] [--turn-deg PHI]");
  args.positional("NAME", "the experiment: valves (the paper's Table 1)", true);
  args.option("out", "DIR", "output folder for experiment.csv and experiment.json (created)", "cpatch-experiment")
      .option("seed", "N", "seed of the experiment set", "2016")
      .option("sets", "K", "experiment sets to run, seeds N to N + K - 1, added up in the table, in [1, 100]", "1")
      .option("scenes", "KIND",
              "clean (the paper's: each valve alone on a wall, Kinect noise) or plant-wall (each valve on a plant "
              "wall: pipes, a bar in front, knobs, distractors, tilted axis, harsh noise)",
              "clean")
      .option("progress", "", "report progress on stderr (default: only when stderr is a terminal)");
  declare_valve_task_options(args, /*with_robot=*/false);
  if (!args.parse(argc, argv)) return 0;
  if (*args.positional_value(0) != "valves")
    throw UsageError("unknown experiment '" + *args.positional_value(0) + "' (expected valves)");
  sim::ExperimentSetOptions eo;
  const auto first_seed = static_cast<std::uint64_t>(args.get_int("seed", 0, 1 << 30));
  const int sets = args.get_int("sets", 1, 100);
  const std::string scenes = args.get("scenes");
  if (scenes == "plant-wall") {
    eo.scenes = sim::ExperimentScenes::kPlantWall;
  } else if (scenes != "clean") {
    throw UsageError("option --scenes expects clean or plant-wall, got '" + scenes + "'");
  }
  ValveTaskOptions options = task_options_from_args(args);
  if (options.baseline) throw UsageError("option --baseline: the experiment runs both methods");
  // The robot knows its sensor: the fit's covariances and the validation's
  // residual limit follow the noise the frames are rendered with.
  options.sensor = sim::experiment_noise(eo.scenes).model;
  namespace fs = std::filesystem;
  const fs::path dir(args.get("out"));
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir)) throw UsageError("option --out: cannot create directory '" + dir.string() + "'");
  const bool progress = args.has("progress") || isatty(STDERR_FILENO);

  ValveTask patches(make_coman_like_upper_body(), options);
  options.baseline = true;
  ValveTask baseline(make_coman_like_upper_body(), options);
  std::vector<FrameOutcome> frames;
  const int total = sets * eo.frame_count();
  for (int set = 0; set < sets; ++set) {
    eo.seed = first_seed + static_cast<std::uint64_t>(set);
    for (int i = 0; i < eo.frame_count(); ++i) {
      sim::ExperimentSetResult f = sim::make_experiment_frame(eo, i);
      if (!f.ok()) throw std::runtime_error(f.message);
      FrameOutcome o;
      o.set_seed = eo.seed;
      o.frame = std::move(f.frames.front());
      sim::RenderOptions ro;
      ro.seed = o.frame.render_seed;
      ro.noise = o.frame.noise;
      const ValveScenario s = make_valve_scenario(o.frame.scene, o.frame.T_world_sensor, ro, 0);
      if (!s.ok()) throw std::runtime_error("experiment seed " + std::to_string(eo.seed) + " frame " + std::to_string(i) + ": " +
                                 s.render.message);
      o.ring_radius = s.truth.valves[0].ring_radius_m;
      o.tube_radius = s.truth.valves[0].tube_radius_m;
      o.method[0] = evaluate(baseline, s);
      o.method[1] = evaluate(patches, s);
      frames.push_back(std::move(o));
      if (progress) std::fprintf(stderr, "\rexperiment: frame %zu/%d", frames.size(), total);
    }
  }
  if (progress) std::fprintf(stderr, "\n");
  const int trials_per_view = eo.valve_count * sets;
  const ordered_json summary = summarise(frames, eo.view_angles_deg, trials_per_view, eo.scenes, first_seed, sets);
  write_csv((dir / "experiment.csv").string(), frames);
  std::string why;
  if (!write_json_file((dir / "experiment.json").string(), summary, &why)) {
    std::fprintf(stderr, "cpatch experiment: %s\n", why.c_str());
    return 1;
  }
  std::vector<std::string> groups;
  for (const double a : eo.view_angles_deg) groups.push_back(std::to_string(static_cast<int>(std::lround(a))) + " deg");
  std::vector<BarSeries> series;
  for (int k = 0; k < 2; ++k) {
    for (const char* crit : {"standard", "strict"}) {
      BarSeries b{std::string(kMethods[k]) + " " + crit, {}};
      for (const auto& w : summary[kMethods[k]]["per_view"]) b.values.push_back(w[crit].get<int>());
      series.push_back(b);
    }
  }
  if (!write_bar_chart_png(groups, series, trials_per_view, "valve turning successes per viewpoint",
                           (dir / "experiment.png").string(), &why)) {
    std::fprintf(stderr, "cpatch experiment: %s\n", why.c_str());
    return 1;
  }
  print_table(summary, eo.view_angles_deg);
  std::printf("  wrote %s/{experiment.csv, experiment.json, experiment.png}\n", dir.string().c_str());
  return 0;
}

const RegisterCommand kExperimentCommand{"experiment", "the paper's valve experiment (Table 1) in simulation: baseline vs patches",
                                  &run_experiment};

}  // namespace
}  // namespace cpatch::tools

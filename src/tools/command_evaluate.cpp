// `cpatch evaluate DATA [--match GLOB] [--method M] [--json FILE]`: scores an
// object segmentation method against per-point ground truth labels (mOSD
// layout: 0 invalid, 1-9 table, >= 20 object parts) over a folder of frames.
#include <fnmatch.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_args.hpp"
#include "command_registry.hpp"
#include "cpatch/cloud/organized_view.hpp"
#include "cpatch/detect/segmentation_method.hpp"
#include "cpatch/detect/segmentation_score.hpp"
#include "cpatch/pcl/pcd_io.hpp"

namespace cpatch::tools {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

/// DATA itself when it is a file, else its entries matching `glob`, sorted
/// by name with numbers compared as numbers (learn2 before learn10).
std::vector<std::string> list_frames(const std::string& data, const std::string& glob) {
  std::error_code ec;
  if (fs::is_regular_file(data, ec)) return {data};
  if (!fs::is_directory(data, ec)) throw std::runtime_error(data + ": no such file or directory");
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(data, ec)) {
    if (e.is_regular_file() && fnmatch(glob.c_str(), e.path().filename().c_str(), 0) == 0) out.push_back(e.path().string());
  }
  auto key = [](const std::string& p) {
    const std::string name = fs::path(p).stem().string();
    const auto digits = name.find_first_of("0123456789");
    const std::string prefix = name.substr(0, digits);
    const long number = digits == std::string::npos ? -1 : std::atol(name.c_str() + digits);
    return std::make_pair(prefix, number);
  };
  std::sort(out.begin(), out.end(), [&](const std::string& a, const std::string& b) { return key(a) < key(b); });
  if (out.empty()) throw std::runtime_error(data + ": no file matches '" + glob + "'");
  return out;
}

struct FrameScore {
  std::string path;
  SegmentationScore score;
  double ms = 0;
};

/// Best of `repeats` runs [ms]: the segmentation is timed without I/O.
FrameScore score_frame(const std::string& path, SegmentationMethod method, const SegmentationScoreOptions& so,
                       int repeats) {
  const PcdReadResult cloud = read_pcd(path);
  if (!cloud.ok()) throw std::runtime_error(cloud.message);
  if (!cloud.cloud.has_labels()) throw std::runtime_error(path + ": no `label` field with ground truth");
  const OrganizedView view = OrganizedView::of(cloud.cloud);
  FrameScore f{path, {}, 1e300};
  SegmentationRun run;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = Clock::now();
    run = run_segmentation(view, method);
    f.ms = std::min(f.ms, std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  if (!run.ok()) throw std::runtime_error(path + ": " + run.message);
  f.score = score_segmentation(cloud.cloud.labels, run.objects.label_image(), so);
  return f;
}

nlohmann::json score_json(const SegmentationScore& s) {
  return {{"parts", s.parts}, {"parts_found", s.parts_found}, {"clusters", s.clusters},
          {"clusters_matched", s.clusters_matched}, {"precision", s.precision()}, {"recall", s.recall()}, {"f1", s.f1()}};
}

int run_evaluate(int argc, char** argv) {
  ArgParser args("evaluate", "evaluate DATA [--match GLOB] [--method M] [--json FILE]");
  args.positional("DATA", "a PCD file with a ground-truth `label` field, or a folder of them", true)
      .option("match", "GLOB", "file names to take from a folder", "*.pcd")
      .option("method", "M", "one of " + segmentation_method_names(), "plane-clusters")
      .option("min-part-size", "N", "ground-truth parts smaller than this do not count toward recall", "300")
      .option("min-iou", "X", "overlap for a match, in [0.5, 1]", "0.5")
      .option("repeat", "N", "time each frame as the best of N runs", "3")
      .option("quiet", "", "print only the total line")
      .option("json", "FILE", "write per-frame and total scores and timings as JSON");
  if (!args.parse(argc, argv)) return 0;
  const auto method = parse_segmentation_method(args.get("method"));
  if (!method) throw UsageError("unknown --method '" + args.get("method") + "' (expected " + segmentation_method_names() + ")");
  SegmentationScoreOptions so;
  so.min_part_size = std::size_t(args.get_int("min-part-size", 1, 100000000));
  so.min_iou = args.get_double("min-iou", 0.5, 1.0);
  const int repeats = args.get_int("repeat", 1, 1000);

  std::vector<std::string> frames;
  try {
    frames = list_frames(*args.positional_value(0), args.get("match"));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cpatch evaluate: %s\n", e.what());
    return 1;
  }
  SegmentationScore total;
  double total_ms = 0;
  nlohmann::json per_frame = nlohmann::json::array();
  for (const auto& path : frames) {
    FrameScore f;
    try {
      f = score_frame(path, *method, so, repeats);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "cpatch evaluate: %s\n", e.what());
      return 1;
    }
    total += f.score;
    total_ms += f.ms;
    if (!args.has("quiet")) {
      std::printf("%-40s parts %3zu found %3zu clusters %3zu matched %3zu  %6.2f ms\n", fs::path(path).filename().c_str(),
                  f.score.parts, f.score.parts_found, f.score.clusters, f.score.clusters_matched, f.ms);
    }
    nlohmann::json j = score_json(f.score);
    j["file"] = path;
    j["ms"] = f.ms;
    per_frame.push_back(j);
  }
  const double mean_ms = total_ms / double(frames.size());
  std::printf("%s: %zu frames, precision %.3f recall %.3f F1 %.3f (%zu/%zu parts, %zu/%zu clusters), %.2f ms/frame\n",
              to_string(*method), frames.size(), total.precision(), total.recall(), total.f1(), total.parts_found,
              total.parts, total.clusters_matched, total.clusters, mean_ms);
  if (args.has("json")) {
    nlohmann::json j = {{"method", to_string(*method)}, {"frames", per_frame}, {"total", score_json(total)},
                        {"mean_ms", mean_ms}, {"min_part_size", so.min_part_size}, {"min_iou", so.min_iou}};
    std::ofstream out(args.get("json"));
    out << j.dump(2) << "\n";
    if (!out) {
      std::fprintf(stderr, "cpatch evaluate: %s: cannot write file\n", args.get("json").c_str());
      return 1;
    }
  }
  return 0;
}

const RegisterCommand kEvaluateCommand{"evaluate", "score a segmentation method against ground-truth labels (mOSD)",
                                  &run_evaluate};

}  // namespace
}  // namespace cpatch::tools

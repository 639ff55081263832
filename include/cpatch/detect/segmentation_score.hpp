#pragma once
/// \file
/// Scores an object segmentation against per-point ground truth labels, as
/// in the object segmentation database (OSD / mOSD) evaluations:
///
/// - ground-truth object parts are the labels >= first_object_label (mOSD:
///   0 invalid, 1-9 table, 20, 21, ... parts of objects; disjoint parts of
///   one object carry different labels);
/// - a part of at least min_part_size points is *found* when one predicted
///   cluster overlaps it with IoU >= min_iou;
/// - a predicted cluster is *matched* when its IoU with some object part (of
///   any size) is >= min_iou;
/// - recall = found / parts, precision = matched / clusters,
///   F1 = 2 P R / (P + R).
///
/// With min_iou >= 0.5 a cluster can match at most one part and a part at
/// most one cluster, so no assignment step is needed. Sum the counts of
/// several frames with `+=` for the totals over a data set (micro average).

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "cpatch/core/span.hpp"

namespace cpatch {

struct SegmentationScoreOptions {
  std::size_t min_part_size = 300;        ///< smaller parts do not count toward recall
  double min_iou = 0.5;                   ///< overlap needed for a match, in [0.5, 1]
  std::uint32_t first_object_label = 20;  ///< ground-truth labels from here on are object parts

  bool validate(std::string* why = nullptr) const {
    if (!(min_iou >= 0.5 && min_iou <= 1.0)) {
      if (why) *why = "SegmentationScoreOptions.min_iou = " + std::to_string(min_iou) + ", expected in [0.5, 1]";
      return false;
    }
    return true;
  }
};

enum class ScoreStatus { kOk, kInvalidOptions, kSizeMismatch };

struct SegmentationScore {
  ScoreStatus status = ScoreStatus::kOk;
  std::string message;
  std::size_t parts = 0;             ///< ground-truth parts of >= min_part_size points
  std::size_t parts_found = 0;       ///< of those, found by a cluster
  std::size_t clusters = 0;          ///< predicted clusters (labels > 0)
  std::size_t clusters_matched = 0;  ///< clusters matching some part

  bool ok() const { return status == ScoreStatus::kOk; }
  /// 1 when there are no clusters (nothing was claimed wrongly).
  double precision() const { return clusters ? double(clusters_matched) / double(clusters) : 1.0; }
  /// 1 when there are no parts (nothing could be missed).
  double recall() const { return parts ? double(parts_found) / double(parts) : 1.0; }
  double f1() const {
    const double p = precision(), r = recall();
    return p + r > 0 ? 2 * p * r / (p + r) : 0.0;
  }
  SegmentationScore& operator+=(const SegmentationScore& o) {
    parts += o.parts;
    parts_found += o.parts_found;
    clusters += o.clusters;
    clusters_matched += o.clusters_matched;
    return *this;
  }
};

namespace detail {
/// Dense ids for the distinct values of `labels` (value 0 of `ignore_below`
/// and below maps to -1); returns the number of ids.
inline std::size_t dense_ids(Span<const std::uint32_t> labels, std::uint32_t ignore_below, std::vector<std::uint32_t>* values,
                             std::vector<std::int32_t>* ids) {
  values->assign(labels.begin(), labels.end());
  std::sort(values->begin(), values->end());
  values->erase(std::unique(values->begin(), values->end()), values->end());
  values->erase(values->begin(), std::lower_bound(values->begin(), values->end(), ignore_below));
  ids->resize(labels.size());
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const auto it = std::lower_bound(values->begin(), values->end(), labels[i]);
    (*ids)[i] = (it != values->end() && *it == labels[i]) ? std::int32_t(it - values->begin()) : -1;
  }
  return values->size();
}
}  // namespace detail

/// Scores `predicted` (0 = no object, k > 0 = cluster k) against `truth`;
/// both have one entry per point of the same cloud.
inline SegmentationScore score_segmentation(Span<const std::uint32_t> truth, Span<const std::uint32_t> predicted,
                                            const SegmentationScoreOptions& options = {}) {
  SegmentationScore s;
  std::string why;
  if (!options.validate(&why)) {
    s.status = ScoreStatus::kInvalidOptions;
    s.message = why;
    return s;
  }
  if (truth.size() != predicted.size()) {
    s.status = ScoreStatus::kSizeMismatch;
    s.message = "ground truth has " + std::to_string(truth.size()) + " labels, the segmentation " +
                std::to_string(predicted.size());
    return s;
  }
  std::vector<std::uint32_t> tv, pv;
  std::vector<std::int32_t> ti, pi;
  const std::size_t nt = detail::dense_ids(truth, options.first_object_label, &tv, &ti);
  const std::size_t np = detail::dense_ids(predicted, 1, &pv, &pi);
  std::vector<std::size_t> t_size(nt, 0), p_size(np, 0), both(nt * np, 0);
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (ti[i] >= 0) ++t_size[std::size_t(ti[i])];
    if (pi[i] >= 0) ++p_size[std::size_t(pi[i])];
    if (ti[i] >= 0 && pi[i] >= 0) ++both[std::size_t(ti[i]) * np + std::size_t(pi[i])];
  }
  auto iou = [&](std::size_t t, std::size_t p) {
    const double inter = double(both[t * np + p]);
    return inter / (double(t_size[t]) + double(p_size[p]) - inter);
  };
  s.clusters = np;
  std::vector<bool> matched(np, false);
  for (std::size_t t = 0; t < nt; ++t) {
    bool found = false;
    for (std::size_t p = 0; p < np; ++p) {
      if (both[t * np + p] > 0 && iou(t, p) >= options.min_iou) {
        found = true;
        matched[p] = true;
      }
    }
    if (t_size[t] >= options.min_part_size) {
      ++s.parts;
      s.parts_found += found ? 1 : 0;
    }
  }
  s.clusters_matched = std::size_t(std::count(matched.begin(), matched.end(), true));
  return s;
}

}  // namespace cpatch

#pragma once
/// \file
/// Wall-clock time per named step of a task [ms], in the order the steps
/// first ran; a step that runs several times (once per valve) accumulates.

#include <chrono>
#include <string>
#include <utility>
#include <vector>

namespace cpatch {

class StageTimings {
 public:
  /// Adds `ms` to step `name` (appended on first use).
  void add(const std::string& name, double ms) {
    for (auto& e : entries_) {
      if (e.first == name) {
        e.second += ms;
        return;
      }
    }
    entries_.emplace_back(name, ms);
  }
  /// The time of `name` [ms], 0 when it never ran.
  double get(const std::string& name) const {
    for (const auto& e : entries_) {
      if (e.first == name) return e.second;
    }
    return 0.0;
  }
  const std::vector<std::pair<std::string, double>>& entries() const { return entries_; }
  void clear() { entries_.clear(); }

 private:
  std::vector<std::pair<std::string, double>> entries_;
};

/// Times a scope (or up to stop()) into a StageTimings entry.
class ScopedTimer {
 public:
  ScopedTimer(StageTimings* timings, std::string name)
      : timings_(timings), name_(std::move(name)), start_(std::chrono::steady_clock::now()) {}
  ScopedTimer(const ScopedTimer&) = delete;
  ScopedTimer& operator=(const ScopedTimer&) = delete;
  ~ScopedTimer() { stop(); }
  void stop() {
    if (timings_ == nullptr) return;
    timings_->add(name_, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start_).count());
    timings_ = nullptr;
  }

 private:
  StageTimings* timings_;
  std::string name_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace cpatch

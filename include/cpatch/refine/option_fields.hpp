#pragma once
/// \file
/// Setting and listing stage options by field name, for the runtime
/// registry and the tools: `{"max_z_angle_deg", "30"}` assigns the field of
/// that name. An Options aggregate opts in with a member
/// \code
///   template <typename V> void visit_fields(V& v) {
///     v("max_z_angle_deg", max_z_angle_deg);                       // double, int or bool
///     v("centre_direction", centre_direction, kCentreDirectionNames); // enum 0..N-1 by name
///   }
/// \endcode
/// Fields that are not plain numbers (a transform, nested solver options)
/// are set in code; visit_fields lists only what text can express.

#include <cerrno>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

namespace cpatch {

/// Option settings by name, as text, applied in order.
using StageParameters = std::vector<std::pair<std::string, std::string>>;

namespace detail {

/// Assigns one (key, value) pair to the field of that name.
class FieldAssigner {
 public:
  FieldAssigner(const std::string& key, const std::string& value) : key_(key), value_(value) {}

  void operator()(const char* name, double& field) {
    if (!match(name)) return;
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(value_.c_str(), &end);
    if (end == value_.c_str() || *end != '\0' || errno == ERANGE) return fail("a number");
    field = v;
  }
  void operator()(const char* name, int& field) {
    if (!match(name)) return;
    char* end = nullptr;
    errno = 0;
    const long v = std::strtol(value_.c_str(), &end, 10);
    if (end == value_.c_str() || *end != '\0' || errno == ERANGE || v < -2147483647L || v > 2147483647L)
      return fail("an integer");
    field = static_cast<int>(v);
  }
  void operator()(const char* name, bool& field) {
    if (!match(name)) return;
    if (value_ == "true" || value_ == "1") {
      field = true;
    } else if (value_ == "false" || value_ == "0") {
      field = false;
    } else {
      fail("true or false");
    }
  }
  template <typename E, std::size_t N>
  void operator()(const char* name, E& field, const char* const (&names)[N]) {
    if (!match(name)) return;
    for (std::size_t i = 0; i < N; ++i) {
      if (value_ == names[i]) {
        field = static_cast<E>(i);
        return;
      }
    }
    std::string list;
    for (std::size_t i = 0; i < N; ++i) list += (i ? ", " : "") + std::string(names[i]);
    fail(("one of " + list).c_str());
  }

  bool matched() const { return matched_; }
  const std::string& error() const { return error_; }

 private:
  bool match(const char* name) {
    if (key_ != name) return false;
    matched_ = true;
    return true;
  }
  void fail(const char* expected) { error_ = key_ + " = '" + value_ + "', expected " + expected; }

  const std::string& key_;
  const std::string& value_;
  bool matched_ = false;
  std::string error_;
};

/// Lists every field as (name, value as text).
class FieldLister {
 public:
  explicit FieldLister(StageParameters* out) : out_(out) {}
  void operator()(const char* name, double field) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", field);
    out_->emplace_back(name, buf);
  }
  void operator()(const char* name, int field) { out_->emplace_back(name, std::to_string(field)); }
  void operator()(const char* name, bool field) { out_->emplace_back(name, field ? "true" : "false"); }
  template <typename E, std::size_t N>
  void operator()(const char* name, E field, const char* const (&names)[N]) {
    const auto i = static_cast<std::size_t>(field);
    out_->emplace_back(name, i < N ? names[i] : "?");
  }

 private:
  StageParameters* out_;
};

}  // namespace detail

/// Applies `parameters` to `options` in order. False (with `why` naming the
/// key, its value and what was expected) on an unknown key or a value that
/// does not parse; fields assigned before the bad pair keep their new value.
/// Range checks are options.validate()'s business.
template <typename Options>
bool assign_fields(Options& options, const StageParameters& parameters, std::string* why = nullptr) {
  for (const auto& [key, value] : parameters) {
    detail::FieldAssigner assign(key, value);
    options.visit_fields(assign);
    if (!assign.matched()) {
      if (why) {
        StageParameters known;
        Options copy = options;
        detail::FieldLister lister(&known);
        copy.visit_fields(lister);
        std::string list;
        for (const auto& k : known) list += (list.empty() ? "" : ", ") + k.first;
        *why = "unknown option '" + key + "' (known: " + list + ")";
      }
      return false;
    }
    if (!assign.error().empty()) {
      if (why) *why = assign.error();
      return false;
    }
  }
  return true;
}

/// Every field of `options` as (name, value as text), in declaration order.
template <typename Options>
StageParameters list_fields(Options options) {
  StageParameters out;
  detail::FieldLister lister(&out);
  options.visit_fields(lister);
  return out;
}

}  // namespace cpatch

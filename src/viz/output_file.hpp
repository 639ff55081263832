#pragma once
// Shared by the PNG and PLY writers (not installed).
#include <sys/stat.h>

#include <cstdio>
#include <string>

namespace cpatch::viz::detail {

/// Removes a partly written output, but only when the path names a regular
/// file: never a device (/dev/full), a pipe or anything else it may name.
inline void remove_partial_output(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode)) std::remove(path.c_str());
}

/// Stores `message` in `*error` (when given) and returns false.
inline bool fail(std::string* error, const std::string& message) {
  if (error) *error = message;
  return false;
}

}  // namespace cpatch::viz::detail

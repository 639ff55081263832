#pragma once
// Shared by the viz tests (one definition per name, for unity builds).

#include <unistd.h>

#include <string>

#include <gtest/gtest.h>

#include "cpatch/viz/image.hpp"

namespace cpatch::viz::test {

inline const Rgb8 kBlack{0, 0, 0};
inline const Rgb8 kRed{255, 0, 0};

/// Pixels that differ from `background`.
inline int count_not(const Image& im, Rgb8 background) {
  int n = 0;
  for (const Rgb8& p : im.pixels()) n += p != background ? 1 : 0;
  return n;
}

/// A file name in gtest's temporary directory, unique to this process.
inline std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "cpatch_viz_" + std::to_string(::getpid()) + "_" + name;
}

}  // namespace cpatch::viz::test

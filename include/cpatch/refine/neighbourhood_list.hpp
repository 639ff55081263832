#pragma once
/// \file
/// The seed neighbourhoods of one object, as lists of indices into a point
/// array (an organized cloud's grid, an object's point list...), stored flat:
/// one index array and one offset per neighbourhood. Whatever finds the
/// neighbourhoods (cloud/'s r-ball back-projection, a k-d tree, a test's
/// brute force) appends them here; the batch localization reads them.
///
/// \code
///   NeighbourhoodList list;
///   for (seed : seeds) {
///     radius_neighbourhood(view, seed, r, &nb);
///     list.add(nb.indices());
///   }
/// \endcode
///
/// Reuse one list across frames: clear() keeps the storage.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "cpatch/core/span.hpp"

namespace cpatch {

class NeighbourhoodList {
 public:
  NeighbourhoodList() = default;

  /// Number of neighbourhoods.
  int size() const { return static_cast<int>(offsets_.size()) - 1; }
  bool empty() const { return size() == 0; }
  /// Indices of all neighbourhoods together.
  std::size_t total_indices() const { return indices_.size(); }
  /// The size of the largest neighbourhood (0 when empty): what a fitter's
  /// buffers must hold for every neighbourhood of the list.
  std::size_t largest() const { return largest_; }

  /// The indices of neighbourhood i (0 <= i < size()).
  Span<const std::uint32_t> operator[](int i) const {
    const std::size_t b = offsets_[static_cast<std::size_t>(i)], e = offsets_[static_cast<std::size_t>(i) + 1];
    return {indices_.data() + b, e - b};
  }

  /// Appends one neighbourhood (it may be empty).
  void add(Span<const std::uint32_t> indices) {
    indices_.insert(indices_.end(), indices.begin(), indices.end());
    offsets_.push_back(indices_.size());
    if (indices.size() > largest_) largest_ = indices.size();
  }
  void clear() {
    indices_.clear();
    offsets_.resize(1);
    largest_ = 0;
  }
  void reserve(int neighbourhoods, std::size_t total) {
    offsets_.reserve(static_cast<std::size_t>(neighbourhoods) + 1);
    indices_.reserve(total);
  }

 private:
  std::vector<std::uint32_t> indices_;
  std::vector<std::size_t> offsets_ = std::vector<std::size_t>(1, 0);
  std::size_t largest_ = 0;
};

}  // namespace cpatch

#pragma once
/// \file
/// A minimal non-owning view of contiguous elements (C++17 has no std::span).

#include <cstddef>
#include <vector>

namespace cpatch {

/// Non-owning view of `size()` contiguous `T`. Cheap to copy; the viewed
/// storage must outlive the span.
template <typename T>
class Span {
 public:
  constexpr Span() noexcept = default;
  constexpr Span(T* data, std::size_t size) noexcept : data_(data), size_(size) {}
  template <typename U, typename Alloc>
  Span(const std::vector<U, Alloc>& v) noexcept  // NOLINT: implicit on purpose
      : data_(v.data()), size_(v.size()) {}
  template <typename U, typename Alloc>
  Span(std::vector<U, Alloc>& v) noexcept  // NOLINT: implicit on purpose
      : data_(v.data()), size_(v.size()) {}

  constexpr T* data() const noexcept { return data_; }
  constexpr std::size_t size() const noexcept { return size_; }
  constexpr bool empty() const noexcept { return size_ == 0; }
  constexpr T& operator[](std::size_t i) const noexcept { return data_[i]; }
  constexpr T* begin() const noexcept { return data_; }
  constexpr T* end() const noexcept { return data_ + size_; }

 private:
  T* data_ = nullptr;
  std::size_t size_ = 0;
};

}  // namespace cpatch

// Span: a pointer and a length over caller-owned memory (C++17 has no std::span).
#pragma once

#include <array>
#include <cstddef>

namespace busrange {

template <typename T>
class Span {
 public:
  constexpr Span() = default;
  constexpr Span(T* data, std::size_t size) : data_(data), size_(size) {}
  template <std::size_t N>
  constexpr Span(T (&array)[N]) : data_(array), size_(N) {}  // NOLINT: implicit by design
  template <typename U, std::size_t N>
  constexpr Span(std::array<U, N>& array) : data_(array.data()), size_(N) {}  // NOLINT
  template <typename U, std::size_t N>
  constexpr Span(const std::array<U, N>& array) : data_(array.data()), size_(N) {}  // NOLINT

  constexpr T* data() const { return data_; }
  constexpr std::size_t size() const { return size_; }
  constexpr bool empty() const { return size_ == 0; }
  constexpr T& operator[](std::size_t i) const { return data_[i]; }
  constexpr T* begin() const { return data_; }
  constexpr T* end() const { return data_ + size_; }
  constexpr Span subspan(std::size_t offset, std::size_t count) const {
    return Span(data_ + offset, count);
  }

 private:
  T* data_ = nullptr;
  std::size_t size_ = 0;
};

}  // namespace busrange

// SampleWindow<T, N>: the last `size` (<= N, odd) samples of a signal with their times, and
// the least-squares slope through them. The estimator takes the acceleration from the
// speed signal this way, and `busrange extract` takes the network's training set with the
// same class, so the network sees at run time the inputs it learnt from.
//
// The slope of a full window belongs to its middle sample: a centred estimate, without the
// lag of a causal filter, (size - 1) / 2 samples behind the newest. Times are kept relative
// to the newest sample (no growing clock, so float keeps its precision).
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware/numerics/scalar.hpp"

namespace busrange::numerics {

template <typename T, std::size_t N>
class SampleWindow {
  static_assert(N >= 3 && N % 2 == 1, "an odd window of at least 3 samples");

 public:
  // `size`: odd, 3..N (the configuration checks it).
  explicit constexpr SampleWindow(std::size_t size = N) : size_(size < 3 ? 3 : (size > N ? N : size | 1u)) {}

  void clear() { count_ = 0; }

  // A sample `dt_s` after the previous one (ignored for the first).
  void push(T value, T dt_s) {
    if (count_ == size_) {
      for (std::size_t i = 1; i < size_; ++i) {
        t_[i - 1] = t_[i];
        v_[i - 1] = v_[i];
      }
      --count_;
    }
    for (std::size_t i = 0; i < count_; ++i) t_[i] = t_[i] - dt_s;
    t_[count_] = T(0);
    v_[count_] = value;
    ++count_;
  }

  std::size_t count() const { return count_; }
  bool full() const { return count_ == size_; }
  std::size_t size() const { return size_; }
  T newest() const { return v_[count_ - 1]; }  // precondition: count() > 0
  T middle() const { return v_[count_ / 2]; }   // the full window's centre sample
  T middle_age_s() const { return -t_[count_ / 2]; }

  // The least-squares slope through the samples there are (at least 2; 0 with fewer), with
  // times relative to the middle sample: sum (t - t_mean)(v - v_mean) / sum (t - t_mean)^2.
  T slope() const {
    if (count_ < 2) return T(0);
    const T t_mid = t_[count_ / 2];
    T t_mean = T(0), v_mean = T(0);
    for (std::size_t i = 0; i < count_; ++i) {
      t_mean = t_mean + (t_[i] - t_mid);
      v_mean = v_mean + v_[i];
    }
    const T n = from_int<T>(static_cast<std::int32_t>(count_));
    t_mean = t_mean / n;
    v_mean = v_mean / n;
    T sxy = T(0), sxx = T(0);
    for (std::size_t i = 0; i < count_; ++i) {
      const T dt = (t_[i] - t_mid) - t_mean;
      sxy = sxy + dt * (v_[i] - v_mean);
      sxx = sxx + dt * dt;
    }
    return sxx > T(0) ? sxy / sxx : T(0);
  }

 private:
  std::size_t size_;
  std::size_t count_ = 0;
  T t_[N]{};
  T v_[N]{};
};

}  // namespace busrange::numerics

// Monotonic time for every stage: int64 nanoseconds on std::chrono::steady_clock.
//
// All timestamps inside arfluid are `int64_t` nanoseconds from this clock and
// carry `_ns` in their names; files store seconds as decimals (`_s`). Frame ids
// count input frames from 0.
#pragma once

#include <chrono>
#include <cstdint>

namespace arfluid {

using FrameId = std::int64_t;
inline constexpr FrameId kNoFrame = -1;

// Nanoseconds on the monotonic clock shared by all threads.
inline std::int64_t now_ns() noexcept {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

inline constexpr double ns_to_s(std::int64_t t_ns) noexcept { return static_cast<double>(t_ns) * 1e-9; }
inline constexpr std::int64_t s_to_ns(double t_s) noexcept {
  return static_cast<std::int64_t>(t_s * 1e9 + (t_s >= 0 ? 0.5 : -0.5));
}

}  // namespace arfluid

// A value stamped with the frame it belongs to and the time it describes.
//
// Every hand-off between stages carries one of these so that a frame can be
// followed through the pipeline (tracing) and latency measured end to end:
// `frame_id` is the input frame the value derives from, `t_ns` the instant the
// value describes (grab time for a frame, the step's own time for a sim state),
// `origin_ns` the grab time of the frame that started the chain.
#pragma once

#include <cstdint>
#include <utility>

#include "runtime/time.hpp"

namespace arfluid {

template <typename T>
struct Stamped {
  FrameId frame_id = kNoFrame;
  std::int64_t t_ns = 0;
  std::int64_t origin_ns = 0;
  T value{};
};

template <typename T>
Stamped<T> stamp(FrameId frame_id, std::int64_t t_ns, T value, std::int64_t origin_ns) {
  return Stamped<T>{frame_id, t_ns, origin_ns, std::move(value)};
}

}  // namespace arfluid

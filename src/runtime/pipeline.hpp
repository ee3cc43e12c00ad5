// Pipeline: stages in flow order, started and stopped in the order that keeps
// every hand-off safe.
//
// Start goes from the last stage to the first, so each consumer is waiting
// before its producer begins. Stop goes from the first (the source) to the
// last: once a stage has stopped, nothing new reaches its successor, whose
// drain therefore ends; with kDiscard each stage throws away what is left in
// its inputs. Either way, after stop() every queue between the stages is empty
// and every item is accounted for as delivered or dropped.
// The pipeline holds no data: stages meet only through the queues and
// mailboxes their owner wires between them.
#pragma once

#include <optional>
#include <vector>

#include "runtime/stage.hpp"

namespace arfluid {

class Pipeline {
 public:
  // Adds a stage after the ones already added (upstream first).
  void add(Stage& stage) { stages_.push_back(&stage); }

  // Starts every stage; if one cannot start, the ones started are stopped again.
  void start() {
    for (auto it = stages_.rbegin(); it != stages_.rend(); ++it) {
      try {
        (*it)->start();
      } catch (...) {
        stop();
        throw;
      }
    }
  }
  // Stops every stage, each by its own policy or all by `policy`.
  void stop(std::optional<StopPolicy> policy = std::nullopt) {
    for (Stage* s : stages_) {
      if (policy) s->stop(*policy);
      else s->stop();
    }
  }

  bool failed() const noexcept {
    for (const Stage* s : stages_) {
      if (s->failed()) return true;
    }
    return false;
  }
  // Rethrows the first stage failure (in flow order), if any.
  void rethrow_if_failed() const {
    for (const Stage* s : stages_) s->rethrow_if_failed();
  }
  const std::vector<Stage*>& stages() const noexcept { return stages_; }

 private:
  std::vector<Stage*> stages_;
};

}  // namespace arfluid

// FifoTokens: one stage's producer and consumer tokens of a BoundedFifo, made
// on first use, so that each is created on the thread that uses it (a token is
// for one thread at a time; see bounded_fifo.hpp).
#pragma once

#include <memory>

#include "runtime/bounded_fifo.hpp"

namespace arfluid {

template <typename T>
class FifoTokens {
 public:
  explicit FifoTokens(BoundedFifo<T>& fifo) : fifo_(fifo) {}

  typename BoundedFifo<T>::Producer& producer() {
    if (!producer_) producer_ = std::make_unique<typename BoundedFifo<T>::Producer>(fifo_);
    return *producer_;
  }
  typename BoundedFifo<T>::Consumer& consumer() {
    if (!consumer_) consumer_ = std::make_unique<typename BoundedFifo<T>::Consumer>(fifo_);
    return *consumer_;
  }

 private:
  BoundedFifo<T>& fifo_;
  std::unique_ptr<typename BoundedFifo<T>::Producer> producer_;
  std::unique_ptr<typename BoundedFifo<T>::Consumer> consumer_;
};

}  // namespace arfluid

// Device and pinned host arrays that grow geometrically and never shrink, for
// buffers whose size follows the data (the mesh's bricks, vertices and
// triangles): a steady scene allocates nothing once its sizes stop growing.
// Every allocation is checked (cuda_check.hpp); contents are not kept on growth.
#pragma once

#include <algorithm>
#include <cstddef>

#include <cuda_runtime_api.h>

#include "cuda/cuda_check.hpp"

namespace arfluid::cuda {

template <class T, bool kPinned>
class GrowingArray {
 public:
  GrowingArray() = default;
  GrowingArray(const GrowingArray&) = delete;
  GrowingArray& operator=(const GrowingArray&) = delete;
  ~GrowingArray() { release(); }

  // Room for at least `count` elements (1.5x the request when it must grow).
  T* fit(size_t count) {
    if (count > capacity_) {
      release();
      const size_t grown = std::max<size_t>(count + count / 2, 64);
      void* p = nullptr;
      if constexpr (kPinned) {
        ARFLUID_CUDA_CHECK(cudaMallocHost(&p, grown * sizeof(T)));
      } else {
        ARFLUID_CUDA_CHECK(cudaMalloc(&p, grown * sizeof(T)));
      }
      data_ = static_cast<T*>(p);
      capacity_ = grown;
    }
    return data_;
  }

  T* data() const noexcept { return data_; }
  size_t capacity() const noexcept { return capacity_; }

 private:
  void release() noexcept {
    // Teardown and regrowth: nothing to report a failed free to.
    if (data_) {
      if constexpr (kPinned) {
        cudaFreeHost(data_);
      } else {
        cudaFree(data_);
      }
    }
    data_ = nullptr;
    capacity_ = 0;
  }

  T* data_ = nullptr;
  size_t capacity_ = 0;
};

template <class T>
using DeviceArray = GrowingArray<T, false>;
template <class T>
using PinnedArray = GrowingArray<T, true>;

}  // namespace arfluid::cuda

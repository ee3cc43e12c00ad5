// Host memory of the Mesh's arrays (mesh.hpp): plain heap memory, or memory
// from an allocator that a backend names for the allocations it makes.
//
// Why: the CUDA mesher (cuda/mesh/surface_mesher.cpp) downloads each mesh, and
// a device-to-host copy runs at full speed only into page-locked (pinned)
// memory. Copying into pinned staging buffers and then into the Mesh's vectors
// cost more host time than the whole GPU build at 1M particles. Instead the
// Mesh's own arrays are pinned, so the mesh lands where its users read it in
// one copy. Registering the vectors' memory with CUDA instead was rejected: a
// vector frees and reallocates its memory without telling anyone, and memory
// freed while registered (or registered per build) is a bug or a cost.
//
// How: MeshArray is a std::vector with MeshAllocator. An allocation made on a
// thread inside a HostMemoryScope comes from that scope's HostMemory (the CUDA
// mesher's: cudaMallocHost); any other comes from operator new. Each block
// records in a small header the function that frees it, so a Mesh can be
// moved, swapped, copied and destroyed on any thread, after the scope ended,
// in a build with or without CUDA, and every block goes back where it came from.
// Copies allocate plain memory (outside a scope); only the mesher's own
// reservations are pinned.
//
// MeshAllocator also default-initialises on resize(n): the new elements are
// left unset (as Eigen's vectors always are), so sizing an array that a copy or
// a loop is about to fill costs no pass over it. Every Mesh writer fills what it
// resizes (marching cubes on either backend, speck removal shrinks; PLY and
// tests push_back or assign).
#pragma once

#include <cstddef>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

namespace arfluid::mesh {

struct HostMemory {
  void* (*allocate)(size_t bytes);    // throws on failure
  void (*release)(void* p) noexcept;  // of what allocate returned
};

// While alive, this thread's MeshArray allocations come from `memory`. Scopes nest.
class HostMemoryScope {
 public:
  explicit HostMemoryScope(const HostMemory& memory) noexcept;
  ~HostMemoryScope();
  HostMemoryScope(const HostMemoryScope&) = delete;
  HostMemoryScope& operator=(const HostMemoryScope&) = delete;

 private:
  const HostMemory* previous_;
};

namespace detail {
constexpr size_t kHeader = alignof(std::max_align_t);  // keeps the data as aligned as operator new's
void* allocate_block(size_t bytes);                    // returns the data, header before it
void release_block(void* data) noexcept;
bool block_from(const void* data, const HostMemory& memory) noexcept;
}  // namespace detail

// Whether `data` (a MeshArray's data(), or null) came from `memory`.
inline bool allocated_from(const void* data, const HostMemory& memory) noexcept {
  return data != nullptr && detail::block_from(data, memory);
}

template <class T>
struct MeshAllocator {
  static_assert(alignof(T) <= detail::kHeader, "the header would misalign T");
  using value_type = T;
  using is_always_equal = std::true_type;  // a block's header says how to free it

  MeshAllocator() noexcept = default;
  template <class U>
  MeshAllocator(const MeshAllocator<U>&) noexcept {}

  T* allocate(size_t n) {
    if (n > (static_cast<size_t>(-1) - detail::kHeader) / sizeof(T)) throw std::bad_array_new_length();
    return static_cast<T*>(detail::allocate_block(n * sizeof(T)));
  }
  void deallocate(T* p, size_t) noexcept { detail::release_block(p); }

  // resize(n) and vector(n): default-initialise (see above).
  template <class U>
  void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }

  template <class U>
  bool operator==(const MeshAllocator<U>&) const noexcept {
    return true;
  }
};

template <class T>
using MeshArray = std::vector<T, MeshAllocator<T>>;

// Sizes `a` to n elements (unset) in memory from `memory`: its block is kept
// when it came from there and holds n, else replaced by one of 1.5 n (a growing
// mesh reallocates a logarithmic number of times). Contents are not kept.
template <class T>
void fit_from(MeshArray<T>& a, size_t n, const HostMemory& memory) {
  if (n == 0) {
    a.clear();
    return;
  }
  if (a.capacity() < n || !allocated_from(a.data(), memory)) {
    MeshArray<T> fresh;
    {
      const HostMemoryScope scope(memory);
      fresh.reserve(n + n / 2);
    }
    a.swap(fresh);  // the old block is freed with fresh, by its own release
  }
  a.resize(n);
}

}  // namespace arfluid::mesh

// Host memory of the Mesh's arrays (see mesh_memory.hpp).
#include "mesh/mesh_memory.hpp"

#include <cstring>

namespace arfluid::mesh {

namespace {

void* plain_allocate(size_t bytes) { return ::operator new(bytes); }
void plain_release(void* p) noexcept { ::operator delete(p); }
constexpr HostMemory kPlain{&plain_allocate, &plain_release};

thread_local const HostMemory* t_memory = nullptr;  // this thread's innermost scope's

using Release = void (*)(void*) noexcept;
static_assert(sizeof(Release) <= detail::kHeader);

}  // namespace

HostMemoryScope::HostMemoryScope(const HostMemory& memory) noexcept : previous_(t_memory) { t_memory = &memory; }
HostMemoryScope::~HostMemoryScope() { t_memory = previous_; }

namespace detail {

void* allocate_block(size_t bytes) {
  const HostMemory& memory = t_memory ? *t_memory : kPlain;
  char* block = static_cast<char*>(memory.allocate(kHeader + bytes));
  const Release release = memory.release;
  std::memcpy(block, &release, sizeof release);
  return block + kHeader;
}

void release_block(void* data) noexcept {
  if (data == nullptr) return;
  char* block = static_cast<char*>(data) - kHeader;
  Release release;
  std::memcpy(&release, block, sizeof release);
  release(block);
}

bool block_from(const void* data, const HostMemory& memory) noexcept {
  Release release;
  std::memcpy(&release, static_cast<const char*>(data) - kHeader, sizeof release);
  return release == memory.release;
}

}  // namespace detail

}  // namespace arfluid::mesh

// MeshArray's memory (mesh_memory.hpp): blocks from a scope's HostMemory go
// back to it whenever and wherever they are freed, everything else is plain,
// and fit_from keeps a block that fits and grows geometrically. The CUDA
// mesher's pinned memory is this with cudaMallocHost; here a counting fake.
#include <gtest/gtest.h>

#include <cstdlib>
#include <thread>
#include <utility>

#include "mesh/mesh.hpp"
#include "mesh/mesh_memory.hpp"

using namespace arfluid::mesh;

namespace {

int g_allocations = 0, g_releases = 0;
void* fake_allocate(size_t bytes) {
  ++g_allocations;
  return ::operator new(bytes);
}
void fake_release(void* p) noexcept {
  ++g_releases;
  ::operator delete(p);
}
constexpr HostMemory kFake{&fake_allocate, &fake_release};

struct MeshMemory : ::testing::Test {
  void SetUp() override { g_allocations = g_releases = 0; }
};

}  // namespace

TEST_F(MeshMemory, OutsideAScopeArraysArePlain) {
  MeshArray<uint32_t> a{1, 2, 3};
  a.resize(1000);
  EXPECT_FALSE(allocated_from(a.data(), kFake));
  EXPECT_FALSE(allocated_from(nullptr, kFake));
  EXPECT_EQ(g_allocations, 0);
}

TEST_F(MeshMemory, FitFromTakesTheScopesMemoryAndGivesItBackWhereverFreed) {
  Mesh m;
  m.indices = {7, 8, 9};  // plain
  fit_from(m.indices, 100, kFake);
  EXPECT_EQ(g_allocations, 1);
  EXPECT_EQ(m.indices.size(), 100u);
  EXPECT_GE(m.indices.capacity(), 150u);
  EXPECT_TRUE(allocated_from(m.indices.data(), kFake));
  // Fits: kept, whatever the size asked.
  fit_from(m.indices, 120, kFake);
  fit_from(m.indices, 10, kFake);
  EXPECT_EQ(g_allocations, 1);
  EXPECT_EQ(m.indices.size(), 10u);
  // Grows: a new block, the old one released by the fake.
  fit_from(m.indices, 1000, kFake);
  EXPECT_EQ(g_allocations, 2);
  EXPECT_EQ(g_releases, 1);
  // Copies are plain; moves and swaps carry the block; the last owner frees it through the fake.
  for (uint32_t i = 0; i < 1000; ++i) m.indices[i] = i;
  const Mesh copy = m;
  EXPECT_FALSE(allocated_from(copy.indices.data(), kFake));
  EXPECT_EQ(copy.indices, m.indices);
  Mesh moved = std::move(m);
  EXPECT_TRUE(allocated_from(moved.indices.data(), kFake));
  EXPECT_EQ(moved.indices[999], 999u);
  std::thread([&] { moved = Mesh(); }).join();  // freed on another thread, after the scope
  EXPECT_EQ(g_releases, 2);
  EXPECT_EQ(g_allocations, 2);
}

TEST_F(MeshMemory, ScopesNestAndStayOnTheirThread) {
  MeshArray<float> inner, outer, other_thread, after;
  {
    const HostMemoryScope scope(kFake);
    {
      const HostMemoryScope again(kFake);
      inner.resize(10);
    }
    outer.resize(10);
    std::thread([&] { other_thread.resize(10); }).join();
  }
  after.resize(10);
  EXPECT_TRUE(allocated_from(inner.data(), kFake));
  EXPECT_TRUE(allocated_from(outer.data(), kFake));
  EXPECT_FALSE(allocated_from(other_thread.data(), kFake));
  EXPECT_FALSE(allocated_from(after.data(), kFake));
}

TEST_F(MeshMemory, FitFromZeroEmptiesAndKeepsTheBlock) {
  MeshArray<Eigen::Vector3f> a;
  fit_from(a, 0, kFake);
  EXPECT_TRUE(a.empty());
  EXPECT_EQ(g_allocations, 0);
  fit_from(a, 5, kFake);
  fit_from(a, 0, kFake);
  EXPECT_TRUE(a.empty());
  EXPECT_TRUE(allocated_from(a.data(), kFake));
  EXPECT_EQ(g_allocations, 1);
}

// Marching cubes on the GPU (see marching_cubes.hpp).
#include "cuda/mesh/marching_cubes.hpp"

#include <cub/block/block_reduce.cuh>
#include <cub/block/block_scan.cuh>
#include <cub/device/device_scan.cuh>

#include "cuda/cuda_check.hpp"
#include "cuda/mesh/float_key.cuh"
#include "mesh/marching_cubes_tables.hpp"

namespace arfluid::cuda::mesh {

namespace {

namespace mc = arfluid::mesh::mc;

constexpr int kBlock = 256;
constexpr int kA = kBrick + 3;  // apron: nodes -1 .. kBrick + 1 of a brick along each axis
constexpr int kApronNodes = kA * kA * kA;

__constant__ int8_t c_triangles[256][16];
__constant__ uint8_t c_triangle_count[256];
__constant__ int c_edge_owner[12][4];  // dx, dy, dz, axis

int blocks(long long n) { return static_cast<int>((n + kBlock - 1) / kBlock); }

__device__ inline int apron_index(int i, int j, int k) { return (i + 1) + kA * ((j + 1) + kA * (k + 1)); }
__device__ inline int apron_step(int axis) { return axis == 0 ? 1 : axis == 1 ? kA : kA * kA; }

// Brick coordinates (-1 .. dims-1) of a padded linear index.
__device__ inline void padded_coords(const BrickLattice& f, int q, int b[3]) {
  const int px = f.dims[0] + 1, py = f.dims[1] + 1;
  b[0] = q % px - 1;
  b[1] = (q / px) % py - 1;
  b[2] = q / (px * py) - 1;
}

__device__ inline long long padded_index(const BrickLattice& f, int x, int y, int z) {
  return (x + 1) + static_cast<long long>(f.dims[0] + 1) * ((y + 1) + static_cast<long long>(f.dims[1] + 1) * (z + 1));
}

__device__ inline int slot_of(const BrickLattice& f, int x, int y, int z) {
  if (x < 0 || y < 0 || z < 0 || x >= f.dims[0] || y >= f.dims[1] || z >= f.dims[2]) return -1;
  return f.slot_of_brick[x + f.dims[0] * (y + f.dims[1] * z)];
}

// mesh::gather_apron: nodes -1 .. kBrick + 1 around brick b into shared memory; unstored nodes read 0.
__device__ void load_apron(const BrickLattice& f, const int b[3], float* apron) {
  for (int a = threadIdx.x; a < kApronNodes; a += blockDim.x) {
    const int n0 = b[0] * kBrick + a % kA - 1;
    const int n1 = b[1] * kBrick + (a / kA) % kA - 1;
    const int n2 = b[2] * kBrick + a / (kA * kA) - 1;
    const int s = slot_of(f, n0 >> 3, n1 >> 3, n2 >> 3);  // arithmetic shifts: floor division by 8
    apron[a] = s >= 0 ? f.values[static_cast<size_t>(s) * kBrickNodes + (n0 & 7) + kBrick * ((n1 & 7) + kBrick * (n2 & 7))]
                      : 0.0f;
  }
  __syncthreads();
}

__global__ void surface_flags_kernel(BrickLattice f, float iso, int padded, int32_t* flags) {
  const int q = blockIdx.x * blockDim.x + threadIdx.x;
  if (q >= padded) return;
  int b[3];
  padded_coords(f, q, b);
  float lo = iso, hi = -1.0f;
  for (int dz = 0; dz <= 1; ++dz)
    for (int dy = 0; dy <= 1; ++dy)
      for (int dx = 0; dx <= 1; ++dx) {
        const int s = slot_of(f, b[0] + dx, b[1] + dy, b[2] + dz);
        lo = fminf(lo, s >= 0 ? f.range[2 * s] : 0.0f);
        hi = fmaxf(hi, s >= 0 ? f.range[2 * s + 1] : 0.0f);
      }
  flags[q] = lo < iso && hi >= iso;
}

__global__ void compact_kernel(const int32_t* flags, const int32_t* scan, int padded, int32_t* surface_of_padded,
                               int32_t* padded_brick, int32_t* count) {
  const int q = blockIdx.x * blockDim.x + threadIdx.x;
  if (q >= padded) return;
  const bool on = flags[q] != 0;
  surface_of_padded[q] = on ? scan[q] : -1;
  if (on) padded_brick[scan[q]] = q;
  if (q == padded - 1) *count = scan[q] + (on ? 1 : 0);
}

// Pass 1 of mesh::MarchingCubes::run: thread = node l of the brick, in the CPU's order.
__global__ void __launch_bounds__(kBrickNodes) number_edges_kernel(BrickLattice f, float iso, SurfaceBricks sb,
                                                                   int16_t* edge_vertex, uint8_t* cube_case,
                                                                   uint2* counts) {
  __shared__ float apron[kApronNodes];
  using Scan = cub::BlockScan<int, kBrickNodes>;
  __shared__ typename Scan::TempStorage scan_temp;
  const int s = blockIdx.x;
  int b[3];
  padded_coords(f, sb.padded_brick[s], b);
  load_apron(f, b, apron);

  const int l = threadIdx.x;
  const int i = l % kBrick, j = (l / kBrick) % kBrick, k = l / (kBrick * kBrick);
  const int a = apron_index(i, j, k);
  const bool out_a = apron[a] < iso;
  bool crossed[3];
  int count = 0;
  for (int axis = 0; axis < 3; ++axis) {
    crossed[axis] = out_a != (apron[a + apron_step(axis)] < iso);
    count += crossed[axis];
  }
  int first = 0, total = 0;
  Scan(scan_temp).ExclusiveSum(count, first, total);
  int16_t* ids = edge_vertex + static_cast<size_t>(s) * kEdgesPerBrick + 3 * l;
  for (int axis = 0; axis < 3; ++axis) ids[axis] = crossed[axis] ? static_cast<int16_t>(first++) : int16_t{-1};

  constexpr int x = 1, y = kA, z = kA * kA;
  auto outside = [&](int n) { return apron[n] < iso ? 1 : 0; };
  const int c = outside(a) | outside(a + x) << 1 | outside(a + x + y) << 2 | outside(a + y) << 3 | outside(a + z) << 4 |
                outside(a + x + z) << 5 | outside(a + x + y + z) << 6 | outside(a + y + z) << 7;
  cube_case[static_cast<size_t>(s) * kBrickNodes + l] = static_cast<uint8_t>(c);
  __syncthreads();  // scan_temp is used again
  int unused = 0, triangles = 0;
  Scan(scan_temp).ExclusiveSum(static_cast<int>(c_triangle_count[c]), unused, triangles);
  if (l == 0) counts[s] = make_uint2(static_cast<uint32_t>(total), static_cast<uint32_t>(triangles));
}

// The global vertex of edge (node, axis), node brick-local in [0, kBrick] per axis.
__device__ inline uint32_t vertex_of(const BrickLattice& f, const SurfaceBricks& sb, int s, const int b[3], int i, int j,
                                     int k, int axis, int32_t* fault) {
  int t = s;
  if (i >= kBrick || j >= kBrick || k >= kBrick) {
    const int sx = i >= kBrick, sy = j >= kBrick, sz = k >= kBrick;
    const int x = b[0] + sx, y = b[1] + sy, z = b[2] + sz;
    t = x < f.dims[0] && y < f.dims[1] && z < f.dims[2] ? sb.surface_of_padded[padded_index(f, x, y, z)] : -1;
    i -= kBrick * sx;
    j -= kBrick * sy;
    k -= kBrick * sz;
  }
  const int id = t >= 0 ? sb.edge_vertex[static_cast<size_t>(t) * kEdgesPerBrick + 3 * (i + kBrick * (j + kBrick * k)) + axis]
                        : -1;
  if (id < 0) {
    *fault = 1;
    return 0;
  }
  return sb.offset[t].x + static_cast<uint32_t>(id);
}

// A box of vertices in MeshTail's keys; zero is the empty box.
struct KeyBox {
  uint32_t lo_inverted[3], hi[3];
};

// Both counts of a brick added at once: one scan gives both offsets (integer sums, exact).
struct AddPairs {
  __host__ __device__ uint2 operator()(const uint2& a, const uint2& b) const { return make_uint2(a.x + b.x, a.y + b.y); }
};

struct LargerKeys {
  __device__ KeyBox operator()(const KeyBox& a, const KeyBox& b) const {
    KeyBox c;
    for (int k = 0; k < 3; ++k) c.lo_inverted[k] = max(a.lo_inverted[k], b.lo_inverted[k]), c.hi[k] = max(a.hi[k], b.hi[k]);
    return c;
  }
};

// Pass 2: vertices and triangles at the brick's offsets, the box of the brick's
// vertices into the tail (one block reduction, then 6 atomics a brick).
__global__ void __launch_bounds__(kBrickNodes) write_mesh_kernel(BrickLattice f, float iso, SurfaceBricks sb,
                                                                 float* positions, float* normals, uint32_t* indices,
                                                                 MeshTail* tail) {
  const int s = blockIdx.x;
  // A candidate the surface missed: the whole block leaves together.
  const uint2 first = sb.offset[s], next = sb.offset[s + 1];
  if (next.x == first.x && next.y == first.y) return;
  __shared__ float apron[kApronNodes];
  using Scan = cub::BlockScan<int, kBrickNodes>;
  __shared__ typename Scan::TempStorage scan_temp;
  int b[3];
  padded_coords(f, sb.padded_brick[s], b);
  load_apron(f, b, apron);

  const int l = threadIdx.x;
  const int i = l % kBrick, j = (l / kBrick) % kBrick, k = l / (kBrick * kBrick);
  const int a = apron_index(i, j, k);
  auto gradient = [&](int n, float g[3]) {
    for (int axis = 0; axis < 3; ++axis) g[axis] = 0.5f * (apron[n + apron_step(axis)] - apron[n - apron_step(axis)]);
  };
  const int16_t* ids = sb.edge_vertex + static_cast<size_t>(s) * kEdgesPerBrick + 3 * l;
  KeyBox mine{};
  for (int axis = 0; axis < 3; ++axis) {
    const int id = ids[axis];
    if (id < 0) continue;
    const int e = a + apron_step(axis);
    const float v0 = apron[a], v1 = apron[e];
    const float t = fminf(fmaxf((iso - v0) / (v1 - v0), 0.0f), 1.0f);
    float node[3] = {static_cast<float>(b[0] * kBrick + i), static_cast<float>(b[1] * kBrick + j),
                     static_cast<float>(b[2] * kBrick + k)};
    node[axis] += t;
    const size_t v = first.x + static_cast<uint32_t>(id);
    float ga[3], gb[3], g[3];
    gradient(a, ga);
    gradient(e, gb);
    for (int c = 0; c < 3; ++c) {
      const float x = f.origin[c] + f.cell * node[c];
      positions[3 * v + c] = x;
      mine.lo_inverted[c] = max(mine.lo_inverted[c], ~float_key(x));
      mine.hi[c] = max(mine.hi[c], float_key(x));
      g[c] = (1.0f - t) * ga[c] + t * gb[c];
    }
    const float norm = sqrtf(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
    for (int c = 0; c < 3; ++c) {
      // Flat field: the edge itself, from its inside end to its outside end.
      normals[3 * v + c] = norm > 1e-12f ? -g[c] / norm : (c == axis ? (v0 >= iso ? 1.0f : -1.0f) : 0.0f);
    }
  }

  using Reduce = cub::BlockReduce<KeyBox, kBrickNodes>;
  __shared__ typename Reduce::TempStorage reduce_temp;
  const KeyBox box = Reduce(reduce_temp).Reduce(mine, LargerKeys());
  if (l == 0 && box.hi[0] != 0) {  // a brick can have triangles and no vertex of its own
    for (int c = 0; c < 3; ++c) {
      atomicMax(&tail->lo_inverted[c], box.lo_inverted[c]);
      atomicMax(&tail->hi[c], box.hi[c]);
    }
  }

  const int c = sb.cube_case[static_cast<size_t>(s) * kBrickNodes + l];
  int before = 0;
  Scan(scan_temp).ExclusiveSum(static_cast<int>(c_triangle_count[c]), before);
  uint32_t* tri = indices + (static_cast<size_t>(first.y) + before) * 3;
  for (int e = 0; e < 16 && c_triangles[c][e] >= 0; ++e) {
    const int* o = c_edge_owner[c_triangles[c][e]];
    *tri++ = vertex_of(f, sb, s, b, i + o[0], j + o[1], k + o[2], o[3], &tail->fault);
  }
}

}  // namespace

void upload_marching_cubes_tables() {
  int owner[12][4];
  for (int e = 0; e < 12; ++e) {
    owner[e][0] = mc::kEdgeOwner[e].dx;
    owner[e][1] = mc::kEdgeOwner[e].dy;
    owner[e][2] = mc::kEdgeOwner[e].dz;
    owner[e][3] = mc::kEdgeOwner[e].axis;
  }
  ARFLUID_CUDA_CHECK(cudaMemcpyToSymbol(c_triangles, mc::kTriangleTable, sizeof(c_triangles)));
  ARFLUID_CUDA_CHECK(cudaMemcpyToSymbol(c_triangle_count, mc::kTriangleCount.data(), sizeof(c_triangle_count)));
  ARFLUID_CUDA_CHECK(cudaMemcpyToSymbol(c_edge_owner, owner, sizeof(owner)));
}

long long padded_bricks(const BrickLattice& f) {
  return static_cast<long long>(f.dims[0] + 1) * (f.dims[1] + 1) * (f.dims[2] + 1);
}

void find_surface_bricks(const BrickLattice& lattice, float iso, int32_t* flags, int32_t* scan, void* temp,
                         size_t temp_bytes, int32_t* surface_of_padded, int32_t* padded_brick, int32_t* count,
                         cudaStream_t stream) {
  const int padded = static_cast<int>(padded_bricks(lattice));
  surface_flags_kernel<<<blocks(padded), kBlock, 0, stream>>>(lattice, iso, padded, flags);
  ARFLUID_CUDA_CHECK(cudaGetLastError());
  size_t bytes = temp_bytes;
  ARFLUID_CUDA_CHECK(cub::DeviceScan::ExclusiveSum(temp, bytes, flags, scan, padded, stream));
  compact_kernel<<<blocks(padded), kBlock, 0, stream>>>(flags, scan, padded, surface_of_padded, padded_brick, count);
  ARFLUID_CUDA_CHECK(cudaGetLastError());
}

size_t offset_scan_temp_bytes(int n) {
  size_t bytes = 0;
  ARFLUID_CUDA_CHECK(cub::DeviceScan::ExclusiveScan(nullptr, bytes, static_cast<const uint2*>(nullptr),
                                                    static_cast<uint2*>(nullptr), AddPairs(), make_uint2(0, 0), n));
  return bytes;
}

void number_edges(const BrickLattice& lattice, float iso, const SurfaceBricks& surface, int16_t* edge_vertex,
                  uint8_t* cube_case, uint2* counts, uint2* offset, void* temp, size_t temp_bytes, cudaStream_t stream) {
  const int n = surface.count;
  ARFLUID_CUDA_CHECK(cudaMemsetAsync(counts + n, 0, sizeof(uint2), stream));  // the scan's last input: totals at [n]
  if (n > 0) {
    number_edges_kernel<<<n, kBrickNodes, 0, stream>>>(lattice, iso, surface, edge_vertex, cube_case, counts);
    ARFLUID_CUDA_CHECK(cudaGetLastError());
  }
  size_t bytes = temp_bytes;
  ARFLUID_CUDA_CHECK(
      cub::DeviceScan::ExclusiveScan(temp, bytes, counts, offset, AddPairs(), make_uint2(0, 0), n + 1, stream));
}

void write_mesh(const BrickLattice& lattice, float iso, const SurfaceBricks& surface, float* positions, float* normals,
                uint32_t* indices, MeshTail* tail, cudaStream_t stream) {
  ARFLUID_CUDA_CHECK(cudaMemsetAsync(tail, 0, sizeof(MeshTail), stream));
  if (surface.count == 0) return;
  write_mesh_kernel<<<surface.count, kBrickNodes, 0, stream>>>(lattice, iso, surface, positions, normals, indices, tail);
  ARFLUID_CUDA_CHECK(cudaGetLastError());
}

void tail_bounds(const MeshTail& tail, float lo[3], float hi[3]) {
  for (int c = 0; c < 3; ++c) {
    lo[c] = key_float(~tail.lo_inverted[c]);
    hi[c] = key_float(tail.hi[c]);
  }
}

}  // namespace arfluid::cuda::mesh

// The CUDA backend: device memory, uploads and the pass launches (see cuda_backend.hpp).
#include "cuda/sim/cuda_backend.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>

#include <vector_functions.h>

#include "cuda/cuda_check.hpp"
#include "cuda/sim/clavet2005.hpp"
#include "cuda/sim/contacts.hpp"
#include "sim/surface_tension.hpp"

namespace arfluid::cuda::sim {

namespace {

namespace host = arfluid::sim;

// A grid never holds more cells than this (as on the CPU, NeighbourGrid::kMaxCells);
// past it the cells are enlarged, and the searches still visit every cell in reach.
constexpr int64_t kMaxCells = int64_t{1} << 24;

float4 record(const Eigen::Vector3f& x) { return make_float4(x.x(), x.y(), x.z(), 0.0f); }

std::vector<float4> samples(const std::vector<host::WallSample>& table) {
  std::vector<float4> out;
  for (const host::WallSample& s : table) out.push_back(make_float4(s.density, s.near_density, s.push, s.near_push));
  return out;
}

// A float the device kept as its bit pattern (DeviceTotals' maxima).
float float_of_bits(uint32_t bits) {
  static_assert(sizeof(float) == sizeof(uint32_t));
  float f = 0;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

std::string device_line() {
  int device = 0, driver = 0, runtime = 0;
  ARFLUID_CUDA_CHECK(cudaGetDevice(&device));
  cudaDeviceProp prop{};
  ARFLUID_CUDA_CHECK(cudaGetDeviceProperties(&prop, device));
  ARFLUID_CUDA_CHECK(cudaDriverGetVersion(&driver));
  ARFLUID_CUDA_CHECK(cudaRuntimeGetVersion(&runtime));
  auto version = [](int v) { return std::to_string(v / 1000) + "." + std::to_string(v % 1000 / 10); };
  return std::string("cuda: ") + prop.name + " (sm_" + std::to_string(prop.major) + std::to_string(prop.minor) + ", " +
         std::to_string(prop.multiProcessorCount) + " SMs, " + std::to_string(prop.totalGlobalMem >> 30) +
         " GiB), driver " + version(driver) + ", runtime " + version(runtime);
}

}  // namespace

DeviceSolid device_solid(const host::Solid& s) {
  DeviceSolid d;
  d.type = static_cast<int>(s.type);
  d.radius = s.radius;
  d.half_length = s.half_length;
  d.bounding_radius = s.bounding_radius();
  for (int a = 0; a < 3; ++a) {
    d.half_extents[a] = s.half_extents[a];
    d.t[a] = s.t_world_solid[a];
    d.linear_velocity[a] = s.linear_velocity[a];
    d.angular_velocity[a] = s.angular_velocity[a];
    for (int b = 0; b < 3; ++b) d.R[3 * a + b] = s.R_world_solid(a, b);
  }
  d.adhesion = s.adhesion;
  return d;
}

std::string unsupported_reason(const host::SceneDesc& scene) {
  if (scene.fluid.springs) return "viscoelastic springs (fluid.springs) are not in the CUDA backend";
  if (scene.solids.size() > static_cast<size_t>(kMaxSolids)) {
    return "the CUDA backend takes at most " + std::to_string(kMaxSolids) + " solids, the scene has " +
           std::to_string(scene.solids.size());
  }
  return "";
}

CudaBackend::Allocations::~Allocations() {
  // Teardown: nothing to report to, and the process may be ending with the context.
  for (void* p : device) cudaFree(p);
  for (void* p : pinned) cudaFreeHost(p);
}

template <class T>
T* CudaBackend::Allocations::device_array(size_t count) {
  void* p = nullptr;
  ARFLUID_CUDA_CHECK(cudaMalloc(&p, std::max<size_t>(count, 1) * sizeof(T)));
  device.push_back(p);
  return static_cast<T*>(p);
}

template <class T>
T* CudaBackend::Allocations::pinned_array(size_t count) {
  void* p = nullptr;
  ARFLUID_CUDA_CHECK(cudaMallocHost(&p, std::max<size_t>(count, 1) * sizeof(T)));
  pinned.push_back(p);
  return static_cast<T*>(p);
}

CudaBackend::CudaBackend(const host::SolverSetup& setup, const CudaOptions& options) {
  const host::SimParameters& sp = setup.params;
  if (sp.springs) throw std::invalid_argument("viscoelastic springs (fluid.springs) are not in the CUDA backend");
  if (setup.solids.size() > static_cast<size_t>(kMaxSolids)) {
    throw std::invalid_argument("the CUDA backend takes at most " + std::to_string(kMaxSolids) + " solids");
  }
  ARFLUID_CUDA_CHECK(cudaSetDevice(0));
  description_ = device_line();
  ARFLUID_CUDA_CHECK(cudaStreamCreateWithFlags(&stream_, cudaStreamNonBlocking));

  params_.h = sp.h;
  params_.inv_h = 1.0f / sp.h;
  params_.inv_h2 = params_.inv_h * params_.inv_h;
  params_.pressure_density = sp.pressure_density;
  params_.stiffness = sp.stiffness;
  params_.near_stiffness = sp.near_stiffness;
  params_.viscosity_linear = sp.viscosity_linear;
  params_.viscosity_quadratic = sp.viscosity_quadratic;
  params_.friction = sp.friction;
  params_.restitution = sp.restitution;
  params_.max_speed = sp.max_speed;
  params_.spacing = sp.spacing;
  for (int a = 0; a < 3; ++a) params_.gravity[a] = sp.gravity[a];
  params_.csf_force = sp.csf_force;
  params_.adhesion_acceleration = sp.adhesion_acceleration;
  params_.container_adhesion = sp.container_adhesion;
  params_.min_curvature_support = host::csf::kMinCurvatureSupport * sp.spacing * sp.spacing;
  params_.max_curvature = 1.0f / sp.h;
  params_.close_lists = 1;
  params_.list_margin = options.list_margin * sp.h;
  params_.wide_particles = options.wide_particles;
  params_.programmatic_launch = options.programmatic_launch && programmatic_launch_available() ? 1 : 0;
  fused_contacts_ = options.fused_contacts;

  // Cells of h / cells_per_h over the container and a margin of h around it.
  const bool wide = wide_scene(static_cast<int>(setup.state.size()), params_);
  const int cells_per_h = options.cells_per_h > 0 ? options.cells_per_h : (wide ? 1 : 2);
  const int x_splits = options.x_splits > 0 ? options.x_splits : (wide ? 2 : 1);
  float cell = sp.h / static_cast<float>(cells_per_h);
  const Eigen::Vector3f lo = setup.container.min - Eigen::Vector3f::Constant(sp.h);
  const Eigen::Vector3f extent = setup.container.max - setup.container.min + Eigen::Vector3f::Constant(2 * sp.h);
  for (;;) {
    for (int a = 0; a < 3; ++a) {
      const float side = a == 0 ? cell / static_cast<float>(x_splits) : cell;
      grid_.dims[a] = std::max(1, static_cast<int>(std::ceil(extent[a] / side)));
    }
    if (int64_t{grid_.dims[0]} * grid_.dims[1] * grid_.dims[2] <= kMaxCells) break;
    cell *= 1.25f;
  }
  for (int a = 0; a < 3; ++a) grid_.origin[a] = lo[a];
  grid_.inv_cell_size = 1.0f / cell;
  grid_.inv_cell_x = static_cast<float>(x_splits) / cell;
  GridBuffers& g = grid_buffers_;
  g.cells = grid_.dims[0] * grid_.dims[1] * grid_.dims[2];
  g.key_bits = 1;
  while ((int64_t{1} << g.key_bits) < g.cells) ++g.key_bits;

  const int n = static_cast<int>(setup.state.size());
  particles_.n = n;
  for (float4** a : {&particles_.x, &particles_.v, &particles_.x_pred, &particles_.x_relaxed, &g.x_alt, &g.x_pred_alt,
                     &g.v_alt}) {
    *a = memory_.device_array<float4>(n);
  }
  particles_.density = memory_.device_array<float>(n);
  particles_.pressures = memory_.device_array<float2>(n);
  particles_.close = memory_.device_array<uint32_t>(static_cast<size_t>(n) * kCloseSlots);
  particles_.close_count = memory_.device_array<uint32_t>(n);
  particles_.x_list = memory_.device_array<float4>(n);
  particles_.normal = memory_.device_array<float4>(n);
  particles_.surface_gradient = memory_.device_array<float>(n);
  for (uint32_t** a : {&particles_.id, &g.id_alt, &g.keys, &g.keys_sorted, &g.order, &g.order_sorted}) {
    *a = memory_.device_array<uint32_t>(n);
  }
  g.cell_start = memory_.device_array<uint32_t>(static_cast<size_t>(g.cells) + 1);
  // The first sort's search starts from these (any value gives the same starts).
  ARFLUID_CUDA_CHECK(cudaMemsetAsync(g.cell_start, 0, (static_cast<size_t>(g.cells) + 1) * sizeof(uint32_t), stream_));
  g.sort_temp_bytes = sort_temp_bytes(n, g.key_bits);
  g.sort_temp = memory_.device_array<unsigned char>(g.sort_temp_bytes);
  grid_.cell_start = g.cell_start;
  grid_.marks = memory_.device_array<uint32_t>(static_cast<size_t>(g.cells));
  ARFLUID_CUDA_CHECK(cudaMemsetAsync(grid_.marks, 0, static_cast<size_t>(g.cells) * sizeof(uint32_t), stream_));
  totals_ = memory_.device_array<DeviceTotals>(1);
  totals_host_ = memory_.pinned_array<DeviceTotals>(1);
  x_host_ = memory_.pinned_array<float4>(n);
  v_host_ = memory_.pinned_array<float4>(n);
  id_host_ = memory_.pinned_array<uint32_t>(n);
  density_host_ = memory_.pinned_array<float>(n);

  const std::vector<float4> table = samples(setup.wall_weight.table());
  const std::vector<float4> edge = samples(setup.wall_weight.edge_table());
  float4* table_d = memory_.device_array<float4>(table.size());
  float4* edge_d = memory_.device_array<float4>(edge.size());
  ARFLUID_CUDA_CHECK(cudaMemcpy(table_d, table.data(), table.size() * sizeof(float4), cudaMemcpyHostToDevice));
  ARFLUID_CUDA_CHECK(cudaMemcpy(edge_d, edge.data(), edge.size() * sizeof(float4), cudaMemcpyHostToDevice));
  boundaries_.wall_table = table_d;
  boundaries_.wall_samples = static_cast<int>(table.size());
  boundaries_.edge_table = edge_d;
  boundaries_.edge_samples = host::WallWeight::kEdgeSamples;
  for (int a = 0; a < 3; ++a) {
    boundaries_.lo[a] = setup.container.min[a];
    boundaries_.hi[a] = setup.container.max[a];
  }

  for (int i = 0; i < n; ++i) {
    x_host_[i] = record(setup.state.x[i]);
    v_host_[i] = record(setup.state.v[i]);
    id_host_[i] = setup.state.id[i];
  }
  ARFLUID_CUDA_CHECK(cudaMemcpyAsync(particles_.x, x_host_, n * sizeof(float4), cudaMemcpyHostToDevice, stream_));
  ARFLUID_CUDA_CHECK(cudaMemcpyAsync(particles_.v, v_host_, n * sizeof(float4), cudaMemcpyHostToDevice, stream_));
  ARFLUID_CUDA_CHECK(cudaMemcpyAsync(particles_.id, id_host_, n * sizeof(uint32_t), cudaMemcpyHostToDevice, stream_));

  // The densities of the initial lattice, so densities() means something
  // before the first step, and the first lists, made at x.
  reset_totals_field(0, sizeof(DeviceTotals), 0);
  begin_substep(setup.solids);
  begin_step();
  ARFLUID_CUDA_CHECK(cudaMemcpyAsync(particles_.x_pred, particles_.x, n * sizeof(float4), cudaMemcpyDeviceToDevice, stream_));
  sort_by_cell();
  densities();
  wait();
  grid_builds_ = 0;
  constructed_ = true;
}

CudaBackend::~CudaBackend() {
  if (stream_) {
    cudaStreamSynchronize(stream_);
    cudaStreamDestroy(stream_);
  }
}

void CudaBackend::reset_totals_field(size_t offset, size_t bytes, int value) {
  ARFLUID_CUDA_CHECK(cudaMemsetAsync(reinterpret_cast<unsigned char*>(totals_) + offset, value, bytes, stream_));
}

void CudaBackend::begin_step() {
  // The step's counts; the drifts and the margin carry the lists from step to step.
  reset_totals_field(0, offsetof(DeviceTotals, first_bad_id), 0);
  reset_totals_field(offsetof(DeviceTotals, first_bad_id), sizeof(uint32_t), 0xff);
}

void CudaBackend::begin_substep(std::span<const host::Solid> solids) {
  boundaries_.solid_count = static_cast<int>(solids.size());
  for (size_t i = 0; i < solids.size(); ++i) boundaries_.solids[i] = device_solid(solids[i]);
}

void CudaBackend::run(const std::function<void()>& passes) { passes(); }

void CudaBackend::viscosity_and_predict(float dt) {
  predict(dt);
  sort_by_cell();
}

void CudaBackend::predict(float dt) {
  sim::viscosity_and_predict(particles_, grid_, params_, dt, totals_, {grid_buffers_.keys, grid_buffers_.order},
                             stream_);
}

void CudaBackend::sort_by_cell() {
  // Every sort but the constructor's comes between a prediction and a velocities pass.
  sort_particles_by_cell(particles_, grid_, grid_buffers_, constructed_, stream_);
  start_lists(totals_, params_, stream_);
  relaxed_ = false;
  ++grid_builds_;
}

void CudaBackend::springs(float) {
  throw std::logic_error("CudaBackend::springs: the CUDA backend does not run scenes with springs");
}

void CudaBackend::densities() {
  // A further relaxation pass of the substep starts where the last one left
  // the particles; the first makes the substep's close lists.
  if (relaxed_) {
    std::swap(particles_.x_pred, particles_.x_relaxed);
    fold_relaxed_drift(totals_, params_, stream_);
  }
  sim::densities(particles_, grid_, params_, boundaries_, totals_, !relaxed_, stream_);
}

void CudaBackend::relaxation_displacements(float dt) {
  sim::relaxation_displacements(particles_, grid_, params_, boundaries_, dt, totals_, stream_);
  relaxed_ = true;
}

void CudaBackend::velocities_and_contacts(float dt) {
  sim::velocities_and_contacts(particles_, grid_, params_, boundaries_, dt, totals_, stream_);
  end_sorted_stretch(particles_, grid_buffers_);
}

void CudaBackend::relaxation_and_contacts(float relaxation_dt, float dt) {
  if (!fused_contacts_) {
    SolverBackend::relaxation_and_contacts(relaxation_dt, dt);  // the two calls
    return;
  }
  sim::relaxation_and_contacts(particles_, grid_, params_, boundaries_, relaxation_dt, dt, totals_, stream_);
  end_sorted_stretch(particles_, grid_buffers_);
  relaxed_ = true;  // as after the two calls; only a sort makes the next densities() make lists
}

const DeviceTotals& CudaBackend::read_totals() {
  ARFLUID_CUDA_CHECK(cudaMemcpyAsync(totals_host_, totals_, sizeof(DeviceTotals), cudaMemcpyDeviceToHost, stream_));
  wait();
  return *totals_host_;
}

host::StepTotals CudaBackend::end_step() {
  const DeviceTotals& d = read_totals();
  host::StepTotals t;
  t.speed2 = float_of_bits(d.speed2_bits);
  t.contacts = d.contacts;
  t.penetrations = d.penetrations;
  t.first_bad_id = d.first_bad_id;
  return t;
}

CudaBackend::ListState CudaBackend::list_state() {
  const DeviceTotals& d = read_totals();
  return {d.list_margin / params_.h, std::sqrt(float_of_bits(d.drift2_bits)) / params_.h, d.grid_passes,
          d.grid_particles};
}

void CudaBackend::download(host::FluidState& s) {
  const int n = particles_.n;
  ARFLUID_CUDA_CHECK(cudaMemcpyAsync(x_host_, particles_.x, n * sizeof(float4), cudaMemcpyDeviceToHost, stream_));
  ARFLUID_CUDA_CHECK(cudaMemcpyAsync(v_host_, particles_.v, n * sizeof(float4), cudaMemcpyDeviceToHost, stream_));
  ARFLUID_CUDA_CHECK(cudaMemcpyAsync(id_host_, particles_.id, n * sizeof(uint32_t), cudaMemcpyDeviceToHost, stream_));
  ARFLUID_CUDA_CHECK(cudaMemcpyAsync(density_host_, particles_.density, n * sizeof(float), cudaMemcpyDeviceToHost, stream_));
  wait();
  for (int i = 0; i < n; ++i) {
    s.x[i] = Eigen::Vector3f(x_host_[i].x, x_host_[i].y, x_host_[i].z);
    s.v[i] = Eigen::Vector3f(v_host_[i].x, v_host_[i].y, v_host_[i].z);
    s.id[i] = id_host_[i];
    s.index_of_id[id_host_[i]] = static_cast<uint32_t>(i);
    s.density[i] = density_host_[i];
  }
}

void CudaBackend::upload_velocities(const host::FluidState& s) {
  const int n = particles_.n;
  wait();  // the staging buffer may still be read by an earlier copy
  for (int i = 0; i < n; ++i) v_host_[i] = record(s.v[i]);
  ARFLUID_CUDA_CHECK(cudaMemcpyAsync(particles_.v, v_host_, n * sizeof(float4), cudaMemcpyHostToDevice, stream_));
  wait();
}

void CudaBackend::wait() { ARFLUID_CUDA_CHECK(cudaStreamSynchronize(stream_)); }

void CudaBackend::set_pair_pass_observer(host::PairPassObserver) {
  throw std::logic_error("the CUDA backend keeps no neighbour lists on the host to observe");
}

std::unique_ptr<host::SolverBackend> make_cuda_backend(const host::SolverSetup& setup) {
  return std::make_unique<CudaBackend>(setup);
}

}  // namespace arfluid::cuda::sim

// Google Benchmark of the mesh stage on the liquids of `arfluid bench mesh`
// (see profiling/mesh.md): ms per SurfaceMesher::build at default resolution.
#include <benchmark/benchmark.h>

#include "mesh/bench_scenes.hpp"
#include "mesh/surface_mesher.hpp"

using namespace arfluid::mesh;

static void BM_Mesh(benchmark::State& state) {
  const BenchScene scene = make_bench_scene(static_cast<BenchSceneKind>(state.range(0)));
  SurfaceParams p;
  p.particle_spacing = scene.spacing;
  SurfaceMesher mesher(p);
  Mesh m;
  for (auto _ : state) {
    mesher.build(scene.positions, m);
    benchmark::DoNotOptimize(m.indices.data());
  }
  state.SetLabel(scene.name);
  state.counters["particles"] = static_cast<double>(scene.positions.size());
  state.counters["triangles"] = static_cast<double>(m.triangle_count());
  state.counters["field_bricks"] = mesher.last_stats().field_bricks;
  state.counters["surface_bricks"] = mesher.last_stats().surface_bricks;
}
BENCHMARK(BM_Mesh)->DenseRange(0, kBenchSceneCount - 1)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();

#!/usr/bin/env bash
# One command from a fresh Debian 12: install what is missing, build, and run
# every test: the full build's suite, then the sanitizer builds
# (ThreadSanitizer on the pipeline runtime and a short stress run of the live
# pipeline, AddressSanitizer + UBSan on the runtime, simulation and meshing
# core and the same stress run), then the core-only build that GPU machines
# use. CI runs exactly this (.ci/run).
#
#   bash scripts/test.sh
#   ARFLUID_SKIP_SANITIZERS=1 bash scripts/test.sh   # quicker local loop
set -euo pipefail
cd "$(dirname "$0")/.."
JOBS=${ARFLUID_JOBS:-$(nproc)}
start=$(date +%s)
# Tests share 2 cores with each other: OpenMP threads must sleep, not spin, when idle.
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-passive}

bash scripts/setup.sh

status=0
echo "== tests: full build"
(cd build && ctest --output-on-failure -j "$JOBS" --timeout 600) || status=1

if [[ -z ${ARFLUID_SKIP_SANITIZERS:-} ]]; then
  # Sanitizer builds at -O1 with line tables only (-g1): the sanitizers' own
  # advice for speed, stack traces keep file and line, and the compile takes
  # about 60 % of -O2 -g's time (measured on the live pipeline's largest file).
  # Unity builds (each library's files compiled as a few translation units):
  # the ThreadSanitizer stage's build took 212 s instead of 403 s on 2 cores.
  san_flags=(-DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" -DARFLUID_BENCHMARKS=OFF
             -DCMAKE_UNITY_BUILD=ON)
  echo "== tests: ThreadSanitizer (runtime, a short stress run of the live pipeline, the headless output's writer)"
  cmake -S . -B build-tsan "${san_flags[@]}" -DARFLUID_SANITIZE=thread \
    "-DARFLUID_COMPONENTS=runtime;sim;mesh;capture;tracking;render;live" >/dev/null
  runtime_tests=(runtime_bounded_fifo_test runtime_mailbox_test runtime_stage_chain_test runtime_fixed_rate_loop_test
                 runtime_basics_test runtime_trace_test)
  tsan_tests=("${runtime_tests[@]}" live_stress_test live_headless_output_test)
  cmake --build build-tsan -j "$JOBS" --target "${tsan_tests[@]}"
  (cd build-tsan && TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1" \
    ctest --output-on-failure -j "$JOBS" -L sanitize -R "^($(IFS='|'; echo "${tsan_tests[*]}"))\$" --timeout 900) || status=1

  echo "== tests: AddressSanitizer + UBSan (runtime, sim, mesh, the pose filter, and the short stress run)"
  cmake -S . -B build-asan "${san_flags[@]}" -DARFLUID_SANITIZE=address \
    "-DARFLUID_COMPONENTS=runtime;sim;mesh;capture;tracking;render;live" >/dev/null
  asan_tests=("${runtime_tests[@]}" sim_neighbour_grid_test sim_core_test sim_scene_file_test
              mesh_marching_cubes_test mesh_surface_test mesh_io_test tracking_filter_test live_stress_test)
  cmake --build build-asan -j "$JOBS" --target "${asan_tests[@]}"
  # A 16 MB quarantine (ASan's default is 256 MB): freed memory sits there
  # unreused, so with the default the stress run's resident memory climbs for
  # hundreds of MB and its 5 % growth check fails on the quarantine, not a leak
  # (36 MB, 5.6 %, on this session's machine, with and without its changes).
  (cd build-asan && ASAN_OPTIONS="detect_leaks=1:quarantine_size_mb=16" UBSAN_OPTIONS="print_stacktrace=1" \
    ctest --output-on-failure -j "$JOBS" -L sanitize -R "^($(IFS='|'; echo "${asan_tests[*]}"))\$" --timeout 900) || status=1
fi

# The core-only build of GPU machines (no OpenCV or Vulkan; Eigen, moodycamel,
# CLI11 and GoogleTest from .deps/, packed here from the Debian packages): it
# must keep building, read scene files with its own YAML reader and run a scene.
echo "== tests: core-only build (what GPU machines build: sim, mesh, the arfluid commands without OpenCV or Vulkan)"
bash scripts/pack-core-deps.sh >/dev/null
cmake -S . -B build-core -DCMAKE_BUILD_TYPE=RelWithDebInfo -DARFLUID_CORE_ONLY=ON -DARFLUID_DEPS_DIR="$PWD/.deps" \
  -DARFLUID_CUDA=OFF -DARFLUID_BENCHMARKS=OFF -DCMAKE_UNITY_BUILD=ON >/dev/null
if cmake --build build-core -j "$JOBS" --target arfluid sim_scene_file_test; then
  (cd build-core && ctest --output-on-failure -R '^sim_scene_file_test$' --timeout 300) || status=1
  build-core/src/app/arfluid sim --scene calib/scenes/tank_ball.yaml --steps 12 --dump-every 12 --out build-core/sim-check \
    --overwrite --mesh || status=1
else
  status=1
fi

echo "== tests finished in $(($(date +%s) - start)) s, status $status"
exit $status

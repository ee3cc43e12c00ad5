#!/usr/bin/env bash
# One command from a fresh Debian 12: install what is missing, build, and run
# every test: the full build's suite, then the sanitizer builds
# (ThreadSanitizer on the pipeline runtime, AddressSanitizer + UBSan on the
# runtime, simulation and meshing core). CI runs exactly this (.ci/run).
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
  echo "== tests: ThreadSanitizer (runtime, and a short stress run of the live pipeline)"
  cmake -S . -B build-tsan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DARFLUID_SANITIZE=thread \
    "-DARFLUID_COMPONENTS=runtime;sim;mesh;capture;tracking;render;live" -DARFLUID_BENCHMARKS=OFF >/dev/null
  tsan_tests=(runtime_bounded_fifo_test runtime_mailbox_test runtime_stage_chain_test runtime_fixed_rate_loop_test
              runtime_basics_test runtime_trace_test live_stress_test)
  cmake --build build-tsan -j "$JOBS" --target "${tsan_tests[@]}"
  (cd build-tsan && TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1" \
    ctest --output-on-failure -j "$JOBS" -L sanitize -R "^($(IFS='|'; echo "${tsan_tests[*]}"))\$" --timeout 900) || status=1

  echo "== tests: AddressSanitizer + UBSan (runtime, sim, mesh)"
  cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DARFLUID_SANITIZE=address \
    "-DARFLUID_COMPONENTS=runtime;sim;mesh" -DARFLUID_BENCHMARKS=OFF >/dev/null
  cmake --build build-asan -j "$JOBS"
  (cd build-asan && ASAN_OPTIONS="detect_leaks=1" UBSAN_OPTIONS="print_stacktrace=1" \
    ctest --output-on-failure -j "$JOBS" -L sanitize --timeout 900) || status=1
fi

echo "== tests finished in $(($(date +%s) - start)) s, status $status"
exit $status

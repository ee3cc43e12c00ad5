#!/usr/bin/env bash
# Copies the header-only and source dependencies of the core-only build
# (-DARFLUID_CORE_ONLY=ON) from this machine's Debian packages into .deps/, an
# ignored folder that travels to GPU machines lacking Debian's -dev packages:
#   .deps/eigen (Eigen headers), .deps/concurrentqueue (moodycamel headers)
#   .deps/googletest (GoogleTest sources) and .deps/cli11 (CLI11 headers, for
#   the core-only `arfluid` commands). The reference data the tests
#   compare with live in the repository (tests/data/) and travel with it.
set -euo pipefail
cd "$(dirname "$0")/.."
rm -rf .deps && mkdir -p .deps
cp -r /usr/include/eigen3 .deps/eigen
rm -rf .deps/eigen/unsupported
cp -r /usr/include/concurrentqueue .deps/concurrentqueue
cp -r /usr/src/googletest .deps/googletest
mkdir -p .deps/cli11 && cp -r /usr/include/CLI .deps/cli11/CLI
du -sh .deps

#!/usr/bin/env bash
# Copies the header-only and source dependencies of the core-only build
# (-DARFLUID_CORE_ONLY=ON) from this machine's Debian packages into .deps/, an
# ignored folder that travels to GPU machines lacking Debian's -dev packages:
#   .deps/eigen (Eigen headers), .deps/concurrentqueue (moodycamel headers),
#   .deps/googletest (GoogleTest sources), and .deps/shared/data (the
#   reference measurements of ../shared/data that tests compare with; shared/
#   lies beside the checkout and does not travel by itself).
set -euo pipefail
cd "$(dirname "$0")/.."
rm -rf .deps && mkdir -p .deps
cp -r /usr/include/eigen3 .deps/eigen
rm -rf .deps/eigen/unsupported
cp -r /usr/include/concurrentqueue .deps/concurrentqueue
cp -r /usr/src/googletest .deps/googletest
mkdir -p .deps/shared && cp -r ../shared/data .deps/shared/data
du -sh .deps

#!/usr/bin/env bash
# One command from a fresh Debian 12: install what is missing, build, and run
# the demo on the built-in synthetic camera. Extra arguments go to `arfluid`.
#
#   bash scripts/demo.sh
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
exec ./build/src/app/arfluid "$@"

#!/bin/sh
# Builds the experiment programs against the worktree's build/src/sim/libarfluid_sim.a
cd "$(dirname "$0")"; B=../../build && for f in "$@"; do c++ -O2 -g -DNDEBUG -std=c++20 -fopenmp -I../../src -isystem /usr/include/eigen3 $f.cpp -o $f $B/src/sim/libarfluid_sim.a $B/src/runtime/libarfluid_runtime.a || exit 1; done

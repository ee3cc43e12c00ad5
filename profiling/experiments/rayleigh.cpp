// Experiment of issue 16 (not in the build; profiling/sim.md, session 14): the oscillating-drop check
// of tests/surface_tension_checks.hpp at any radius and spacing, so the library's EXPERIMENT hooks
// can be measured at (R, s) pairs the tests do not run. usage: R=0.01 S=0.001 ./rayleigh
// Build (needs GoogleTest): cd profiling/experiments && c++ -O2 -DNDEBUG -std=c++20 -fopenmp -I../../src
//   -isystem /usr/include/eigen3 rayleigh.cpp -o rayleigh ../../build/src/sim/libarfluid_sim.a
//   ../../build/src/runtime/libarfluid_runtime.a -lgtest -lgtest_main -lpthread
#include <gtest/gtest.h>

#include <cstdlib>

#include "sim/tests/surface_tension_checks.hpp"

using namespace arfluid::sim::surface_tension_checks;

TEST(Experiment, RayleighPeriod) { expect_rayleigh_period(std::atof(std::getenv("R")), std::atof(std::getenv("S"))); }

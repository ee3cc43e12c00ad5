// Surface tension of a given σ (issue 16) on the CPU: surface_tension_checks.hpp.
#include <gtest/gtest.h>

#include "sim/tests/surface_tension_checks.hpp"

using namespace arfluid::sim::surface_tension_checks;

// Two radii and two spacings (R/s = 6.7 to 10; a drop of water, σ = 0.072 N/m).
TEST(SimSurfaceTension, OscillatingDropR1cmAt1mm) { expect_rayleigh_period(0.01f, 0.001f); }
TEST(SimSurfaceTension, OscillatingDropR1cmAt1Point5mm) { expect_rayleigh_period(0.01f, 0.0015f); }
TEST(SimSurfaceTension, OscillatingDropR1Point5cmAt1Point5mm) { expect_rayleigh_period(0.015f, 0.0015f); }

TEST(SimSurfaceTension, CubeRelaxesToASphereLosingNoParticle) { cube_relaxes_to_a_sphere_losing_no_particle(); }

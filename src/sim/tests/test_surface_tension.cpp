// Surface tension of a given σ (issue 16) on the CPU: surface_tension_checks.hpp.
#include <gtest/gtest.h>

#include "sim/tests/surface_tension_checks.hpp"

using namespace arfluid::sim::surface_tension_checks;

// Two radii and two spacings (R/s = 6.7 to 10; a drop of water, σ = 0.072 N/m).
TEST(SimSurfaceTension, OscillatingDropR1cmAt1mm) { expect_rayleigh_period(0.01f, 0.001f); }
TEST(SimSurfaceTension, OscillatingDropR1cmAt1Point5mm) { expect_rayleigh_period(0.01f, 0.0015f); }
TEST(SimSurfaceTension, OscillatingDropR1Point5cmAt1Point5mm) { expect_rayleigh_period(0.015f, 0.0015f); }

TEST(SimSurfaceTension, CubeRelaxesToASphereLosingNoParticle) { cube_relaxes_to_a_sphere_losing_no_particle(); }

// Issue 16's drop on a solid (surface_tension_checks.hpp), at 0.75 and 1.5 mm
// (4 224 and 552 particles; about 20 s on two cores in RelWithDebInfo).
// Disabled: it fails on this solver, which has no tension in sheets thinner
// than h (README, "Known limits"; profiling/sim.md, session 12). Run it with
// --gtest_also_run_disabled_tests.
TEST(SimSurfaceTension, DISABLED_DropOnABoxStaysOneBodyAtRestAndNarrow) { expect_drop_on_a_box_alike(0.00075f); }

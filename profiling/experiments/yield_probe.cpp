// Experiment of issue 16, session 16, round 6 (not in the build; profiling/sim.md): does the settled liquid
// have a yield stress? A film of L layers of spacing s on a no-slip floor (a box solid, SOLID_FRICTION=1), in a
// container of length X (x) and width Y (y) with free-slip walls, under g and a tangential body force f_x
// ramped from 0 after a settling time. A Newtonian liquid tilts its surface at any f (slope f/g: the centre of
// mass moves Δx = (f/g) X²/(12 h0) while it stays wet everywhere); a material with a yield stress τ_y does not
// move until the basal shear stress ρ f h0 reaches τ_y.
// usage: yield_probe s layers X Y f_max t_settle t_ramp [t_hold]; the container's top-to-floor fall is the
// drop on the box's (0.0849 m) so FALLG gives the same v_ref, c and viscosity as drop_on_box.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>
#include "sim/simulation.hpp"
using namespace arfluid::sim;
using Eigen::Vector3f;
static float env(const char* k, float d) { const char* v = std::getenv(k); return v ? std::atof(v) : d; }
int main(int argc, char** argv) {
  const float s = std::atof(argv[1]); const int layers = std::atoi(argv[2]);
  const float X = std::atof(argv[3]), Y = std::atof(argv[4]), fmax = std::atof(argv[5]);
  const double ts = std::atof(argv[6]), tr = std::atof(argv[7]), th = argc > 8 ? std::atof(argv[8]) : 0.0;
  const float hi = 0.0849f, z0 = hi - layers * s;
  SceneDesc sc; sc.particle_spacing = s; sc.rate = env("RATE", 240);
  sc.container = {Vector3f(-X / 2, -Y / 2, 0.0f), Vector3f(X / 2, Y / 2, 0.16f)};
  sc.container_contact_angle = 70.0f; sc.gravity = Vector3f(0, 0, -9.81f);
  SolidDesc box; box.type = SolidType::box; box.half_extents = Vector3f(X, Y, z0 / 2); box.position = Vector3f(0, 0, z0 / 2); box.contact_angle = 70.0f;
  sc.solids = {box};
  sc.blocks = {Aabb{Vector3f(-X / 2, -Y / 2, z0), Vector3f(X / 2, Y / 2, hi)}};
  if (std::getenv("KNEAR")) sc.fluid.near_stiffness = env("KNEAR", 0);
  if (std::getenv("SIGMA")) sc.fluid.surface_tension = env("SIGMA", 0.072f);
  Simulation sim(sc, "yield");
  const SimParameters& p = sim.parameters(); const size_t n = sim.particle_count();
  double h0 = n * s * s * s / (X * Y);
  std::printf("# s %.5f layers %d X %.3f Y %.3f: %zu particles, h0 %.3f mm, v_ref %.3f c %.3f k %.1f k_near %.3f visc %.1f/%.1f\n", s, layers, X, Y, n, 1000 * h0, p.reference_speed, p.sound_speed, p.stiffness, p.near_stiffness, p.viscosity_linear, p.viscosity_quadratic);
  std::printf("# t f(m/s2) rho*f*h0(Pa) dxcm(mm) newtonian_dxcm(mm) ux_mean(m/s) vrms zup(mm) zdown(mm) substeps\n");
  auto xcm = [&] { double a = 0; for (auto& x : sim.positions()) a += x.x(); return a / n; };
  double x0 = 0; const int every = std::max(1, static_cast<int>(sc.rate * env("EVERY", 0.05f)));
  for (int k = 1; k <= (ts + tr + th) * sc.rate; ++k) {
    const double t = k / sc.rate;
    const float f = t < ts ? 0.0f : fmax * static_cast<float>(std::min(1.0, (t - ts) / tr));
    if (f != 0) sim.add_velocity([&](const Vector3f&) { return Vector3f(f / static_cast<float>(sc.rate), 0, 0); });
    if (!sim.step()) { std::printf("step failed\n"); return 1; }
    if (std::abs(t - ts) < 0.5 / sc.rate) x0 = xcm();
    if (k % every) continue;
    auto x = sim.positions(); auto v = sim.velocities();
    double ux = 0, ke = 0; for (size_t i = 0; i < n; ++i) { ux += v[i].x(); ke += v[i].squaredNorm(); }
    // the top of the film upstream (x < −X/4) and downstream (x > X/4): the mean of each column's highest particle, in bins of s
    const int nb = static_cast<int>(X / s); std::vector<double> top(nb, -1e9);
    for (size_t i = 0; i < n; ++i) { int b = std::clamp(static_cast<int>((x[i].x() + X / 2) / s), 0, nb - 1); top[b] = std::max<double>(top[b], x[i].z()); }
    double zu = 0, zd = 0; int cu = 0, cd = 0;
    for (int b = 0; b < nb; ++b) { double xc = -X / 2 + (b + 0.5) * s; if (top[b] < -1e8) continue; if (xc < -X / 4) { zu += top[b]; ++cu; } else if (xc > X / 4) { zd += top[b]; ++cd; } }
    std::printf("%.2f %.3f %.2f %.3f %.3f %.5f %.5f %.3f %.3f %d\n", t, f, p.mass_density * f * h0, t < ts ? 0.0 : 1000 * (xcm() - x0), 1000 * (f / 9.81) * X * X / (12 * h0),
                ux / n, std::sqrt(ke / n), 1000 * (zu / std::max(cu, 1) - z0), 1000 * (zd / std::max(cd, 1) - z0), sim.last_step().substeps);
    std::fflush(stdout);
  }
}

// Experiment of issue 16 (not in the build; profiling/sim.md, session 12): a drop of water
// falling onto a box. Build: profiling/experiments/build.sh drop_on_box (against build/).
// usage: drop_on_box R s fall [theta_deg] [t_end]; env: NOBOX (drop onto the tank floor), G, SIGMA,
// VLIN, VQUAD, KNEAR, STIFF, FRICTION, RATE, EVERY. CSF_FRAC, COH_FRAC, VREF need the experiment
// commit of the library (git show of "EXPERIMENT" on st/drop), reverted after it; CSF_FRAC, ADH_FRAC,
// WALLRHO, COLOUR_WALL, CSS, NOFLIP, FALLREF the one of session 13 (st/drop2, "EXPERIMENT (issue 16,
// session 13)", reverted after it; CSS and NOFLIP only in the four-lane pass: ARFLUID_FOUR_LANES=1).
// CLA*, WALLDYN* and the cap / puddle angles printed at the end: st/pair4 (profiling/sim.md, "Issue 16, session 14, round 2").
// WALLASYM, WALLPOS, WALLSOFT, CSKIN, SOLID_FRICTION, CL_SLIP, FALLG: st/pair5 (profiling/sim.md, "Issue 16, session 15, round 3").
// CA, CA_EX, CA_LINE, CA_SURFW, CA_SLIP, CA_ZONE, NAVIER: st/pair7 (profiling/sim.md, "Issue 16, session 16, round 5"); a fall of
// 0.0003 places the drop (no impact); OBLATE=a starts it as an oblate spheroid of radii (a, a, R³/a²).
// Round 6 (profiling/sim.md, "Issue 16, session 16, round 6"): KNEAR=0.01 (k_near ≈ 0) and yield_probe.cpp, on round 5's hooks (ae9c2b4).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numeric>
#include <vector>
#include "sim/simulation.hpp"
using namespace arfluid::sim;
using Eigen::Vector3f;

static float env(const char* k, float d) { const char* v = std::getenv(k); return v ? std::atof(v) : d; }

struct Dsu { std::vector<int> p; int f(int a){ while(p[a]!=a) a=p[a]=p[p[a]]; return a;} void u(int a,int b){a=f(a);b=f(b); if(a!=b) p[a]=b;} };

int main(int argc, char** argv) {
  const float R = std::atof(argv[1]), s = std::atof(argv[2]), fall = std::atof(argv[3]);
  const float theta = argc > 4 ? std::atof(argv[4]) : 70.0f;
  const double t_end = argc > 5 ? std::atof(argv[5]) : 1.0;
  const float top0 = 0.04f, half = std::getenv("NOBOX") ? 0.08f : 0.03f;
  SceneDesc sc;
  sc.particle_spacing = s;
  sc.rate = env("RATE", 240);
  sc.container = {Vector3f(-0.08f, -0.08f, 0.0f), Vector3f(0.08f, 0.08f, 0.16f)};
  sc.container_contact_angle = theta;
  sc.gravity = Vector3f(0, 0, -env("G", 9.81f));
  SolidDesc box; box.type = SolidType::box; box.half_extents = Vector3f(half, half, top0 / 2); box.position = Vector3f(0, 0, top0 / 2);
  box.contact_angle = theta;
  if (!std::getenv("NOBOX")) sc.solids = {box};
  const float top = std::getenv("NOBOX") ? 0.0f : top0;
  sc.drops = {Drop{Vector3f(0.0007f, -0.0003f, top + fall + R), Vector3f::Constant(R)}};
  if (std::getenv("OBLATE")) {  // the same volume as an oblate spheroid of radii (a, a, R³/a²) resting at the fall's height (round 5)
    const float a = env("OBLATE", R), c = R * R * R / (a * a);
    sc.drops = {Drop{Vector3f(0.0007f, -0.0003f, top + fall + c), Vector3f(a, a, c)}};
  }
  if (std::getenv("VLIN")) sc.fluid.viscosity_linear = env("VLIN", 0);
  if (std::getenv("VQUAD")) sc.fluid.viscosity_quadratic = env("VQUAD", 0);
  if (std::getenv("SIGMA")) sc.fluid.surface_tension = env("SIGMA", 0.072f);
  if (std::getenv("FRICTION")) sc.fluid.friction = env("FRICTION", 0);
  if (std::getenv("KNEAR")) sc.fluid.near_stiffness = env("KNEAR", 0);
  if (std::getenv("STIFF")) sc.fluid.stiffness = env("STIFF", 0);
  Simulation sim(sc, "drop");
  const SimParameters& p = sim.parameters();
  const size_t n = sim.particle_count();
  std::printf("# R %.4f s %.4f fall %.3f theta %.0f: %zu particles, v_ref %.3f c %.3f k %.1f k_near %.3f visc %.1f/%.1f max_speed %.2f csf %.3g\n",
              R, s, fall, theta, n, p.reference_speed, p.sound_speed, p.stiffness, p.near_stiffness, p.viscosity_linear, p.viscosity_quadratic, p.max_speed, p.csf_force);
  std::printf("# t cluster%% onbox%% width/2R height vrms vmax substeps\n");
  const int every = std::max(1, static_cast<int>(sc.rate * env("EVERY", 0.05f)));
  double w95 = 0, width = 0, clus = 0, onb = 0, vrms = 0;
  for (int k = 1; k <= t_end * sc.rate; ++k) {
    if (!sim.step()) { std::printf("step failed\n"); return 1; }
    if (k % every) continue;
    auto x = sim.positions(); auto v = sim.velocities();
    Dsu d; d.p.resize(n); std::iota(d.p.begin(), d.p.end(), 0);
    const float link2 = 1.5f * s * 1.5f * s;
    // grid-free O(n^2) is fine for these sizes
    for (size_t i = 0; i < n; ++i) for (size_t j = i + 1; j < n; ++j) if ((x[i] - x[j]).squaredNorm() < link2) d.u(i, j);
    std::vector<int> cnt(n, 0); for (size_t i = 0; i < n; ++i) cnt[d.f(i)]++;
    const int root = std::max_element(cnt.begin(), cnt.end()) - cnt.begin();
    std::vector<size_t> m; for (size_t i = 0; i < n; ++i) if (d.f(i) == root) m.push_back(i);
    size_t on = 0; for (size_t i = 0; i < n; ++i) on += std::abs(x[i].x()) < half + s && std::abs(x[i].y()) < half + s && x[i].z() > top - s;
    double w = 0, zmax = 0; double ke = 0, vm = 0;
    for (size_t a : m) { zmax = std::max<double>(zmax, x[a].z()); for (size_t b : m) w = std::max<double>(w, (x[a] - x[b]).head<2>().squaredNorm()); }
    for (size_t i = 0; i < n; ++i) { ke += v[i].squaredNorm(); vm = std::max<double>(vm, v[i].norm()); }
    Eigen::Vector2d cc(0, 0); for (size_t a : m) cc += x[a].head<2>().cast<double>(); cc /= m.size();
    std::vector<double> rr; for (size_t a : m) rr.push_back((x[a].head<2>().cast<double>() - cc).norm());
    std::sort(rr.begin(), rr.end()); w95 = 2 * rr[static_cast<size_t>(0.95 * (rr.size() - 1))] + s;
    width = std::sqrt(w) + s; clus = 100.0 * m.size() / n; onb = 100.0 * on / n; vrms = std::sqrt(ke / n);
    // Adhesion energy per unit mass against the tank floor (NOBOX runs): −(3 W_a/(ρ_m h)) Σ (1 − d/h)² / n.
    double pe = 0;
    const double Wa = p.surface_tension * (1 + std::cos(theta * M_PI / 180)), hh = p.h;
    for (size_t i = 0; i < n; ++i) if (x[i].z() < hh) pe -= 3 * Wa / (p.mass_density * hh) * (1 - x[i].z() / hh) * (1 - x[i].z() / hh);
    pe /= n;
    double pg = 0; for (size_t i = 0; i < n; ++i) pg += env("G", 9.81f) * x[i].z(); pg /= n;
    std::printf("%.2f %.1f %.1f %.3f(%.3f) %.4f %.4f %.3f %d  KE %.5f PEadh %.5f PEg %.5f\n", sim.time_s(), clus, onb, width / (2 * R), w95 / (2 * R), zmax - top, vrms, vm, sim.last_step().substeps, 0.5 * vrms * vrms, pe, pg);
    std::fflush(stdout);
  }
  {  // the cap's contact angle from its height H (top centre + s/2) and the drop's volume V = πH²(3R_c − H)/3
    double zt = -1e9; { auto x = sim.positions(); std::vector<double> zs; for (size_t i = 0; i < n; ++i) zs.push_back(x[i].z()); std::sort(zs.begin(), zs.end()); zt = zs[static_cast<size_t>(0.995 * (n - 1))]; }
    const double H = zt - top + 0.5 * s, V = 4.0 / 3.0 * M_PI * R * R * R, Rc = (3 * V / (M_PI * H * H) + H) / 3;
    std::printf("# cap: H %.2f mm (99.5%% top + s/2), theta %.0f deg (cap) %.0f deg (puddle, 2 asin(H/(2 l_c))); puddle 2 l_c sin(theta/2) = %.2f mm\n", 1000 * H, 180 / M_PI * std::acos(1 - H / Rc), 360 / M_PI * std::asin(std::min(1.0, H / (2 * std::sqrt(0.072 / (1000 * 9.81))))),
                2000 * std::sqrt(0.072 / (1000 * 9.81)) * std::sin(theta * M_PI / 360));
  }
  std::printf("# final: cluster %.1f%% onbox %.1f%% width %.2f mm = %.3f x 2R (95%%: %.3f), vrms %.4f\n", clus, onb, 1000 * width, width / (2 * R), w95 / (2 * R), vrms);
}

// Experiment of issue 16 (not in the build; profiling/sim.md, session 13): a weightless square
// sheet of water, `layers` particles thick, far from any wall: does its rim retract, and how fast,
// against Taylor–Culick's v = sqrt(2 σ / (ρ H))? Build: profiling/experiments/build.sh film_retract.
// usage: film_retract s layers [side_m] [t_end]; env SIGMA, CAPCFL (capillary_cfl) and the library's
// EXPERIMENT hooks. layers = 10, side 0.02: a 1 cm cube.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>
#include "sim/simulation.hpp"
using namespace arfluid::sim;
using Eigen::Vector3f;
int main(int argc, char** argv) {
  const float s = std::atof(argv[1]);
  const int layers = std::atoi(argv[2]);
  const float side = argc > 3 ? std::atof(argv[3]) : 0.02f;
  const double t_end = argc > 4 ? std::atof(argv[4]) : 0.1;
  SceneDesc sc;
  sc.particle_spacing = s;
  sc.gravity = Vector3f::Zero();
  sc.rate = 1000;
  sc.container = {Vector3f(-side, -side, -side), Vector3f(side, side, side)};
  const float H = layers * s;
  sc.blocks = {{Vector3f(-side / 4, -side / 4, -H / 2), Vector3f(side / 4, side / 4, H / 2)}};
  if (const char* e = std::getenv("SIGMA")) sc.fluid.surface_tension = std::atof(e);
  if (const char* e = std::getenv("CAPCFL")) sc.fluid.capillary_cfl = std::atof(e);
  Simulation sim(sc, "film");
  const SimParameters& p = sim.parameters();
  const double tc = p.surface_tension > 0 ? std::sqrt(2 * p.surface_tension / (p.mass_density * H)) : 0;
  std::printf("# s %.4f layers %d (H %.4f), %zu particles, c %.2f, Taylor-Culick %.3f m/s\n", s, layers, H, sim.particle_count(), p.sound_speed, tc);
  std::printf("# t half_width_x(95%%) thickness_z(rms*sqrt12) rim_speed vrms\n");
  double last = 0, last_t = 0;
  for (int k = 0; k <= t_end * sc.rate; ++k) {
    if (k > 0 && !sim.step()) { std::printf("step failed\n"); return 1; }
    if (k % 10) continue;
    auto x = sim.positions(); auto v = sim.velocities();
    std::vector<float> ax; double z2 = 0, ke = 0, zc = 0;
    for (auto& q : x) zc += q.z();
    zc /= x.size();
    for (size_t i = 0; i < x.size(); ++i) { ax.push_back(std::abs(x[i].x())); z2 += (x[i].z() - zc) * (x[i].z() - zc); ke += v[i].squaredNorm(); }
    std::sort(ax.begin(), ax.end());
    const double w = ax[static_cast<size_t>(0.95 * (ax.size() - 1))];
    const double t = sim.time_s();
    std::printf("%.3f %.5f %.5f %.3f %.4f\n", t, w, std::sqrt(12 * z2 / x.size()), k ? (last - w) / (t - last_t) : 0.0, std::sqrt(ke / x.size()));
    last = w, last_t = t;
  }
}

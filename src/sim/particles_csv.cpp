// Atomic CSV dumps of the particles (see particles_csv.hpp).
#include "sim/particles_csv.hpp"

#include <cstdio>

#include "runtime/atomic_file.hpp"

namespace arfluid::sim {

std::string dump_name(uint64_t step) {
  char name[64];
  std::snprintf(name, sizeof name, "particles_%06llu.csv", static_cast<unsigned long long>(step));
  return name;
}

void write_particles_csv(const std::string& path, const Simulation& sim) {
  std::string data = "id,x,y,z,vx,vy,vz\n";
  data.reserve(data.size() + sim.particle_count() * 112);
  const auto x = sim.positions();
  const auto v = sim.velocities();
  char row[192];
  for (uint32_t id = 0; id < sim.particle_count(); ++id) {
    const uint32_t i = sim.index_of_id(id);
    const int n = std::snprintf(row, sizeof row, "%u,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", id, x[i].x(), x[i].y(), x[i].z(),
                                v[i].x(), v[i].y(), v[i].z());
    data.append(row, static_cast<size_t>(n));
  }
  write_file_atomically(path, data, "the particle dump");
}

}  // namespace arfluid::sim

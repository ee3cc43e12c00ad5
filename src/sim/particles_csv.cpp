// Atomic CSV dumps of the particles (see particles_csv.hpp).
#include "sim/particles_csv.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <vector>

namespace arfluid::sim {

std::string dump_name(uint64_t step) {
  char name[64];
  std::snprintf(name, sizeof name, "particles_%06llu.csv", static_cast<unsigned long long>(step));
  return name;
}

void write_particles_csv(const std::string& path, const Simulation& sim) {
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw std::runtime_error(tmp + ": cannot create (" + std::strerror(errno) + ")");
  std::vector<char> buffer(1 << 16);
  std::setvbuf(f, buffer.data(), _IOFBF, buffer.size());
  bool ok = std::fputs("id,x,y,z,vx,vy,vz\n", f) >= 0;
  const auto x = sim.positions();
  const auto v = sim.velocities();
  for (uint32_t id = 0; ok && id < sim.particle_count(); ++id) {
    const uint32_t i = sim.index_of_id(id);
    ok = std::fprintf(f, "%u,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", id, x[i].x(), x[i].y(), x[i].z(), v[i].x(), v[i].y(), v[i].z()) > 0;
  }
  const int saved = errno;
  ok = std::fflush(f) == 0 && ok;
  ok = std::fclose(f) == 0 && ok;
  if (!ok || std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno ? errno : saved);
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": cannot write the dump (" + why + ")");
  }
}

}  // namespace arfluid::sim

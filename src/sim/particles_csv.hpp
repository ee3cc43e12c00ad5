// Particle dumps (docs/formats.md, `arfluid sim`): `id,x,y,z,vx,vy,vz` per particle,
// world coordinates, rows by id, floats printed with 9 significant digits so a
// dump reads back bit-exactly.
//
// Written through write_file_atomically (runtime/atomic_file.hpp), so a crash,
// a signal or a full disk never leaves a half-written dump.
#pragma once

#include <string>

#include "sim/simulation.hpp"

namespace arfluid::sim {

// Throws InputError naming the file when it cannot be written.
void write_particles_csv(const std::string& path, const Simulation& sim);

// "particles_000042.csv"
std::string dump_name(uint64_t step);

}  // namespace arfluid::sim

// The `--backend cpu|cuda|auto` option of `arfluid sim`, `bench sim` and
// `run`: which solver backend (solver_backend.hpp) a simulation gets.
//
//   cpu   the CPU backend.
//   cuda  the CUDA backend; an InputError naming "--backend cuda" when this
//         build has none ("no CUDA backend in this build"), when there is no
//         usable device, or when the scene needs what it lacks (springs).
//   auto  CUDA when it is built, a device is present and the scene runs on
//         it; otherwise the CPU, with a note saying why (when CUDA is built).
#pragma once

#include <string>

#include "sim/scene.hpp"
#include "sim/solver_backend.hpp"

namespace arfluid::sim {

struct BackendPick {
  BackendFactory factory;  // pass to Simulation
  std::string name;        // "cpu" or "cuda"
  std::string note;        // for auto that chose the CPU in a CUDA build: why (print it once)
};

// `option` is cpu, cuda or auto (anything else: InputError).
BackendPick pick_backend(const std::string& option, const SceneDesc& scene);

// Whether this build has the CUDA backend.
bool cuda_backend_built();

}  // namespace arfluid::sim

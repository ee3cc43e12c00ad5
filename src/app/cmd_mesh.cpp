// `arfluid mesh`: the liquid surface of one particle dump, as a binary PLY.
//
// Reads a particles CSV (docs/formats.md; x, y, z needed), meshes it with the
// mesh stage's defaults (src/mesh/README.md), writes the PLY atomically and
// prints one summary line. The particle spacing, which sets every default,
// comes from --scene, else --spacing, else the particles themselves (median
// nearest-neighbour distance, which is the spacing of a lattice or a liquid at
// rest; said on stdout). --backend picks the CPU or the GPU mesher
// (mesh/surface_backend.hpp; the same mesh). Bad input: one line naming the
// file, exit 2, no file.
#include <chrono>
#include <cstdio>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "app/commands.hpp"
#include "app/number_options.hpp"
#include "mesh/mesh_components.hpp"
#include "mesh/mesh_measures.hpp"
#include "mesh/particles_csv.hpp"
#include "mesh/ply.hpp"
#include "mesh/spacing_estimate.hpp"
#include "mesh/surface_backend.hpp"
#include "runtime/atomic_file.hpp"
#include "runtime/errors.hpp"
#include "sim/scene_file.hpp"

namespace arfluid::app {

namespace {

struct MeshOptions {
  std::string particles;
  std::string out;
  std::string scene;
  std::optional<float> spacing;
  std::optional<float> cell_size;
  std::optional<float> kernel_radius;
  float iso = 0.5f;
  int taubin_steps = 0;
  size_t min_component_triangles = 0;
  std::string backend = "auto";
};

int run_mesh(const MeshOptions& o) {
  check_output_path(o.out, "the mesh");
  const mesh::SurfaceBackendPick backend = mesh::pick_surface_backend(o.backend);
  if (!backend.note.empty()) std::fprintf(stderr, "arfluid: mesh: %s\n", backend.note.c_str());
  const std::vector<Eigen::Vector3f> positions = mesh::read_particles_csv(o.particles);

  mesh::SurfaceParams params;
  std::string spacing_from;
  if (!o.scene.empty()) {
    params.particle_spacing = sim::load_scene(o.scene).particle_spacing;
    spacing_from = "from " + o.scene;
  } else if (o.spacing) {
    params.particle_spacing = *o.spacing;
    spacing_from = "from --spacing";
  } else {
    try {
      params.particle_spacing = mesh::estimate_particle_spacing(positions);
    } catch (const std::invalid_argument& e) {
      throw InputError(o.particles, std::string(e.what()) + "; pass --scene or --spacing");
    }
    spacing_from = "estimated (median nearest-neighbour distance; --scene or --spacing to set it)";
  }
  if (o.cell_size) params.cell_size = *o.cell_size;
  if (o.kernel_radius) params.kernel_radius = *o.kernel_radius;
  params.iso_threshold = o.iso;
  params.taubin_steps = o.taubin_steps;
  params.min_component_triangles = o.min_component_triangles;

  std::unique_ptr<mesh::SurfaceBackend> mesher;
  try {
    mesher = backend.factory(params);
  } catch (const std::invalid_argument& e) {
    throw InputError("arfluid mesh", e.what());
  }
  mesh::Mesh m;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    mesher->build(positions, m);
  } catch (const std::length_error& e) {
    throw InputError(o.particles, e.what());
  }
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  mesh::write_ply(o.out, m);

  mesh::MeshComponents components;
  const mesh::SurfaceParams& p = mesher->params();
  std::printf("%s: %zu particles, spacing %.6g m %s; cell %.6g m, kernel radius %.6g m, iso %.3g\n",
              o.particles.c_str(), positions.size(), p.particle_spacing, spacing_from.c_str(), p.cell_size,
              p.kernel_radius, p.iso_threshold);
  std::printf("%s: %zu vertices, %zu triangles, %zu components, area %.6g m^2, volume %.6g m^3, meshed in %.2f ms (%s)\n",
              o.out.c_str(), m.positions.size(), m.triangle_count(), components.label(m), mesh::surface_area(m),
              mesh::enclosed_volume(m), ms, mesher->name());
  return 0;
}

}  // namespace

void register_mesh(CLI::App& app, CommandFn& run) {
  auto o = std::make_shared<MeshOptions>();
  CLI::App* cmd = app.add_subcommand("mesh", "Surface of a particle set: colour field + marching cubes, written as binary PLY");
  cmd->add_option("--particles", o->particles, "Particles CSV (header id,x,y,z,vx,vy,vz; x, y, z needed)")
      ->required()
      ->check(non_empty_path());
  cmd->add_option("--out", o->out, "Output mesh, binary PLY (MeshLab, Blender)")->required()->check(non_empty_path());
  CLI::Option* scene = cmd->add_option("--scene", o->scene, "Scene file whose particle_spacing sets the defaults")
                           ->check(non_empty_path());
  CLI::Option* spacing = cmd->add_option("--spacing", o->spacing,
                  "Particle spacing (m) when there is no scene; default: estimated from the particles "
                  "(median nearest-neighbour distance)")
      ->check(real_in(0, 10, true));
  cmd->add_option("--cell-size", o->cell_size, "Grid cell (m); default spacing/2")->check(real_in(0, 10, true));
  cmd->add_option("--kernel-radius", o->kernel_radius, "Colour-field kernel radius h (m); default 2 x spacing")
      ->check(real_in(0, 10, true));
  cmd->add_option("--iso", o->iso, "Iso-level T of the colour field (about 1 inside, 0 outside)")->capture_default_str()
      ->check(real_in(0, 10, true));
  cmd->add_option("--taubin-steps", o->taubin_steps, "Volume-keeping Taubin smoothing steps (0: off)")->capture_default_str()
      ->check(integer_in(0, 10000));
  cmd->add_option("--min-component-triangles", o->min_component_triangles,
                  "Drop isolated specks smaller than this many triangles (0: off)")->capture_default_str()
      ->check(integer_in(0, 1'000'000'000));
  cmd->add_option("--backend", o->backend, "cpu, cuda or auto (auto: cuda when built and a device is present)")
      ->capture_default_str();
  scene->excludes(spacing);
  cmd->callback([o, &run] { run = [o] { return run_mesh(*o); }; });
}

}  // namespace arfluid::app

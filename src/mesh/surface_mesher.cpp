// The mesh stage (see surface_mesher.hpp).
#include "mesh/surface_mesher.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace arfluid::mesh {

SurfaceParams SurfaceParams::resolved() const {
  auto positive = [](float v, const char* name) {
    if (!(v > 0.0f) || !std::isfinite(v)) {
      throw std::invalid_argument(std::string("surface parameter ") + name + " must be a positive number, not " +
                                  std::to_string(v));
    }
  };
  SurfaceParams p = *this;
  positive(p.particle_spacing, "particle_spacing");
  if (p.cell_size == 0.0f) p.cell_size = 0.5f * p.particle_spacing;
  if (p.kernel_radius == 0.0f) p.kernel_radius = 2.0f * p.particle_spacing;
  positive(p.cell_size, "cell_size");
  positive(p.kernel_radius, "kernel_radius");
  positive(p.iso_threshold, "iso_threshold");
  if (p.taubin_steps < 0) throw std::invalid_argument("surface parameter taubin_steps must be >= 0");
  if (p.taubin_steps > 0 && !(p.taubin_lambda > 0.0f && p.taubin_mu < -p.taubin_lambda)) {
    throw std::invalid_argument("Taubin smoothing needs lambda > 0 and mu < -lambda");
  }
  return p;
}

SurfaceMesher::SurfaceMesher(const SurfaceParams& params) : params_(params.resolved()) {}

void SurfaceMesher::build(std::span<const Eigen::Vector3f> positions, FrameId frame_id, int64_t t_ns, Mesh& out) {
  build(positions, out);
  out.frame_id = frame_id;
  out.t_ns = t_ns;
}

void SurfaceMesher::build(std::span<const Eigen::Vector3f> positions, Mesh& out) {
  std::span<const Eigen::Vector3f> input = positions;
  bool all_finite = true;
  for (const Eigen::Vector3f& p : positions) all_finite = all_finite && p.allFinite();
  if (!all_finite) {
    finite_.clear();
    for (const Eigen::Vector3f& p : positions) {
      if (p.allFinite()) finite_.push_back(p);
    }
    input = finite_;
  }

  const float s = params_.particle_spacing;
  colour_.build(input, {params_.kernel_radius, s * s * s, params_.cell_size}, field_);
  marching_.run(field_, params_.iso_threshold, out);
  components_.remove_small(out, params_.min_component_triangles);
  taubin_.run(out, params_.taubin_steps, params_.taubin_lambda, params_.taubin_mu);

  stats_.particles = input.size();
  stats_.field_bricks = field_.active_count();
  stats_.surface_bricks = marching_.surface_brick_count();
  const Eigen::Vector3i nodes = field_.node_dims();
  stats_.box_nodes = int64_t{nodes.x()} * nodes.y() * nodes.z();
}

}  // namespace arfluid::mesh

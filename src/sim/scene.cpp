// Checks of a SceneDesc that hold whatever it was loaded from (see scene.hpp).
#include "sim/scene.hpp"

#include <cmath>
#include <string>

#include "runtime/errors.hpp"

namespace arfluid::sim {

const char* to_string(SolidType t) {
  switch (t) {
    case SolidType::sphere: return "sphere";
    case SolidType::box: return "box";
    case SolidType::capsule: return "capsule";
  }
  return "?";
}

namespace {

std::string vec(const Eigen::Vector3f& v) {
  return "[" + std::to_string(v.x()) + ", " + std::to_string(v.y()) + ", " + std::to_string(v.z()) + "]";
}

void require_positive(float v, const std::string& key, const std::string& source) {
  if (!(v > 0.0f) || !std::isfinite(v)) throw InputError(source, key + ": must be a positive number, got " + std::to_string(v));
}

void require_non_negative(const std::optional<float>& v, const std::string& key, const std::string& source) {
  if (v && (!(*v >= 0.0f) || !std::isfinite(*v))) {
    throw InputError(source, key + ": must be a non-negative number, got " + std::to_string(*v));
  }
}

void require_contact_angle(const std::optional<float>& v, const std::string& key, const std::string& source) {
  if (v && !(*v >= 0.0f && *v <= 180.0f)) {
    throw InputError(source, key + ": must lie in [0, 180] degrees, got " + std::to_string(*v));
  }
}

}  // namespace

void validate(const SceneDesc& s, const std::string& source) {
  require_positive(s.particle_spacing, "particle_spacing", source);
  if (!s.gravity.allFinite()) throw InputError(source, "gravity: must be finite");
  if (!(s.rate > 0) || !std::isfinite(s.rate)) throw InputError(source, "rate: must be a positive number of steps per second");
  const Aabb& c = s.container;
  if (!c.min.allFinite() || !c.max.allFinite() || (c.max.array() <= c.min.array()).any()) {
    throw InputError(source, "container: max " + vec(c.max) + " must exceed min " + vec(c.min) + " on every axis");
  }
  if ((c.max - c.min).minCoeff() < 2.0f * s.particle_spacing) {
    throw InputError(source, "container: narrower than two particle spacings");
  }
  if (s.blocks.empty() && s.drops.empty()) throw InputError(source, "blocks: the scene has no fluid (no blocks or drops)");
  const float tol = 1e-4f * s.particle_spacing;
  for (size_t i = 0; i < s.blocks.size(); ++i) {
    const Aabb& b = s.blocks[i];
    const std::string key = "blocks[" + std::to_string(i) + "]";
    if (!b.min.allFinite() || !b.max.allFinite() || (b.max.array() <= b.min.array()).any()) {
      throw InputError(source, key + ": max " + vec(b.max) + " must exceed min " + vec(b.min) + " on every axis");
    }
    if ((b.min.array() < c.min.array() - tol).any() || (b.max.array() > c.max.array() + tol).any()) {
      throw InputError(source, key + ": block " + vec(b.min) + ".." + vec(b.max) + " is not inside the container " +
                                   vec(c.min) + ".." + vec(c.max));
    }
  }
  for (size_t i = 0; i < s.drops.size(); ++i) {
    const Drop& d = s.drops[i];
    const std::string key = "drops[" + std::to_string(i) + "]";
    if (!d.centre.allFinite()) throw InputError(source, key + ".centre: must be finite");
    for (int a = 0; a < 3; ++a) require_positive(d.radii[a], key + ".radius", source);
    if (((d.centre - d.radii).array() < c.min.array() - tol).any() || ((d.centre + d.radii).array() > c.max.array() + tol).any()) {
      throw InputError(source, key + ": drop " + vec(d.centre - d.radii) + ".." + vec(d.centre + d.radii) +
                                   " is not inside the container " + vec(c.min) + ".." + vec(c.max));
    }
  }
  require_contact_angle(s.container_contact_angle, "container.contact_angle", source);
  for (size_t i = 0; i < s.solids.size(); ++i) {
    const SolidDesc& d = s.solids[i];
    const std::string key = "solids[" + std::to_string(i) + "]";
    require_contact_angle(d.contact_angle, key + ".contact_angle", source);
    switch (d.type) {
      case SolidType::sphere: require_positive(d.radius, key + ".radius", source); break;
      case SolidType::capsule:
        require_positive(d.radius, key + ".radius", source);
        require_positive(d.half_length, key + ".half_length", source);
        break;
      case SolidType::box:
        for (int a = 0; a < 3; ++a) require_positive(d.half_extents[a], key + ".half_extents", source);
        break;
    }
    if (!d.position.allFinite()) throw InputError(source, key + ".position: must be finite");
    for (size_t k = 1; k < d.path.size(); ++k) {
      if (!(d.path[k].t_s > d.path[k - 1].t_s)) {
        throw InputError(source, key + ".path[" + std::to_string(k) + "].t: keyframe times must increase");
      }
    }
  }
  const FluidOverrides& f = s.fluid;
  if (f.smoothing_radius) require_positive(*f.smoothing_radius, "fluid.smoothing_radius", source);
  if (f.rest_density) require_positive(*f.rest_density, "fluid.rest_density", source);
  if (f.stiffness) require_positive(*f.stiffness, "fluid.stiffness", source);
  if (f.cfl) require_positive(*f.cfl, "fluid.cfl", source);
  if (f.relaxation_cfl) require_positive(*f.relaxation_cfl, "fluid.relaxation_cfl", source);
  if (f.max_speed) require_positive(*f.max_speed, "fluid.max_speed", source);
  require_non_negative(f.near_stiffness, "fluid.near_stiffness", source);
  require_non_negative(f.viscosity_linear, "fluid.viscosity_linear", source);
  require_non_negative(f.viscosity_quadratic, "fluid.viscosity_quadratic", source);
  require_non_negative(f.spring_stiffness, "fluid.spring_stiffness", source);
  require_non_negative(f.plasticity, "fluid.plasticity", source);
  require_non_negative(f.yield_ratio, "fluid.yield_ratio", source);
  if (f.friction && !(*f.friction >= 0.0f && *f.friction <= 1.0f)) throw InputError(source, "fluid.friction: must lie in [0, 1]");
  if (f.restitution && !(*f.restitution >= 0.0f && *f.restitution <= 1.0f)) {
    throw InputError(source, "fluid.restitution: must lie in [0, 1]");
  }
  if (f.relaxation_passes && (*f.relaxation_passes < 1 || *f.relaxation_passes > 4)) {
    throw InputError(source, "fluid.relaxation_passes: must be 1, 2, 3 or 4");
  }
  require_non_negative(f.surface_tension, "fluid.surface_tension", source);
  if (f.mass_density) require_positive(*f.mass_density, "fluid.mass_density", source);
  if (f.max_substeps && *f.max_substeps < 1) throw InputError(source, "fluid.max_substeps: must be at least 1");
}

}  // namespace arfluid::sim

// The scene a simulation starts from: a plain struct, no file format in it.
//
// `SceneDesc` mirrors the scene file of docs/formats.md (loaded by sim/scene_file.hpp
// where OpenCV exists, or filled in by code). Every physical parameter of the
// liquid is optional here; `derive_parameters` (sim/parameters.hpp) fills the
// gaps from `particle_spacing`. Lengths in metres, times in seconds, world frame
// z up (gravity -z by default).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace arfluid::sim {

struct Aabb {
  Eigen::Vector3f min = Eigen::Vector3f::Zero();
  Eigen::Vector3f max = Eigen::Vector3f::Zero();
};

enum class SolidType { sphere, box, capsule };
enum class Attach { world, tool };

// A pose keyframe of a scripted solid: T_world_solid at time t_s.
struct Keyframe {
  double t_s = 0;
  Eigen::Vector3f position = Eigen::Vector3f::Zero();
  Eigen::Quaternionf rotation = Eigen::Quaternionf::Identity();
};

struct SolidDesc {
  SolidType type = SolidType::sphere;
  float radius = 0;                                          // sphere, capsule
  Eigen::Vector3f half_extents = Eigen::Vector3f::Zero();    // box
  float half_length = 0;                                     // capsule: half its axis segment, along local z
  Attach attach = Attach::world;
  // Wetting by the liquid: contact angle in degrees (0 wets fully, 180 not at all); unset = the default.
  std::optional<float> contact_angle;
  // Pose of the solid in its parent frame (world, or tool for attach: tool).
  Eigen::Vector3f position = Eigen::Vector3f::Zero();
  Eigen::Quaternionf rotation = Eigen::Quaternionf::Identity();
  // Headless runs: T_world_solid keyframes, linearly interpolated (slerp), held
  // before the first and after the last. Empty: the solid holds `position`/
  // `rotation`, taken as world coordinates even for attach: tool.
  std::vector<Keyframe> path;
};

// Overrides of the liquid's parameters (scene key `fluid`); unset = derived.
struct FluidOverrides {
  std::optional<float> smoothing_radius;     // h (m)
  std::optional<float> rest_density;         // rho_0 (dimensionless kernel sum)
  std::optional<float> stiffness;            // k (m/s^2)
  std::optional<float> near_stiffness;       // k_near (m/s^2)
  std::optional<float> viscosity_linear;     // sigma (1/s)
  std::optional<float> viscosity_quadratic;  // beta (1/m)
  std::optional<bool> springs;               // viscoelastic springs on/off
  std::optional<float> spring_stiffness;     // k_spring (1/s^2)
  std::optional<float> plasticity;           // alpha (1/s)
  std::optional<float> yield_ratio;          // gamma
  std::optional<float> friction;             // tangential velocity kept at contact: 1 - friction
  std::optional<float> restitution;          // normal velocity bounce at contact
  std::optional<float> max_speed;            // velocity cap (m/s)
  std::optional<float> cfl;                  // motion CFL number: a particle or solid moves at most cfl·h per substep
  std::optional<float> relaxation_cfl;       // relaxation's limit: c·Δt ≤ relaxation_passes·relaxation_cfl·h
  std::optional<int> relaxation_passes;      // relaxation passes per substep (Chebyshev-weighted), 1 to 4
  std::optional<int> max_substeps;           // substeps per scene step, at most
  std::optional<float> surface_tension;      // sigma (N/m); 0 turns surface tension and adhesion off
  std::optional<float> capillary_cfl;        // capillary step limit: Δt ≤ this · √(ρ_m s³ / (2π σ))
  std::optional<float> mass_density;         // kg/m^3, for the surface tension's accelerations
};

// A body of liquid filled on the lattice like a block: the cell centres inside
// an ellipsoid of semi-axes `radii` about `centre` (a sphere when all are equal).
struct Drop {
  Eigen::Vector3f centre = Eigen::Vector3f::Zero();
  Eigen::Vector3f radii = Eigen::Vector3f::Zero();
};

// Water's defaults (src/sim/README.md, "Surface tension").
constexpr float kWaterSurfaceTension = 0.072f;  // N/m at 20 °C
constexpr float kWaterDensity = 998.0f;         // kg/m^3
constexpr float kDefaultContactAngle = 70.0f;   // degrees: water on acrylic or lightly soiled glass

struct SceneDesc {
  float particle_spacing = 0;
  Eigen::Vector3f gravity{0.0f, 0.0f, -9.81f};
  double rate = 120;  // scene steps per second
  Aabb container;
  std::optional<float> container_contact_angle;  // degrees; unset = kDefaultContactAngle
  std::vector<Aabb> blocks;
  std::vector<Drop> drops;
  std::vector<SolidDesc> solids;
  FluidOverrides fluid;
};

const char* to_string(SolidType t);

// Checks what the file format cannot: positive spacing and sizes, blocks inside
// the container, a path ordered in time. Throws InputError(source, "<key>: fault").
void validate(const SceneDesc& scene, const std::string& source);

}  // namespace arfluid::sim

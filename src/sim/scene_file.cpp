// Scene-file loader: the file's tree (scene_tree.hpp) -> SceneDesc, every key checked.
//
// Each reader names the full key path ("solids[1].radius") in its error, so a
// user can find the fault without reading code. After parsing, `validate`
// (scene.cpp) checks what holds however a scene was made.
#include "sim/scene_file.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>
#include <filesystem>
#include <initializer_list>
#include <string>

#include <unistd.h>

#include "runtime/errors.hpp"
#include "runtime/input_file.hpp"
#include "sim/parameters.hpp"
#include "sim/scene_tree.hpp"

namespace arfluid::sim {

namespace {

constexpr double kMaxSizeM = 100;          // a solid or a box side, m
constexpr double kMaxCoordinateM = 1e4;    // a box corner or a solid's position, m
constexpr double kMaxParticles = 50e6;     // beyond any machine we run on
constexpr double kBytesPerParticle = 1500; // state, neighbour lists, grid: the order of it

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

struct Reader {
  const std::string& path;

  [[noreturn]] void fail(const std::string& key, const std::string& fault) const { throw InputError(path, key + ": " + fault); }

  void only_keys(const SceneNode& map, const std::string& key, std::initializer_list<const char*> allowed) const {
    if (!map.is_map()) fail(key.empty() ? "(top level)" : key, "expected a map of keys");
    std::vector<std::string> keys = map.keys();
    std::sort(keys.begin(), keys.end());
    const auto twice = std::adjacent_find(keys.begin(), keys.end());
    if (twice != keys.end()) fail(key.empty() ? *twice : key + "." + *twice, "given twice (each key once)");
    for (const std::string& k : keys) {
      if (std::none_of(allowed.begin(), allowed.end(), [&](const char* a) { return k == a; })) {
        std::string list;
        for (const char* a : allowed) list += std::string(list.empty() ? "" : ", ") + a;
        fail(key.empty() ? k : key + "." + k, "unknown key (known here: " + list + ")");
      }
    }
  }

  double number(const SceneNode& n, const std::string& key) const {
    if (!n.is_real() && !n.is_int()) fail(key, "expected a number");
    const double v = n.number;
    if (!std::isfinite(v)) fail(key, "expected a finite number");
    return v;
  }

  // A number inside the range where the physics means something.
  double number_in(const SceneNode& n, const std::string& key, double lo, double hi, const char* unit) const {
    const double v = number(n, key);
    in_range(v, key, lo, hi, unit);
    return v;
  }

  void in_range(double v, const std::string& key, double lo, double hi, const std::string& unit) const {
    if (!(v >= lo && v <= hi)) fail(key, fmt(v) + " is outside the sane range " + fmt(lo) + " to " + fmt(hi) + " " + unit);
  }

  std::optional<float> opt_float(const SceneNode& map, const char* name, const std::string& prefix) const {
    const SceneNode& n = map[name];
    if (n.empty()) return std::nullopt;
    return static_cast<float>(number(n, prefix + name));
  }

  std::optional<bool> opt_bool(const SceneNode& map, const char* name, const std::string& prefix) const {
    const SceneNode& n = map[name];
    if (n.empty()) return std::nullopt;
    if (n.is_int() && (n.number == 0 || n.number == 1)) return n.number == 1;
    if (n.is_string() && n.text == "true") return true;
    if (n.is_string() && n.text == "false") return false;
    fail(prefix + name, "expected true or false");
  }

  Eigen::Vector3f vec3(const SceneNode& n, const std::string& key) const {
    if (!n.is_seq() || n.size() != 3) fail(key, "expected a sequence of 3 numbers [x, y, z]");
    Eigen::Vector3f v;
    for (int i = 0; i < 3; ++i) v[i] = static_cast<float>(number(n[i], key + "[" + std::to_string(i) + "]"));
    return v;
  }

  // A point in the world: each coordinate within kMaxCoordinateM of the origin.
  Eigen::Vector3f position(const SceneNode& n, const std::string& key) const {
    const Eigen::Vector3f v = vec3(n, key);
    for (int i = 0; i < 3; ++i) in_range(v[i], key + "[" + std::to_string(i) + "]", -kMaxCoordinateM, kMaxCoordinateM, "m");
    return v;
  }

  Eigen::Quaternionf quat(const SceneNode& n, const std::string& key) const {
    if (!n.is_seq() || n.size() != 4) fail(key, "expected a unit quaternion [qw, qx, qy, qz]");
    double q[4];
    for (int i = 0; i < 4; ++i) q[i] = number(n[i], key + "[" + std::to_string(i) + "]");
    Eigen::Quaterniond r(q[0], q[1], q[2], q[3]);
    if (!(r.norm() > 1e-6)) fail(key, "quaternion has zero norm");
    if (std::abs(r.norm() - 1.0) > 1e-3) fail(key, "quaternion is not of unit norm (|q| = " + std::to_string(r.norm()) + ")");
    return r.normalized().cast<float>();
  }

  std::string text(const SceneNode& n, const std::string& key) const {
    if (!n.is_string()) fail(key, "expected a name");
    return n.text;
  }

  Aabb box(const SceneNode& n, const std::string& key) const {
    only_keys(n, key, {"min", "max"});
    if (n["min"].empty()) fail(key + ".min", "missing");
    if (n["max"].empty()) fail(key + ".max", "missing");
    return Aabb{position(n["min"], key + ".min"), position(n["max"], key + ".max")};
  }

  SolidDesc solid(const SceneNode& n, const std::string& key) const {
    only_keys(n, key, {"type", "radius", "half_extents", "half_length", "attach", "position", "rotation", "path", "contact_angle"});
    SolidDesc d;
    if (n["type"].empty()) fail(key + ".type", "missing (sphere, box or capsule)");
    const std::string type = text(n["type"], key + ".type");
    if (type == "sphere") {
      d.type = SolidType::sphere;
    } else if (type == "box") {
      d.type = SolidType::box;
    } else if (type == "capsule") {
      d.type = SolidType::capsule;
    } else {
      fail(key + ".type", "unknown solid type '" + type + "' (known: sphere, box, capsule)");
    }
    auto needs = [&](const char* name, bool wanted) {
      if (wanted && n[name].empty()) fail(key + "." + name, std::string("missing (a ") + type + " needs it)");
      if (!wanted && !n[name].empty()) fail(key + "." + name, std::string("does not apply to a ") + type);
    };
    needs("radius", d.type != SolidType::box);
    needs("half_extents", d.type == SolidType::box);
    needs("half_length", d.type == SolidType::capsule);
    if (!n["radius"].empty()) d.radius = static_cast<float>(number_in(n["radius"], key + ".radius", 0, kMaxSizeM, "m"));
    if (!n["half_length"].empty())
      d.half_length = static_cast<float>(number_in(n["half_length"], key + ".half_length", 0, kMaxSizeM, "m"));
    if (!n["half_extents"].empty()) {
      d.half_extents = vec3(n["half_extents"], key + ".half_extents");
      for (int a = 0; a < 3; ++a) in_range(d.half_extents[a], key + ".half_extents", 0, kMaxSizeM, "m");
    }
    if (!n["attach"].empty()) {
      const std::string a = text(n["attach"], key + ".attach");
      if (a == "world") {
        d.attach = Attach::world;
      } else if (a == "tool") {
        d.attach = Attach::tool;
      } else {
        fail(key + ".attach", "unknown attachment '" + a + "' (known: world, tool)");
      }
    }
    if (!n["position"].empty()) d.position = position(n["position"], key + ".position");
    if (!n["rotation"].empty()) d.rotation = quat(n["rotation"], key + ".rotation");
    if (!n["contact_angle"].empty()) d.contact_angle = static_cast<float>(number_in(n["contact_angle"], key + ".contact_angle", 0, 180, "degrees"));
    const SceneNode& path = n["path"];
    if (!path.empty()) {
      if (!path.is_seq()) fail(key + ".path", "expected a sequence of keyframes {t, position, rotation}");
      for (size_t k = 0; k < path.size(); ++k) {
        const std::string kk = key + ".path[" + std::to_string(k) + "]";
        only_keys(path[k], kk, {"t", "position", "rotation"});
        if (path[k]["t"].empty()) fail(kk + ".t", "missing");
        Keyframe f;
        f.t_s = number_in(path[k]["t"], kk + ".t", 0, 1e6, "s");
        f.position = path[k]["position"].empty() ? d.position : vec3(path[k]["position"], kk + ".position");
        f.rotation = path[k]["rotation"].empty() ? d.rotation : quat(path[k]["rotation"], kk + ".rotation");
        d.path.push_back(f);
      }
    }
    return d;
  }

  // A drop: {centre, radius} (a sphere) or {centre, radii: [a, b, c]} (an ellipsoid).
  Drop drop(const SceneNode& n, const std::string& key) const {
    only_keys(n, key, {"centre", "radius", "radii"});
    if (n["centre"].empty()) fail(key + ".centre", "missing");
    if (n["radius"].empty() == n["radii"].empty()) fail(key, "needs radius (a sphere) or radii (an ellipsoid), one of them");
    Drop d;
    d.centre = position(n["centre"], key + ".centre");
    if (!n["radius"].empty()) {
      d.radii = Eigen::Vector3f::Constant(static_cast<float>(number_in(n["radius"], key + ".radius", 0, kMaxSizeM, "m")));
    } else {
      d.radii = vec3(n["radii"], key + ".radii");
      for (int a = 0; a < 3; ++a) in_range(d.radii[a], key + ".radii", 0, kMaxSizeM, "m");
    }
    return d;
  }

  FluidOverrides fluid(const SceneNode& n) const {
    only_keys(n, "fluid",
              {"smoothing_radius", "rest_density", "stiffness", "near_stiffness", "viscosity_linear", "viscosity_quadratic",
               "springs", "spring_stiffness", "plasticity", "yield_ratio", "friction", "restitution", "max_speed", "cfl",
               "relaxation_cfl", "relaxation_passes", "max_substeps", "surface_tension", "mass_density", "capillary_cfl"});
    const std::string p = "fluid.";
    FluidOverrides f;
    f.smoothing_radius = opt_float(n, "smoothing_radius", p);
    f.rest_density = opt_float(n, "rest_density", p);
    f.stiffness = opt_float(n, "stiffness", p);
    f.near_stiffness = opt_float(n, "near_stiffness", p);
    f.viscosity_linear = opt_float(n, "viscosity_linear", p);
    f.viscosity_quadratic = opt_float(n, "viscosity_quadratic", p);
    f.springs = opt_bool(n, "springs", p);
    f.spring_stiffness = opt_float(n, "spring_stiffness", p);
    f.plasticity = opt_float(n, "plasticity", p);
    f.yield_ratio = opt_float(n, "yield_ratio", p);
    f.friction = opt_float(n, "friction", p);
    f.restitution = opt_float(n, "restitution", p);
    f.max_speed = opt_float(n, "max_speed", p);
    f.cfl = opt_float(n, "cfl", p);
    f.relaxation_cfl = opt_float(n, "relaxation_cfl", p);
    f.surface_tension = opt_float(n, "surface_tension", p);
    f.mass_density = opt_float(n, "mass_density", p);
    f.capillary_cfl = opt_float(n, "capillary_cfl", p);
    if (!n["relaxation_passes"].empty()) {
      if (!n["relaxation_passes"].is_int()) fail("fluid.relaxation_passes", "expected a whole number");
      f.relaxation_passes = static_cast<int>(n["relaxation_passes"].number);
    }
    if (!n["max_substeps"].empty()) {
      if (!n["max_substeps"].is_int()) fail("fluid.max_substeps", "expected a whole number");
      f.max_substeps = static_cast<int>(n["max_substeps"].number);
    }
    return f;
  }
};

// What a scene asks for, against what the physics and the machine can give:
// the particle count and its memory before anything is allocated, and the
// fluid overrides within a factor of the default they replace (src/sim/README.md).
void check_physics(const SceneDesc& s, const Reader& r) {
  double particles = 0;
  for (const Aabb& b : s.blocks) {
    const Eigen::Vector3d cells = ((b.max - b.min) / s.particle_spacing).cast<double>();
    particles += std::ceil(cells.x()) * std::ceil(cells.y()) * std::ceil(cells.z());
  }
  for (const Drop& d : s.drops) {
    const Eigen::Vector3d cells = (2.0f * d.radii / s.particle_spacing).cast<double>();
    particles += std::ceil(cells.x()) * std::ceil(cells.y()) * std::ceil(cells.z());
  }
  const std::string memory = particle_memory_fault(particles, "particles at particle_spacing " + fmt(s.particle_spacing) + " m");
  if (!memory.empty()) r.fail("blocks", memory + ": use a coarser spacing or smaller blocks");
  SceneDesc plain = s;
  plain.fluid = FluidOverrides{};
  const SimParameters d = derive_parameters(plain);
  const FluidOverrides& f = s.fluid;
  auto around = [&](const std::optional<float>& v, const char* key, double def, double lo_factor, double hi_factor) {
    if (!v) return;
    r.in_range(*v, std::string("fluid.") + key, def * lo_factor, def * hi_factor,
               "(" + fmt(lo_factor) + " to " + fmt(hi_factor) + " times the default " + fmt(def) +
                   " for this particle_spacing)");
  };
  around(f.smoothing_radius, "smoothing_radius", d.h, 0.5, 2.5);
  around(f.rest_density, "rest_density", d.rest_density, 0.1, 10);
  around(f.stiffness, "stiffness", d.stiffness, 1e-3, 1e3);
  around(f.near_stiffness, "near_stiffness", d.near_stiffness, 0, 1e3);
  around(f.viscosity_linear, "viscosity_linear", d.viscosity_linear, 0, 1e3);
  around(f.viscosity_quadratic, "viscosity_quadratic", d.viscosity_quadratic, 0, 1e3);
  around(f.spring_stiffness, "spring_stiffness", d.spring_stiffness, 0, 1e3);
  around(f.max_speed, "max_speed", d.max_speed, 1e-3, 1e3);
  if (f.cfl) r.in_range(*f.cfl, "fluid.cfl", 1e-3, 1, "");
  if (f.relaxation_cfl) r.in_range(*f.relaxation_cfl, "fluid.relaxation_cfl", 1e-3, 2, "");
  if (f.max_substeps) r.in_range(*f.max_substeps, "fluid.max_substeps", 1, 1000, "substeps");
  if (f.surface_tension) r.in_range(*f.surface_tension, "fluid.surface_tension", 0, 10, "N/m (water 0.072)");
  if (f.mass_density) r.in_range(*f.mass_density, "fluid.mass_density", 1, 1e5, "kg/m^3 (water 998)");
  if (f.capillary_cfl) r.in_range(*f.capillary_cfl, "fluid.capillary_cfl", 1e-3, 2, "");
}

}  // namespace

std::string particle_memory_fault(double particles, const std::string& what) {
  const double bytes = particles * kBytesPerParticle;
  const double ram = static_cast<double>(sysconf(_SC_PHYS_PAGES)) * static_cast<double>(sysconf(_SC_PAGESIZE));
  if (particles <= kMaxParticles && !(ram > 0 && bytes > 0.8 * ram)) return "";
  return "about " + fmt(particles) + " " + what + " need about " + fmt(bytes / 1e9) + " GB; this machine has " +
         fmt(ram / 1e9) + " GB (at most " + fmt(kMaxParticles) + " particles)";
}

SceneDesc load_scene(const std::string& path) {
  check_input_file(path, "scene file");
  const SceneNode root = read_scene_tree(path);
  const Reader r{path};
  SceneDesc s;
  r.only_keys(root, "", {"particle_spacing", "gravity", "rate", "container", "blocks", "drops", "solids", "fluid"});
  if (root["particle_spacing"].empty()) r.fail("particle_spacing", "missing");
  s.particle_spacing = static_cast<float>(r.number_in(root["particle_spacing"], "particle_spacing", 1e-4, 1, "m"));
  if (!root["gravity"].empty()) {
    s.gravity = r.vec3(root["gravity"], "gravity");
    r.in_range(s.gravity.norm(), "gravity", 0, 1000, "m/s^2 (its length)");
  }
  if (!root["rate"].empty()) s.rate = r.number_in(root["rate"], "rate", 1, 100000, "steps per second");
  if (root["container"].empty()) r.fail("container", "missing (a box {min, max} the fluid stays inside)");
  {
    // The container is a box {min, max} with, optionally, the contact angle of its walls.
    SceneNode box = root["container"];
    if (box.is_map() && !box["contact_angle"].empty()) {
      s.container_contact_angle = static_cast<float>(r.number_in(box["contact_angle"], "container.contact_angle", 0, 180, "degrees"));
      std::erase_if(box.entries, [](const auto& e) { return e.first == "contact_angle"; });
    }
    s.container = r.box(box, "container");
  }
  const SceneNode& blocks = root["blocks"];
  const SceneNode& drops = root["drops"];
  if (blocks.empty() && drops.empty()) r.fail("blocks", "the scene has no fluid (no blocks or drops)");
  if (!blocks.empty() && !blocks.is_seq()) r.fail("blocks", "expected a sequence of {min, max} boxes");
  for (size_t i = 0; i < blocks.size(); ++i) s.blocks.push_back(r.box(blocks[i], "blocks[" + std::to_string(i) + "]"));
  if (!drops.empty() && !drops.is_seq()) r.fail("drops", "expected a sequence of {centre, radius} drops");
  for (size_t i = 0; i < drops.size(); ++i) s.drops.push_back(r.drop(drops[i], "drops[" + std::to_string(i) + "]"));
  const SceneNode& solids = root["solids"];
  if (!solids.empty()) {
    if (!solids.is_seq()) r.fail("solids", "expected a sequence of solids");
    for (size_t i = 0; i < solids.size(); ++i) s.solids.push_back(r.solid(solids[i], "solids[" + std::to_string(i) + "]"));
  }
  if (!root["fluid"].empty()) s.fluid = r.fluid(root["fluid"]);
  validate(s, path);
  check_physics(s, r);
  return s;
}

}  // namespace arfluid::sim

// Geometry the renderer draws besides the liquid: the SDF solids (sphere, box,
// capsule) as shaded meshes or wireframes, the tank, marker axes — and the
// spheres the tests and benchmarks use as a known liquid surface.
//
// All shapes are in their own frame (centred at the origin; a capsule's
// segment runs along z), triangles CCW seen from outside, normals outward.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace arfluid::render {

struct TriangleMesh {
  std::vector<Eigen::Vector3f> positions;
  std::vector<Eigen::Vector3f> normals;
  std::vector<std::uint32_t> indices;  // three per triangle
};

struct LineMesh {
  std::vector<Eigen::Vector3f> positions;
  std::vector<std::uint32_t> indices;  // two per segment
};

// Latitude-longitude sphere: 2 * slices * (stacks - 1) triangles.
TriangleMesh make_uv_sphere(float radius, int stacks, int slices);
// Box with flat faces (24 vertices, 12 triangles).
TriangleMesh make_box(const Eigen::Vector3f& half_extents);
// Capsule: the points within `radius` of the segment z in [-half_length, half_length].
TriangleMesh make_capsule(float radius, float half_length, int stacks, int slices);

LineMesh make_wire_sphere(float radius, int rings, int segments);
LineMesh make_wire_box(const Eigen::Vector3f& half_extents);
LineMesh make_wire_capsule(float radius, float half_length, int segments);

// Box from min to max (tank walls): the same as make_box, moved.
TriangleMesh make_box(const Eigen::Vector3f& min, const Eigen::Vector3f& max);

}  // namespace arfluid::render

// See shapes.hpp.
#include "render/shapes.hpp"

#include <cmath>
#include <numbers>

namespace arfluid::render {
namespace {

constexpr float kPi = std::numbers::pi_v<float>;

// Sphere of `radius` whose upper hemisphere is lifted by +half_length and lower
// one lowered by it along z (half_length = 0: a sphere). Stacks are split at the
// equator so the capsule's cylinder is a single band of quads.
TriangleMesh lat_long(float radius, float half_length, int stacks, int slices) {
  TriangleMesh m;
  const int rows = stacks + 1 + (half_length > 0 ? 1 : 0);
  for (int i = 0; i < rows; ++i) {
    // Row i's polar angle; the extra row repeats the equator on the lower cap.
    const int k = (half_length > 0 && i > stacks / 2) ? i - 1 : i;
    const float theta = kPi * static_cast<float>(k) / static_cast<float>(stacks);
    const bool upper = half_length > 0 ? i <= stacks / 2 : true;
    const float lift = half_length > 0 ? (upper ? half_length : -half_length) : 0.0f;
    for (int j = 0; j <= slices; ++j) {
      const float phi = 2.0f * kPi * static_cast<float>(j) / static_cast<float>(slices);
      const Eigen::Vector3f n(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
      m.normals.push_back(n);
      m.positions.push_back(radius * n + Eigen::Vector3f(0, 0, lift));
    }
  }
  const std::uint32_t stride = static_cast<std::uint32_t>(slices + 1);
  for (int i = 0; i + 1 < rows; ++i) {
    for (int j = 0; j < slices; ++j) {
      const std::uint32_t a = i * stride + j, b = a + 1, c = a + stride, d = c + 1;
      // Rows run from +z down; CCW seen from outside is a, c, b then b, c, d.
      if (i != 0) m.indices.insert(m.indices.end(), {a, c, b});
      if (i + 2 != rows) m.indices.insert(m.indices.end(), {b, c, d});
    }
  }
  return m;
}

void add_circle(LineMesh& m, const Eigen::Vector3f& centre, const Eigen::Vector3f& u, const Eigen::Vector3f& v,
                float radius, int segments, float arc = 2.0f * kPi, float start = 0.0f) {
  const std::uint32_t base = static_cast<std::uint32_t>(m.positions.size());
  const bool closed = arc >= 2.0f * kPi - 1e-6f;
  const int points = closed ? segments : segments + 1;
  for (int i = 0; i < points; ++i) {
    const float a = start + arc * static_cast<float>(i) / static_cast<float>(segments);
    m.positions.push_back(centre + radius * (std::cos(a) * u + std::sin(a) * v));
  }
  for (int i = 0; i < segments; ++i) {
    m.indices.push_back(base + i);
    m.indices.push_back(closed ? base + (i + 1) % segments : base + i + 1);
  }
}

}  // namespace

TriangleMesh make_uv_sphere(float radius, int stacks, int slices) { return lat_long(radius, 0.0f, stacks, slices); }

TriangleMesh make_capsule(float radius, float half_length, int stacks, int slices) {
  return lat_long(radius, half_length, stacks + (stacks % 2), slices);
}

TriangleMesh make_box(const Eigen::Vector3f& min, const Eigen::Vector3f& max) {
  TriangleMesh m;
  for (int axis = 0; axis < 3; ++axis) {
    for (int side = 0; side < 2; ++side) {
      Eigen::Vector3f n = Eigen::Vector3f::Zero();
      n[axis] = side ? 1.0f : -1.0f;
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      const std::uint32_t base = static_cast<std::uint32_t>(m.positions.size());
      for (int c = 0; c < 4; ++c) {
        Eigen::Vector3f p;
        p[axis] = side ? max[axis] : min[axis];
        p[u] = (c == 1 || c == 2) ? max[u] : min[u];
        p[v] = (c >= 2) ? max[v] : min[v];
        m.positions.push_back(p);
        m.normals.push_back(n);
      }
      // (u, v) is right-handed with the +axis normal: CCW order 0,1,2,3 faces +axis.
      if (side)
        m.indices.insert(m.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
      else
        m.indices.insert(m.indices.end(), {base, base + 2, base + 1, base, base + 3, base + 2});
    }
  }
  return m;
}

TriangleMesh make_box(const Eigen::Vector3f& half_extents) { return make_box(-half_extents, half_extents); }

LineMesh make_wire_sphere(float radius, int rings, int segments) {
  LineMesh m;
  const Eigen::Vector3f x = Eigen::Vector3f::UnitX(), y = Eigen::Vector3f::UnitY(), z = Eigen::Vector3f::UnitZ();
  for (int i = 1; i < rings; ++i) {  // latitude circles
    const float theta = kPi * static_cast<float>(i) / static_cast<float>(rings);
    add_circle(m, z * radius * std::cos(theta), x, y, radius * std::sin(theta), segments);
  }
  for (int i = 0; i < rings; ++i) {  // meridians
    const float phi = kPi * static_cast<float>(i) / static_cast<float>(rings);
    add_circle(m, Eigen::Vector3f::Zero(), std::cos(phi) * x + std::sin(phi) * y, z, radius, segments);
  }
  return m;
}

LineMesh make_wire_box(const Eigen::Vector3f& h) {
  LineMesh m;
  for (int c = 0; c < 8; ++c)
    m.positions.emplace_back((c & 1) ? h.x() : -h.x(), (c & 2) ? h.y() : -h.y(), (c & 4) ? h.z() : -h.z());
  for (std::uint32_t c = 0; c < 8; ++c)
    for (std::uint32_t bit = 1; bit < 8; bit <<= 1)
      if (!(c & bit)) m.indices.insert(m.indices.end(), {c, c | bit});
  return m;
}

LineMesh make_wire_capsule(float radius, float half_length, int segments) {
  LineMesh m;
  const Eigen::Vector3f x = Eigen::Vector3f::UnitX(), y = Eigen::Vector3f::UnitY(), z = Eigen::Vector3f::UnitZ();
  const Eigen::Vector3f top = half_length * z, bottom = -half_length * z;
  add_circle(m, top, x, y, radius, segments);
  add_circle(m, bottom, x, y, radius, segments);
  for (const Eigen::Vector3f& u : {x, y}) {
    add_circle(m, top, u, z, radius, segments / 2, kPi);               // upper cap arc
    add_circle(m, bottom, u, z, radius, segments / 2, kPi, kPi);       // lower cap arc
    for (float s : {1.0f, -1.0f}) {                                    // cylinder side lines
      const std::uint32_t base = static_cast<std::uint32_t>(m.positions.size());
      m.positions.push_back(top + s * radius * u);
      m.positions.push_back(bottom + s * radius * u);
      m.indices.insert(m.indices.end(), {base, base + 1});
    }
  }
  return m;
}

}  // namespace arfluid::render

// The marching cubes tables of Lorensen & Cline 1987, in the 256-case form of
// P. Bourke, "Polygonising a scalar field" (1994).
//
// Cube corners are numbered 0..7 at offsets (x,y,z) = (0,0,0) (1,0,0) (1,1,0)
// (0,1,0) (0,0,1) (1,0,1) (1,1,1) (0,1,1); edges 0..11 join corners
// 0-1 1-2 2-3 3-0 4-5 5-6 6-7 7-4 0-4 1-5 2-6 3-7. A cube's case index has bit i
// set when corner i is OUTSIDE (field below the iso-level). With that
// convention every triangle of `kTriangleTable` is counter-clockwise seen from
// the outside (checked by the tests on all 256 cases).
#pragma once

#include <array>
#include <cstdint>

namespace arfluid::mesh::mc {

// Corner offsets in cells.
inline constexpr std::array<std::array<int, 3>, 8> kCornerOffset{{
    {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}}};

// The two corners of each edge.
inline constexpr std::array<std::array<int, 2>, 12> kEdgeCorners{{
    {0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6}, {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}}};

// Shared vertices: every grid edge is owned by its lower node and named by that
// node's offset in the cube and the edge's axis (0 x, 1 y, 2 z).
struct EdgeOwner {
  int dx, dy, dz, axis;
};
inline constexpr std::array<EdgeOwner, 12> kEdgeOwner{{{0, 0, 0, 0},
                                                       {1, 0, 0, 1},
                                                       {0, 1, 0, 0},
                                                       {0, 0, 0, 1},
                                                       {0, 0, 1, 0},
                                                       {1, 0, 1, 1},
                                                       {0, 1, 1, 0},
                                                       {0, 0, 1, 1},
                                                       {0, 0, 0, 2},
                                                       {1, 0, 0, 2},
                                                       {1, 1, 0, 2},
                                                       {0, 1, 0, 2}}};

// Per case: up to 5 triangles as edge numbers, terminated by -1.
extern const int8_t kTriangleTable[256][16];

// Per case: bit e set when edge e is crossed (derived from kTriangleTable).
extern const std::array<uint16_t, 256> kEdgeTable;

// Per case: the number of triangles.
extern const std::array<uint8_t, 256> kTriangleCount;

}  // namespace arfluid::mesh::mc

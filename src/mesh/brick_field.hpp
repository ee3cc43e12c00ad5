// A scalar field on the nodes of a regular lattice, stored sparsely in bricks.
//
// Nodes sit at origin + cell_size * (i, j, k). They are grouped in bricks of
// 8x8x8; only the bricks that can hold a non-zero value are stored ("active"),
// every other node reads 0. This is the narrow band that keeps the colour field
// and marching cubes proportional to the liquid, not to its bounding box: the
// only box-sized array is one int per brick (512 nodes). The colour field
// (colour_field.hpp) fills it; marching cubes (marching_cubes.hpp) reads it.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace arfluid::mesh {

class BrickField {
 public:
  static constexpr int kBrick = 8;  // nodes per brick edge
  static constexpr int kBrickNodes = kBrick * kBrick * kBrick;
  // Past this many bricks (16 MiB of index) the lattice is refused: a particle
  // cloud that wide at this resolution is an input error (wrong units, a stray
  // particle), not a liquid.
  static constexpr int64_t kMaxBricks = int64_t{1} << 22;

  // Lays out an empty field of brick_dims bricks; throws std::length_error past kMaxBricks.
  void reset(const Eigen::Vector3f& origin, float cell_size, const Eigen::Vector3i& brick_dims);

  // Marks every brick holding a node inside the world-space box [lo, hi].
  void activate_box(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi) noexcept;
  // Marks one brick (brick coordinates, must be inside brick_dims()).
  void activate_brick(const Eigen::Vector3i& b) noexcept;
  // Ends activation: numbers the active bricks in linear brick order and zeroes their values.
  void allocate();

  const Eigen::Vector3f& origin() const noexcept { return origin_; }
  float cell_size() const noexcept { return cell_size_; }
  const Eigen::Vector3i& brick_dims() const noexcept { return brick_dims_; }
  Eigen::Vector3i node_dims() const noexcept { return brick_dims_ * kBrick; }

  int active_count() const noexcept { return static_cast<int>(active_.size()); }
  const Eigen::Vector3i& brick_of_slot(int slot) const noexcept { return active_[slot]; }
  // Slot of brick b, or -1 when b is inactive or outside the lattice.
  int slot_of(const Eigen::Vector3i& b) const noexcept {
    if ((b.array() < 0).any() || (b.array() >= brick_dims_.array()).any()) return -1;
    return slot_of_brick_[b.x() + brick_dims_.x() * (b.y() + brick_dims_.y() * b.z())];
  }
  float* values(int slot) noexcept { return values_.data() + static_cast<size_t>(slot) * kBrickNodes; }
  const float* values(int slot) const noexcept { return values_.data() + static_cast<size_t>(slot) * kBrickNodes; }
  static constexpr int local_index(int i, int j, int k) noexcept { return i + kBrick * (j + kBrick * k); }

  // Value at node (i, j, k): 0 outside the stored bricks.
  float at(int i, int j, int k) const noexcept;
  // Writes node (i, j, k); its brick must be active.
  void set(int i, int j, int k, float v) noexcept;

  // The range of values of a brick (after update_range).
  void update_range(int slot) noexcept;
  float min_value(int slot) const noexcept { return range_[2 * slot]; }
  float max_value(int slot) const noexcept { return range_[2 * slot + 1]; }

 private:
  Eigen::Vector3f origin_ = Eigen::Vector3f::Zero();
  float cell_size_ = 0;
  Eigen::Vector3i brick_dims_ = Eigen::Vector3i::Zero();
  std::vector<int32_t> slot_of_brick_;  // per brick: slot, -1 inactive (0 = marked during activation)
  std::vector<Eigen::Vector3i> active_;  // per slot: brick coordinates
  std::vector<float> values_;           // per slot: kBrickNodes values, x fastest
  std::vector<float> range_;            // per slot: min, max
};

// Nodes per brick edge, the short name the colour-field and marching-cubes loops use.
inline constexpr int kB = BrickField::kBrick;

}  // namespace arfluid::mesh

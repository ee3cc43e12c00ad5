// Sparse brick storage of a lattice field (see brick_field.hpp).
#include "mesh/brick_field.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <stdexcept>
#include <string>

namespace arfluid::mesh {

namespace {
constexpr int32_t kInactive = -1;
constexpr int32_t kMarked = 0;
static_assert(BrickField::kBrick == 8, "at() and set() divide by shifting 3 bits");
}  // namespace

void BrickField::reset(const Eigen::Vector3f& origin, float cell_size, const Eigen::Vector3i& brick_dims) {
  if (!(cell_size > 0.0f) || (brick_dims.array() < 0).any()) {
    throw std::invalid_argument("BrickField::reset: needs cell_size > 0 and brick_dims >= 0");
  }
  const int64_t bricks = int64_t{brick_dims.x()} * brick_dims.y() * brick_dims.z();
  if (bricks > kMaxBricks) {
    throw std::length_error("the particles span " + std::to_string(brick_dims.x() * kBrick) + " x " +
                            std::to_string(brick_dims.y() * kBrick) + " x " + std::to_string(brick_dims.z() * kBrick) +
                            " grid cells of " + std::to_string(cell_size) +
                            " m, too many to mesh (stray particles or wrong units?)");
  }
  origin_ = origin;
  cell_size_ = cell_size;
  brick_dims_ = brick_dims;
  slot_of_brick_.assign(static_cast<size_t>(bricks), kInactive);
  active_.clear();
  range_.clear();
}

void BrickField::activate_box(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi) noexcept {
  Eigen::Vector3i b0, b1;
  for (int a = 0; a < 3; ++a) {
    // Nodes of brick b span [b*8, b*8+7] cells; a brick is touched when any of its nodes is in [lo, hi].
    const float first_node = std::ceil((lo[a] - origin_[a]) / cell_size_);
    const float last_node = std::floor((hi[a] - origin_[a]) / cell_size_);
    b0[a] = std::max(0, static_cast<int>(std::floor(first_node / kBrick)));
    b1[a] = std::min(brick_dims_[a] - 1, static_cast<int>(std::floor(last_node / kBrick)));
  }
  for (int k = b0.z(); k <= b1.z(); ++k) {
    for (int j = b0.y(); j <= b1.y(); ++j) {
      int32_t* row = slot_of_brick_.data() + brick_dims_.x() * (j + brick_dims_.y() * k);
      for (int i = b0.x(); i <= b1.x(); ++i) row[i] = kMarked;
    }
  }
}

void BrickField::activate_brick(const Eigen::Vector3i& b) noexcept {
  assert((b.array() >= 0).all() && (b.array() < brick_dims_.array()).all());
  slot_of_brick_[b.x() + brick_dims_.x() * (b.y() + brick_dims_.y() * b.z())] = kMarked;
}

void BrickField::allocate() {
  active_.clear();
  int32_t next = 0;
  for (int k = 0; k < brick_dims_.z(); ++k) {
    for (int j = 0; j < brick_dims_.y(); ++j) {
      for (int i = 0; i < brick_dims_.x(); ++i) {
        int32_t& s = slot_of_brick_[i + brick_dims_.x() * (j + brick_dims_.y() * k)];
        if (s == kInactive) continue;
        s = next++;
        active_.emplace_back(i, j, k);
      }
    }
  }
  values_.assign(active_.size() * kBrickNodes, 0.0f);
  range_.assign(active_.size() * 2, 0.0f);
}

float BrickField::at(int i, int j, int k) const noexcept {
  const int s = slot_of(Eigen::Vector3i(i >> 3, j >> 3, k >> 3));  // arithmetic shift: floor division by 8
  if (s < 0) return 0.0f;
  return values(s)[local_index(i & 7, j & 7, k & 7)];
}

void BrickField::set(int i, int j, int k, float v) noexcept {
  const int s = slot_of(Eigen::Vector3i(i >> 3, j >> 3, k >> 3));
  assert(s >= 0);
  values(s)[local_index(i & 7, j & 7, k & 7)] = v;
}

void BrickField::update_range(int slot) noexcept {
  // Lane-wise over rows first (vectorises without reassociating), then across lanes.
  const float* v = values(slot);
  float lo[kBrick], hi[kBrick];
  for (int i = 0; i < kBrick; ++i) lo[i] = hi[i] = v[i];
  for (int r = 1; r < kBrick * kBrick; ++r) {
    const float* row = v + r * kBrick;
    for (int i = 0; i < kBrick; ++i) {
      lo[i] = row[i] < lo[i] ? row[i] : lo[i];
      hi[i] = row[i] > hi[i] ? row[i] : hi[i];
    }
  }
  range_[2 * slot] = *std::min_element(lo, lo + kBrick);
  range_[2 * slot + 1] = *std::max_element(hi, hi + kBrick);
}

}  // namespace arfluid::mesh

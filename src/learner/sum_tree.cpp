#include "learner/sum_tree.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace uav_dqn::learner {

SumTree::SumTree(size_t capacity) : capacity_(capacity), leaves_(1) {
  if (capacity == 0) throw std::invalid_argument("SumTree: capacity must be > 0");
  while (leaves_ < capacity) leaves_ <<= 1;
  nodes_.assign(2 * leaves_, 0.0);
  max_nodes_.assign(2 * leaves_, 0.0);
}

void SumTree::set(size_t index, double priority) {
  if (index >= capacity_) throw std::out_of_range("SumTree: index " + std::to_string(index) + " out of range");
  if (!(priority >= 0.0 && std::isfinite(priority)))
    throw std::invalid_argument("SumTree: priority must be finite and >= 0, got " + std::to_string(priority));
  size_t i = leaves_ + index;
  non_zero_ += (priority > 0) - (nodes_[i] > 0);
  nodes_[i] = max_nodes_[i] = priority;
  for (i >>= 1; i >= 1; i >>= 1) {
    nodes_[i] = nodes_[2 * i] + nodes_[2 * i + 1];
    max_nodes_[i] = std::max(max_nodes_[2 * i], max_nodes_[2 * i + 1]);
  }
}

double SumTree::max() const { return max_nodes_[1]; }

size_t SumTree::find(double u) const {
  if (non_zero_ == 0) throw std::logic_error("SumTree: find on an empty tree");
  u = std::clamp(u, 0.0, total());
  size_t i = 1;
  while (i < leaves_) {
    const double left = nodes_[2 * i];
    // Go right when u is past the left sum, or when the left side is empty (rounding at the edge).
    if ((u >= left && nodes_[2 * i + 1] > 0) || left <= 0) {
      u -= left;
      i = 2 * i + 1;
    } else {
      i = 2 * i;
    }
  }
  return i - leaves_;
}

}  // namespace uav_dqn::learner

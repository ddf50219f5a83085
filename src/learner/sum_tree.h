// A sum tree over a fixed number of leaves: priority updates and prefix-sum queries in O(log n).
// Every update recomputes the sums on the leaf's path from its children (never adds deltas), so
// rounding does not accumulate over millions of updates.
#pragma once

#include <cstddef>
#include <vector>

namespace uav_dqn::learner {

class SumTree {
 public:
  explicit SumTree(size_t capacity);

  void set(size_t index, double priority);  // priority >= 0 and finite
  double get(size_t index) const { return nodes_[leaves_ + index]; }
  double total() const { return nodes_[1]; }
  double max() const;  // largest leaf (linear scan of the maximum tree)
  size_t capacity() const { return capacity_; }
  size_t nonZero() const { return non_zero_; }

  // The leaf i with prefix(i) <= u < prefix(i) + p_i, for u in [0, total()); only leaves with
  // p_i > 0 are returned.
  size_t find(double u) const;

 private:
  size_t capacity_, leaves_;
  std::vector<double> nodes_;     // 1-based heap of sums
  std::vector<double> max_nodes_; // same shape, maxima
  size_t non_zero_ = 0;
};

}  // namespace uav_dqn::learner

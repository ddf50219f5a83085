// The actor's cores: the reactive reference policy steers towards the deepest cell of the image.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "actor/reference_policy.h"

using uav_dqn::actor::reactiveAction;

namespace {

const std::vector<double> kClimb{-12, -6, 0, 6, 12}, kYaw{-21.3, -10.7, 0, 10.7, 21.3};

// A 50x50 depth image at 2 m everywhere but the block of cell (row, col) at `far` metres.
std::vector<float> imageWithDeepCell(int row, int col, float far) {
  std::vector<float> d(50 * 50, 2.0f);
  for (int v = row * 10; v < row * 10 + 10; ++v)
    for (int u = col * 10; u < col * 10 + 10; ++u) d[v * 50 + u] = far;
  return d;
}

}  // namespace

TEST(Reactive, SteersTowardsTheDeepestCell) {
  // Top-left cell: the largest climb (index 4) and the largest yaw, to the left (index 4).
  auto d = imageWithDeepCell(0, 0, 9.0f);
  EXPECT_EQ(reactiveAction(d.data(), 50, 50, 50 * 4, kClimb, kYaw, 20.0f), 4 * 5 + 4);
  // Bottom-right: dive (climb index 0), turn right (yaw index 0).
  d = imageWithDeepCell(4, 4, 9.0f);
  EXPECT_EQ(reactiveAction(d.data(), 50, 50, 50 * 4, kClimb, kYaw, 20.0f), 0);
  // No return (NaN/inf) counts as the farthest depth.
  d = imageWithDeepCell(2, 1, std::numeric_limits<float>::infinity());
  EXPECT_EQ(reactiveAction(d.data(), 50, 50, 50 * 4, kClimb, kYaw, 20.0f), 2 * 5 + 3);
  // A flat wall: no cell is deeper; fly straight on.
  std::vector<float> flat(50 * 50, 3.0f);
  EXPECT_EQ(reactiveAction(flat.data(), 50, 50, 50 * 4, kClimb, kYaw, 20.0f), 2 * 5 + 2);
  // The grid order follows the angles, not their order in the lists.
  d = imageWithDeepCell(0, 0, 9.0f);
  EXPECT_EQ(reactiveAction(d.data(), 50, 50, 50 * 4, {12, 0, -12}, {21.3, 0, -21.3}, 20.0f), 0);
  EXPECT_THROW(reactiveAction(d.data(), 3, 3, 12, kClimb, kYaw, 20.0f), std::invalid_argument);
}

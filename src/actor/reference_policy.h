// The reference policies of the validation, free of ROS: a policy a learned one must beat.
#pragma once

#include <cstddef>
#include <vector>

namespace uav_dqn::actor {

// The reactive policy: steer towards the deepest part of the depth image. The image (32FC1 metres,
// row stride step_bytes) is split into a grid of cells, one per action: columns ordered by yaw (the
// largest yaw, to the left, in the leftmost column), rows by climb (the largest climb in the top
// row). Depths are clipped at max_depth_m (non-finite values: no return, max_depth_m). The action
// of the cell with the largest mean depth wins; among equal cells the smallest turn and climb.
// action = climb_index * yaw_deg.size() + yaw_index (ActionModel's order). Throws
// std::invalid_argument when the image is smaller than the grid.
int reactiveAction(const float* depth, int width, int height, size_t step_bytes, const std::vector<double>& climb_deg,
                   const std::vector<double>& yaw_deg, float max_depth_m);

}  // namespace uav_dqn::actor

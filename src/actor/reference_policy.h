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

// The gap-following policy, the rule a roboticist would write for the same depth image:
//  1. Each image column's clearance is the 10th percentile of its depths in the central half of
//     the rows (the band the body flies through), clipped at max_depth_m; a column is free when its
//     clearance is at least safe_m.
//  2. Gaps are the runs of free columns; each is narrowed on both sides by the angle the clearance
//     margin (body_radius_m + margin_m) takes at the gap's clearance, and gaps that vanish are
//     dropped. The widest remaining gap (in angle) wins, ties to the one nearer straight ahead.
//  3. Yaw: the action's yaw nearest to the bearing of the gap's centre (positive to the left).
//     Without any gap: the largest turn towards the half of the image with more mean clearance.
//  4. Climb: the same on rows, in the central half of the columns: towards the centre of the free
//     rows, but with the smallest climb of that sign when the clearance above (a climb) or below (a
//     descent) is under slow_m, and none when it is under near_m: slow near ceiling and floor.
// hfov_rad: the camera's horizontal field of view (square pixels). Throws std::invalid_argument
// when the image is smaller than 4x4 pixels or the grid is empty.
struct GapConfig {
  double hfov_rad = 80.0 * 3.14159265358979 / 180.0;
  float max_depth_m = 10.0f;
  double safe_m = 2.0;
  double body_radius_m = 0.2;
  double margin_m = 0.25;
  double near_m = 0.6;
  double slow_m = 1.2;
};
int gapAction(const float* depth, int width, int height, size_t step_bytes, const std::vector<double>& climb_deg,
              const std::vector<double>& yaw_deg, const GapConfig& config);

}  // namespace uav_dqn::actor

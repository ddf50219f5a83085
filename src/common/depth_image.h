// Depth images as ROS publishes them (REP 118), read into metres: 32FC1 metres as they are, 16UC1
// millimetres (as RealSense and OAK drivers and the sim's depth camera model publish) with 0 = no
// data read as NaN, the float encoding's "no measurement". One reader for every node that sees
// depth (the actor, policy_node); cv_bridge gives the rows.
#pragma once

#include <string>
#include <vector>

#include <sensor_msgs/Image.h>

namespace uav_dqn {

// Fills `metres` (width * height, row-major, tightly packed). Returns an empty string on success,
// else why the image was refused (encoding, size); `metres` is then left unchanged.
std::string depthInMetres(const sensor_msgs::Image& image, std::vector<float>& metres);

}  // namespace uav_dqn

// A camera preset of config/camera (pedra, small, d435) read from its file, for the tools and
// benchmarks that run without ROS (the sim node reads the same keys from the parameter server,
// where sim.launch loads the file).
#pragma once

#include <string>

#include "sim/depth_sensor.h"
#include "sim/renderer.h"

namespace uav_dqn::sim {

struct CameraPreset {
  CameraModel camera;
  DepthSensorConfig depth_sensor;     // enabled only where the preset has a depth camera model
  DepthSensorRanges sensor_ranges;    // its training draws (enabled: per episode)
};

// The `sim:` block of a preset file; keys it omits keep their defaults. Throws (YAML::Exception,
// std::invalid_argument) naming what is wrong.
CameraPreset loadCameraPreset(const std::string& yaml_path);
// config/camera/NAME.yaml of the source tree.
std::string cameraPresetPath(const std::string& name);

}  // namespace uav_dqn::sim

#include "sim/camera_preset.h"

#include <cmath>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

namespace uav_dqn::sim {

CameraPreset loadCameraPreset(const std::string& yaml_path) {
  const YAML::Node sim = YAML::LoadFile(yaml_path)["sim"];
  if (!sim) throw std::invalid_argument(yaml_path + ": no sim: block (a camera preset of config/camera)");
  CameraPreset p;
  if (const YAML::Node c = sim["camera"]) {
    if (c["width_px"]) p.camera.width = c["width_px"].as<int>();
    if (c["height_px"]) p.camera.height = c["height_px"].as<int>();
    if (c["hfov_deg"]) p.camera.hfov_rad = c["hfov_deg"].as<double>() * M_PI / 180.0;
    if (c["max_range_m"]) p.camera.max_range_m = c["max_range_m"].as<double>();
    if (c["supersample"]) p.camera.supersample = c["supersample"].as<int>();
  }
  if (const YAML::Node d = sim["depth_sensor"]) {
    DepthSensorConfig& s = p.depth_sensor;
    auto read = [&d](const char* key, double& v) {
      if (d[key]) v = d[key].as<double>();
    };
    if (d["enabled"]) s.enabled = d["enabled"].as<bool>();
    read("min_range_m", s.min_range_m);
    read("max_range_m", s.max_range_m);
    read("noise_per_m2", s.noise_per_m2);
    read("edge_jump", s.edge_jump);
    read("edge_dropout", s.edge_dropout);
    read("surface_dropout", s.surface_dropout);
    read("surface_patch_m", s.surface_patch_m);
    DepthSensorRanges& r = p.sensor_ranges;
    r.noise_per_m2 = {s.noise_per_m2, s.noise_per_m2};
    r.edge_dropout = {s.edge_dropout, s.edge_dropout};
    r.surface_dropout = {s.surface_dropout, s.surface_dropout};
    auto range = [&d](const char* key, std::pair<double, double>& v) {
      if (d["ranges"] && d["ranges"][key]) v = {d["ranges"][key][0].as<double>(), d["ranges"][key][1].as<double>()};
    };
    range("noise_per_m2", r.noise_per_m2);
    range("edge_dropout", r.edge_dropout);
    range("surface_dropout", r.surface_dropout);
  }
  try {
    p.camera.validate();
    p.depth_sensor.validate();
    p.sensor_ranges.validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(yaml_path + ": " + e.what());
  }
  return p;
}

std::string cameraPresetPath(const std::string& name) {
  return std::string(UAV_DQN_SOURCE_DIR) + "/config/camera/" + name + ".yaml";
}

}  // namespace uav_dqn::sim

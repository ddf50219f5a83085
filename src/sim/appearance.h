// How a room is lit and how the camera exposes it, and the per-episode domain randomisation of both.
// Nothing here depends on the distance to the camera or on the viewing angle: a policy cannot learn
// "dark means far" from these images, which no real room would teach it.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace uav_dqn::sim {

// One episode's look. Surfaces are lit by a key light and a weaker fill light from the opposite
// side (directional, fixed during the episode), plus ambient light; the baked ambient occlusion of
// the mesh darkens corners. The camera then applies exposure, gamma, noise and blur.
struct Appearance {
  double light_azimuth_deg = 35.0;    // where the key light comes from, counter-clockwise from +x
  double light_elevation_deg = 60.0;  // above the horizon
  double light_intensity = 0.5;       // key light; the fill light has kFillRatio of it
  double ambient = 0.42;
  double exposure = 1.0;              // linear gain before gamma
  double gamma = 1.0;                 // output = input^(1/gamma)
  double noise_std = 0.0;             // Gaussian pixel noise, fraction of full scale
  double blur_sigma_px = 0.0;         // Gaussian blur of the RGB image, pixels (0: none)
  // Colour gain per material and channel (index: the mesh's material index); empty: 1. Worlds
  // without materials (scans) use `tint` for every voxel.
  std::vector<std::array<float, 3>> material_gain;
  std::array<float, 3> tint{1.0f, 1.0f, 1.0f};

  static constexpr double kFillRatio = 0.35;
  // Diffuse + ambient light on each axis-aligned face orientation, index axis * 2 + (sign > 0).
  std::array<float, 6> faceLight() const;
  void validate() const;  // throws std::invalid_argument naming the bad field
};

// Ranges (lo, hi) drawn uniformly per episode when enabled. A range with lo == hi fixes the value.
struct AppearanceRanges {
  bool enabled = false;
  std::pair<double, double> material_gain{1.0, 1.0};  // per material and channel
  std::pair<double, double> light_azimuth_deg{35.0, 35.0};
  std::pair<double, double> light_elevation_deg{60.0, 60.0};
  std::pair<double, double> light_intensity{0.5, 0.5};
  std::pair<double, double> ambient{0.42, 0.42};
  std::pair<double, double> exposure{1.0, 1.0};
  std::pair<double, double> gamma{1.0, 1.0};
  std::pair<double, double> noise_std{0.0, 0.0};
  std::pair<double, double> blur_sigma_px{0.0, 0.0};

  void validate() const;  // throws std::invalid_argument naming the bad range
};

// The `randomization:` block of an appearance file (config/appearance/randomized.yaml), validated;
// keys it omits keep their defaults. Throws (YAML::Exception, std::invalid_argument) naming what is wrong.
AppearanceRanges loadAppearanceRanges(const std::string& yaml_path);

// The look of draw `draw` (an episode or a validation flight) under seed `seed`: a function of
// (seed, draw) alone. Disabled ranges give `fixed` unchanged.
Appearance drawAppearance(const Appearance& fixed, const AppearanceRanges& ranges, uint64_t seed, uint64_t draw,
                          size_t materials);

// Camera effects on an RGB8 image (width * height * 3, tightly packed), in place. Noise is
// reproducible from noise_seed.
void blurRgb(uint8_t* rgb, int width, int height, double sigma_px);
void addNoise(uint8_t* rgb, size_t bytes, double std_fraction, uint64_t noise_seed);

}  // namespace uav_dqn::sim

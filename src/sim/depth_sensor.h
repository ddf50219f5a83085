// A stereo depth camera as drones carry it (e.g. an Intel RealSense D435): the sim's true depth
// turned into what the camera's driver publishes. REP 118's 16UC1: millimetres along the optical
// axis, 0 = no data. The model, in the order it is applied:
// - surfaces that return nothing: the pixels whose hit lies on a "dark" patch of the world (a
//   share `surface_dropout` of surface_patch_m cells, fixed per world and seed, as shiny or
//   textureless surfaces are for a stereo pair);
// - depth edges: a pixel next to a jump of more than edge_jump (relative) to a 4-neighbour is
//   lost with probability edge_dropout (the matcher fails where one view is occluded);
// - range: no data nearer than min_range_m or farther than max_range_m (nothing hit: no data);
// - noise: Gaussian with sigma = noise_per_m2 * z^2 (stereo's error grows with the square of
//   the distance), then rounded to the millimetre.
// Everything is reproducible from the frame's seed. The reward never sees this image: it judges
// from the true depth (the simulator's judge, not the drone's eye).
#pragma once

#include <cstdint>
#include <utility>

#include "sim/renderer.h"

namespace uav_dqn::sim {

struct DepthSensorConfig {
  bool enabled = false;          // false: the drone sees the true depth (32FC1, the paper's setting)
  double min_range_m = 0.11;
  double max_range_m = 10.0;
  double noise_per_m2 = 0.008;   // depth noise std at 1 m, growing with z^2 (0.032 m at 2 m)
  double edge_jump = 0.1;        // a relative depth jump this large to a neighbour is an edge
  double edge_dropout = 0.7;     // probability that an edge pixel has no data
  double surface_dropout = 0.05; // share of the world's surface patches that return no data
  double surface_patch_m = 0.4;  // side of those patches

  void validate() const;  // throws std::invalid_argument naming the bad field
};

// Per-episode draws in training (enabled), uniform in [lo, hi]; lo == hi fixes the value.
struct DepthSensorRanges {
  bool enabled = false;
  std::pair<double, double> noise_per_m2{0.008, 0.008};
  std::pair<double, double> edge_dropout{0.7, 0.7};
  std::pair<double, double> surface_dropout{0.05, 0.05};

  void validate() const;  // throws std::invalid_argument naming the bad range
};

// The sensor of draw `draw` under seed `seed`: a function of (seed, draw) alone. Disabled ranges
// give `nominal` unchanged.
DepthSensorConfig drawDepthSensor(const DepthSensorConfig& nominal, const DepthSensorRanges& ranges, uint64_t seed,
                                  uint64_t draw);

// The sensor's image of one frame. depth: the true depth (width * height, 32FC1 metres, NaN where
// nothing was hit), hits: the renderer's per-pixel hits (their voxels name the surface patches),
// voxel_m: the grid's voxel size, world_salt: fixes which patches are dark, frame_seed: the noise
// and the edges' draws. out: width * height millimetres, 0 = no data.
void senseDepth(const float* depth, const PixelHit* hits, int width, int height, const DepthSensorConfig& c,
                double voxel_m, uint64_t world_salt, uint64_t frame_seed, uint16_t* out);

}  // namespace uav_dqn::sim

// Render benchmark: frames per second of the project's renderer and of OctoMap's castRay over the
// same poses in each embedded world, at 103x103 and 320x180 (and 320x180 with 2x2 supersampled RGB),
// on one core; and of the simulator's whole camera at 320x180 (render, then the camera's blur and
// noise at the top of config/appearance/randomized.yaml's ranges: the training's worst case); and
// what the realism costs: depth alone (castRay's like for like) and RGB with the voxel-centre
// colours instead of textures at the hit point; and the depth camera model (camera:=d435, 424x240):
// the sim's depth frame with the model (true depth, hits, noise and holes) against the true depth
// alone, on the same flight.
// Usage: rosrun uav_dqn render_bench [worlds_dir]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "sim/camera_preset.h"
#include "sim/simulator.h"

using namespace uav_dqn::sim;

namespace {

double seconds(std::chrono::steady_clock::time_point a) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
}

// Free camera poses: the world's starts and random steps of a flight from them.
std::vector<Eigen::Isometry3d> poses(Simulator& sim, int n) {
  std::vector<Eigen::Isometry3d> out;
  std::mt19937 rng(7);
  while (static_cast<int>(out.size()) < n) {
    sim.reset(-1);
    for (int s = 0; s < 40 && static_cast<int>(out.size()) < n; ++s) {
      if (sim.step(std::uniform_int_distribution<int>(0, sim.config().actions.size() - 1)(rng)).collision) break;
      out.push_back(sim.opticalPose());
    }
  }
  return out;
}

// Frames/s of depth and RGB (rgb false: depth alone, what castRay gives too).
double rendererFps(const Renderer& r, const std::vector<Eigen::Isometry3d>& ps, const CameraModel& cam, double min_s,
                   bool rgb_too = true) {
  std::vector<float> depth(cam.width * cam.height);
  std::vector<uint8_t> rgb(cam.width * cam.height * 3);
  size_t frames = 0;
  const auto t0 = std::chrono::steady_clock::now();
  do {
    for (const auto& p : ps) r.render(p, cam, depth.data(), rgb_too ? rgb.data() : nullptr);
    frames += ps.size();
  } while (seconds(t0) < min_s);
  return frames / seconds(t0);
}

// Frames/s of `frame` (one frame of the sim's camera from where the drone is) on a flight like
// poses()'s (the steps' own cost is small beside the frame's).
template <typename Frame>
double flightFps(Simulator& sim, double min_s, Frame frame) {
  std::mt19937 rng(7);
  size_t frames = 0;
  const auto t0 = std::chrono::steady_clock::now();
  while (seconds(t0) < min_s) {
    sim.reset(-1);
    for (int s = 0; s < 40; ++s, ++frames) {
      if (sim.step(std::uniform_int_distribution<int>(0, sim.config().actions.size() - 1)(rng)).collision) break;
      frame();
    }
  }
  return frames / seconds(t0);
}

// Simulator::render, the renderer plus the look's image effects as the sim node runs them.
double cameraFps(Simulator& sim, double min_s) {
  const CameraModel& cam = sim.config().camera;
  std::vector<float> depth(cam.width * cam.height);
  std::vector<uint8_t> rgb(cam.width * cam.height * 3);
  return flightFps(sim, min_s, [&] { sim.render(depth.data(), rgb.data()); });
}

// The d435 preset's depth frame: true depth alone (sensor false) or through the depth camera model
// (Simulator::renderSensor, also giving the true depth, as the sim node publishes both).
double depthCameraFps(Simulator& sim, bool sensor, double min_s) {
  const CameraModel& cam = sim.config().camera;
  std::vector<float> depth(cam.width * cam.height);
  std::vector<uint16_t> mm(cam.width * cam.height);
  return flightFps(sim, min_s, [&] {
    if (sensor)
      sim.renderSensor(mm.data(), depth.data());
    else
      sim.render(depth.data(), nullptr);
  });
}

double castRayFps(const octomap::ColorOcTree& tree, const std::vector<Eigen::Isometry3d>& ps, const CameraModel& cam,
                  size_t max_poses) {
  const auto t0 = std::chrono::steady_clock::now();
  size_t frames = 0;
  octomap::point3d end;
  volatile float sink = 0;
  for (size_t i = 0; i < std::min(max_poses, ps.size()); ++i) {
    const Eigen::Vector3d o = ps[i].translation();
    for (int y = 0; y < cam.height; ++y)
      for (int x = 0; x < cam.width; ++x) {
        const Eigen::Vector3d d =
            ps[i].linear() * Eigen::Vector3d((x - cam.cx()) / cam.fx(), (y - cam.cy()) / cam.fy(), 1.0);
        if (tree.castRay(octomap::point3d(o.x(), o.y(), o.z()), octomap::point3d(d.x(), d.y(), d.z()), end, true,
                         cam.max_range_m))
          sink = sink + end.x();
      }
    ++frames;
  }
  return frames / seconds(t0);
}

}  // namespace

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : std::string(UAV_DQN_SOURCE_DIR) + "/config/worlds";
  double true_depth_sum = 0, sensor_sum = 0;
  double fps103_sum = 0, fps320_sum = 0, fps320ss_sum = 0, cast_sum = 0, camera_sum = 0, depth_sum = 0, flat_sum = 0;
  int worlds = 0;
  for (const std::string name : {"long_corridor", "compact_living_room"}) {
    SimConfig cfg;
    Simulator sim(loadWorld(name, dir), cfg);
    const auto ps = poses(sim, 200);
    Renderer renderer(std::make_shared<VoxelMesh>(sim.mesh()));
    CameraModel small = cfg.camera;  // 103 x 103, 80 deg
    CameraModel pedra = small;
    pedra.width = 320, pedra.height = 180;
    const double f103 = rendererFps(renderer, ps, small, 2.0);
    const double depth103 = rendererFps(renderer, ps, small, 2.0, false);  // the realism costs nothing here
    renderer.setTextureAtHitPoint(false);
    const double flat103 = rendererFps(renderer, ps, small, 2.0);
    renderer.setTextureAtHitPoint(true);
    const double f320 = rendererFps(renderer, ps, pedra, 2.0);
    CameraModel pedra_ss = pedra;
    pedra_ss.supersample = 2;
    const double f320ss = rendererFps(renderer, ps, pedra_ss, 2.0);
    const double c103 = castRayFps(*sim.world().tree, ps, small, 60);
    SimConfig effects = cfg;
    effects.camera = pedra;
    effects.appearance.blur_sigma_px = 1.0, effects.appearance.noise_std = 0.03;
    Simulator camera_sim(loadWorld(name, dir), effects);
    const double fcam = cameraFps(camera_sim, 2.0);
    std::printf("%-20s rects=%zu renderer: %8.0f fps at 103x103, %7.0f fps at 320x180, %7.0f with 2x2 supersampling; "
                "castRay: %6.1f fps at 103x103; ratio %.0fx; camera with blur and noise %7.0f fps at 320x180\n",
                name.c_str(), sim.mesh().rects.size(), f103, f320, f320ss, c103, f103 / c103, fcam);
    std::printf("%-20s depth alone %8.0f fps at 103x103 (ratio %.0fx); RGB with voxel-centre colours %8.0f fps\n", "",
                depth103, depth103 / c103, flat103);
    SimConfig d435 = cfg;  // config/camera/d435.yaml's camera and nominal model
    const CameraPreset preset = loadCameraPreset(cameraPresetPath("d435"));
    d435.camera = preset.camera;
    d435.depth_sensor = preset.depth_sensor;
    Simulator d435_sim(loadWorld(name, dir), d435);
    const double true_depth = depthCameraFps(d435_sim, false, 2.0), sensed = depthCameraFps(d435_sim, true, 2.0);
    std::printf("%-20s d435 %dx%d: true depth %7.0f fps, through the depth camera model %7.0f fps (%.2fx)\n", "",
                d435.camera.width, d435.camera.height, true_depth, sensed, true_depth / sensed);
    true_depth_sum += true_depth, sensor_sum += sensed;
    fps103_sum += f103, fps320_sum += f320, fps320ss_sum += f320ss, cast_sum += c103, camera_sum += fcam;
    depth_sum += depth103, flat_sum += flat103;
    ++worlds;
  }
  // ratio: depth and RGB against castRay's depth; ratio_depth: like for like (depth alone);
  // texture_cost: RGB with voxel-centre colours over RGB with textures at the hit point.
  std::printf("render_bench: fps_103=%.0f fps_320=%.0f fps_320_ss2=%.0f supersample_cost=%.2fx castray_fps_103=%.1f "
              "ratio=%.1f ratio_depth=%.1f texture_cost=%.2fx camera_fps_320=%.0f effects_cost=%.2fx d435_depth_fps=%.0f "
              "d435_sensor_fps=%.0f sensor_cost=%.2fx\n",
              fps103_sum / worlds, fps320_sum / worlds, fps320ss_sum / worlds, fps320_sum / fps320ss_sum,
              cast_sum / worlds, fps103_sum / cast_sum, depth_sum / cast_sum, flat_sum / fps103_sum, camera_sum / worlds,
              fps320_sum / camera_sum, true_depth_sum / worlds, sensor_sum / worlds, true_depth_sum / sensor_sum);
  return 0;
}

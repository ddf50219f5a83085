// The simulator's core, free of ROS: a world, the drone's state, the action model, collision and
// the camera. Lock-step: step() moves the drone for one action; render() draws what it sees.
#pragma once

#include <cstdint>
#include <functional>
#include <future>
#include <list>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "sim/action_model.h"
#include "sim/collision.h"
#include "sim/depth_sensor.h"
#include "sim/renderer.h"
#include "sim/world.h"
#include "sim/world_set.h"
#include "reward/reward.h"

namespace uav_dqn::sim {

struct SimConfig {
  CameraModel camera;
  ActionModel actions;
  double body_radius_m = 0.2;
  double step_duration_s = 0.1;  // sim time per step (and per reset)
  Eigen::Vector3d camera_offset_m{0.1, 0.0, 0.0};  // camera_link in base_link
  uint64_t seed = 0;
  int generated_starts = 8;  // start poses sampled for worlds that have none (OctoMap files)
  // Drawn starts (reset(-1), resetDrawn) perturb the world's start pose by up to this much: a
  // uniform offset in the horizontal plane within start_jitter_m and a yaw within
  // +-start_jitter_yaw_deg (0: the start poses exactly). Validation flights use it so that every
  // flight is its own sample.
  double start_jitter_m = 0.0;
  double start_jitter_yaw_deg = 0.0;
  // Every start must see at least this far ahead: the reward's central view of its first frame
  // (the trimmed mean of the depth in the central window, clipped at 20 m). A world start that sees
  // less is refused at load (it would crash at once or nearly); a drawn start is drawn again.
  double start_min_view_m = 2.0;
  // The reward's thresholds (config/reward.yaml), for that view: the reward's central window.
  reward::RewardConfig reward;
  // The look of the room and the camera (appearance.h); with randomization enabled every episode
  // draws its own from (seed, draw), the same draw index as its start.
  Appearance appearance;
  AppearanceRanges randomization;
  // The drone's depth camera (depth_sensor.h): its nominal model, and the per-episode draws of
  // training (from (seed, draw), as the look).
  DepthSensorConfig depth_sensor;
  DepthSensorRanges depth_sensor_ranges;
  // A set of worlds (WorldSet): episodes fly in blocks of world_block_episodes draws, each block
  // in the world drawn for (seed, block) (random) or in the set's next world (cycle: block b flies
  // world b mod size, as a benchmark does). The next block's world is built in the background while
  // the current one flies; up to world_cache built worlds are kept.
  int world_block_episodes = 20;  // sim.launch's world_block_episodes (evaluate.launch: 1)
  bool world_cycle = false;
  int world_cache = 4;

  void validate() const;  // throws std::invalid_argument naming the bad parameter
};

struct DroneState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
  uint32_t episode = 0;  // 0 until the first reset
  uint32_t step = 0;
  int last_action = -1;
  bool collision = false;
  bool out_of_bounds = false;
  double distance_m = 0.0;  // flown since the reset
  uint64_t tick = 0;        // steps and resets since construction; sim time = (1 + tick) * step_duration_s
};

// A world made ready to fly: its mesh, renderer, collision world and checked starts.
struct Scene {
  World world;
  std::shared_ptr<const VoxelMesh> mesh;
  std::unique_ptr<Renderer> renderer;
  std::unique_ptr<CollisionWorld> collision;
  std::vector<StartPose> starts;
};

// Turns a world argument into a World (loadWorld with the node's worlds_dir and unknown space).
using WorldLoader = std::function<World(const std::string& world_arg)>;

class Simulator {
 public:
  Simulator(World world, SimConfig config);  // throws WorldError / std::invalid_argument
  // A set of worlds: the first episode's world is built at once (throws as above); the others as
  // the draws need them. A drawn world that fails its checks is skipped for the next candidate
  // of the same block (deterministic) and named in skippedWorlds().
  Simulator(const WorldSet& worlds, WorldLoader load, SimConfig config);
  ~Simulator();

  // Starts a new episode at start pose `start_index` of the world, or, when it is negative, at
  // the start drawn for the new episode's counter: resetDrawn(episode). Throws std::out_of_range
  // for a bad index.
  const DroneState& reset(int start_index = -1);
  // Starts a new episode at the start of draw `draw`: a function of (seed, draw) alone, so the
  // same seed and draw give the same pose whatever happened before. The pose is one of the
  // world's starts with the configured jitter (a jittered pose that touches the world is drawn
  // again; after 100 tries the start itself is used).
  const DroneState& resetDrawn(uint64_t draw);
  StartPose drawStart(uint64_t draw) const;
  // What the camera sees from a pose: the reward's central view (metres) and the fraction of the
  // image's rays that hit nothing within max_range_m.
  struct View {
    double view_m = 0.0;
    double no_hit_fraction = 0.0;
  };
  View viewFrom(const StartPose& pose) const;
  // Starts a new episode at the given pose; throws std::invalid_argument (state unchanged) when the
  // pose is outside the bounds or the body there touches the world.
  const DroneState& resetTo(const StartPose& pose);
  // One action. Throws std::out_of_range (state unchanged) for an index out of range, and
  // std::logic_error before the first reset. After a collision the drone stays at the contact.
  const DroneState& step(int action);
  // The continuous mode (sim_ros: mode continuous): the drone moves by `displacement` (world frame,
  // metres) and turns to yaw_rad over dt_s of sim time, swept as a step is (a collision or the
  // bounds stop it 1 cm short of the contact and set collision). The step counter stays (the
  // caller counts its camera frames). Throws std::logic_error before the first reset and
  // std::invalid_argument for a non-finite motion or a dt outside (0, 10] s.
  const DroneState& move(const Eigen::Vector3d& displacement, double yaw_rad, double dt_s);

  // Depth, RGB (with the episode's camera blur and noise) and per-pixel hits; each may be null.
  void render(float* depth, uint8_t* rgb, PixelHit* hits = nullptr) const;
  const Appearance& appearance() const { return look_; }  // the current episode's
  // What the drone's depth camera publishes of the current view (depth_sensor.h): millimetres,
  // 0 = no data, with the current episode's sensor draw. true_depth, when not null, also gets the
  // true depth the image was made from (the reward's); rgb as in render().
  void renderSensor(uint16_t* sensor_mm, float* true_depth = nullptr, uint8_t* rgb = nullptr) const;
  const DepthSensorConfig& depthSensor() const { return sensor_; }  // the current episode's

  const DroneState& state() const { return state_; }
  double simTime() const {
    return (1.0 + static_cast<double>(state_.tick)) * config_.step_duration_s + continuous_time_s_;
  }
  Eigen::Isometry3d basePose() const;     // base_link in the world
  Eigen::Isometry3d opticalPose() const;  // camera_optical_frame in the world
  static Eigen::Isometry3d opticalInCameraLink();
  const World& world() const { return scene_->world; }
  const std::string& worldArg() const { return world_arg_; }  // the current world's argument
  const std::vector<StartPose>& starts() const { return scene_->starts; }
  // Worlds of the set drawn but refused (world argument, why), oldest first.
  const std::vector<std::pair<std::string, std::string>>& skippedWorlds() const { return skipped_; }
  // The world argument that draw `draw` flies in (the set's rule; a skipped world's replacement).
  std::string worldFor(uint64_t draw);
  // How far a flight from the current episode's start can get (0: no end): the start's reach_m,
  // less the jitter.
  double reach() const { return reach_m_; }
  const SimConfig& config() const { return config_; }
  const VoxelMesh& mesh() const { return *scene_->mesh; }
  const CollisionWorld& collision() const { return *scene_->collision; }
  // Counts the world switches since construction (a node republishes its markers on a change).
  uint64_t worldChanges() const { return world_changes_; }

 private:
  SimConfig config_;
  std::unique_ptr<WorldSet> set_;  // null: one world
  WorldLoader load_;
  std::shared_ptr<Scene> scene_;
  std::string world_arg_;
  std::list<std::pair<std::string, std::shared_ptr<Scene>>> cache_;  // most recent first
  std::string pending_arg_;                                          // being built in the background
  std::future<std::shared_ptr<Scene>> pending_;
  std::vector<std::pair<std::string, std::string>> skipped_;
  uint64_t world_changes_ = 0;
  double continuous_time_s_ = 0.0;  // sim time of the moves (continuous mode), beside the ticks
  DroneState state_;
  double reach_m_ = 0.0;
  Appearance look_;
  DepthSensorConfig sensor_;
  uint64_t look_draw_ = 0;
  mutable std::vector<float> sensor_depth_;    // renderSensor's buffers, kept between frames
  mutable std::vector<PixelHit> sensor_hits_;

  void drawLook(uint64_t draw);
  void advance(const Eigen::Vector3d& displacement, double yaw_rad);  // the sweep of step() and move()
  void enter(std::shared_ptr<Scene> scene, const std::string& arg);
  std::shared_ptr<Scene> sceneFor(const std::string& arg);  // cached, the one being built, or built now
  std::shared_ptr<Scene> sceneFromCache(const std::string& arg);
  void remember(const std::string& arg, std::shared_ptr<Scene> scene);
  void prefetch(const std::string& arg);  // builds it in the background (one at a time)
  void skip(const std::string& arg, const std::string& why);  // throws when every world was refused
};

}  // namespace uav_dqn::sim

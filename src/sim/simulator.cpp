#include "sim/simulator.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <chrono>
#include <cstring>
#include <string>

#include "reward/reward.h"
#include "sim/world_detail.h"

namespace uav_dqn::sim {

void SimConfig::validate() const {
  camera.validate();
  actions.validate();
  if (!(body_radius_m > 0.0 && body_radius_m < 5.0))
    throw std::invalid_argument("body_radius_m must be in (0, 5), got " + std::to_string(body_radius_m));
  if (!(step_duration_s > 0.0 && step_duration_s <= 10.0))
    throw std::invalid_argument("step_duration_s must be in (0, 10], got " + std::to_string(step_duration_s));
  if (!camera_offset_m.allFinite()) throw std::invalid_argument("camera_offset_m must be finite");
  if (!(camera_offset_m.norm() < body_radius_m))
    throw std::invalid_argument("camera_offset_m must lie inside the body sphere (|offset| < body_radius_m = " +
                                std::to_string(body_radius_m) + "), else the camera sees through walls the body touches");
  if (!(start_min_view_m >= 0.0 && start_min_view_m <= 20.0))
    throw std::invalid_argument("start_min_view_m must be in [0, 20], got " + std::to_string(start_min_view_m));
  if (generated_starts < 1) throw std::invalid_argument("generated_starts must be >= 1");
  if (world_block_episodes < 1) throw std::invalid_argument("world_block_episodes must be >= 1");
  if (world_cache < 1) throw std::invalid_argument("world_cache must be >= 1");
  if (!(start_jitter_m >= 0.0 && start_jitter_m <= 100.0))
    throw std::invalid_argument("start_jitter_m must be in [0, 100], got " + std::to_string(start_jitter_m));
  if (!(start_jitter_yaw_deg >= 0.0 && start_jitter_yaw_deg <= 180.0))
    throw std::invalid_argument("start_jitter_yaw_deg must be in [0, 180], got " + std::to_string(start_jitter_yaw_deg));
  appearance.validate();
  randomization.validate();
  depth_sensor.validate();
  depth_sensor_ranges.validate();
}

namespace {

Simulator::View viewIn(const Scene& scene, const SimConfig& config, const StartPose& pose) {
  const CameraModel& cam = config.camera;
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  base.translation() = pose.position;
  base.linear() = Eigen::AngleAxisd(pose.yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Eigen::Isometry3d link = Eigen::Isometry3d::Identity();
  link.translation() = config.camera_offset_m;
  std::vector<float> depth(static_cast<size_t>(cam.width) * cam.height);
  scene.renderer->render(base * link * Simulator::opticalInCameraLink(), cam, depth.data(), nullptr);
  const reward::DepthReward score{config.reward};
  Simulator::View v;
  v.view_m = score.compute(depth.data(), cam.width, cam.height, cam.width).depth_score * score.config().thresh_m;
  size_t none = 0;
  for (float d : depth) none += std::isnan(d);
  v.no_hit_fraction = static_cast<double>(none) / depth.size();
  return v;
}

double mostOpenYaw(const Scene& scene, const SimConfig& config, const Eigen::Vector3d& position) {
  double best = 0.0, best_view = -1.0;
  for (int k = 0; k < 16; ++k) {
    const double yaw = -M_PI + k * M_PI / 8;
    const double view = viewIn(scene, config, {position, yaw, 0.0}).view_m;
    if (view > best_view + 1e-9) best = yaw, best_view = view;
  }
  return best;
}

// Mesh, renderer, collision and the checked starts of a world (throws WorldError for a start that
// is blocked or sees too little, or a world without a free start).
std::shared_ptr<Scene> buildScene(World world, const SimConfig& config) {
  auto scene = std::make_shared<Scene>();
  scene->world = std::move(world);
  const World& w = scene->world;
  if (!w.tree) throw WorldError("simulator: world '" + w.name + "' has no OctoMap");
  auto mesh = std::make_shared<VoxelMesh>(
      VoxelMesh::build(*w.tree, size_t(1) << 30, w.unknown_is_occupied ? &w.known_free : nullptr));
  if (w.spec) mesh->assignMaterials(*w.spec);
  scene->mesh = mesh;
  scene->renderer = std::make_unique<Renderer>(scene->mesh);
  scene->collision = std::make_unique<CollisionWorld>(*scene->mesh, config.body_radius_m);

  std::vector<StartPose>& starts = scene->starts;
  starts = w.starts;
  for (size_t i = 0; i < starts.size(); ++i) {
    StartPose& s = starts[i];
    char where[160];
    std::snprintf(where, sizeof where, "world '%s': start %zu at (%.2f, %.2f, %.2f)", w.name.c_str(), i,
                  s.position.x(), s.position.y(), s.position.z());
    if (scene->collision->blocked(s.position)) throw WorldError(std::string(where) + " is inside or touching an obstacle");
    if (std::isnan(s.yaw_rad)) s.yaw_rad = mostOpenYaw(*scene, config, s.position);
    const double view = viewIn(*scene, config, s).view_m;
    if (view < config.start_min_view_m) {
      char what[200];
      std::snprintf(what, sizeof what,
                    ", yaw %.1f deg, sees only %.2f m ahead (the reward's central view; start_min_view_m = %.2f): "
                    "its first steps would crash; turn it (yaw_deg: auto picks the most open heading) or move it",
                    s.yaw_rad * 180.0 / M_PI, view, config.start_min_view_m);
      throw WorldError(where + std::string(what));
    }
  }
  if (starts.empty()) {
    // Seeded free poses with clearance of three body radii.
    std::mt19937_64 gen(config.seed ^ 0x5eedull);
    const Eigen::AlignedBox3d& b = w.bounds;
    const double clearance = 3.0 * config.body_radius_m;
    for (int tries = 0; tries < 200000 && static_cast<int>(starts.size()) < config.generated_starts; ++tries) {
      Eigen::Vector3d p;
      for (int a = 0; a < 3; ++a)
        p[a] = std::uniform_real_distribution<double>(b.min()[a] + clearance, b.max()[a] - clearance)(gen);
      bool free = !scene->collision->blocked(p);
      for (int a = 0; a < 3 && free; ++a)
        for (double sgn : {-1.0, 1.0})
          free = free && !scene->collision->blocked(p + sgn * clearance * Eigen::Vector3d::Unit(a));
      if (!free) continue;
      (void)std::uniform_real_distribution<double>(-M_PI, M_PI)(gen);  // the heading once drawn here
      const StartPose start{p, mostOpenYaw(*scene, config, p), 0.0};
      if (viewIn(*scene, config, start).view_m >= config.start_min_view_m) starts.push_back(start);
    }
    if (starts.empty())
      throw WorldError("world '" + w.name + "': no free start pose found inside its bounds" +
                       (w.unknown_is_occupied
                            ? std::string(" (its unknown space counts as occupied: a map without observed free space "
                                          "needs unknown_space:=free)")
                            : std::string()));
  }
  return scene;
}

}  // namespace

Simulator::Simulator(World world, SimConfig config) : config_(std::move(config)) {
  config_.validate();
  world_arg_ = world.name;
  scene_ = buildScene(std::move(world), config_);
  drawLook(0);
  state_.position = starts().front().position;
  state_.yaw_rad = starts().front().yaw_rad;
}

Simulator::Simulator(const WorldSet& worlds, WorldLoader load, SimConfig config)
    : config_(std::move(config)), set_(std::make_unique<WorldSet>(worlds)), load_(std::move(load)) {
  config_.validate();
  // Every named world (an embedded name, a file) is built now: a wrong one is the user's mistake
  // and stops the start. A world of a range that fails its checks is skipped (skippedWorlds).
  for (const std::string& arg : set_->named())
    if (!sceneFromCache(arg)) remember(arg, buildScene(load_(arg), config_));
  for (;;) {
    const std::string arg = worldFor(0);
    try {
      enter(sceneFor(arg), arg);
      break;
    } catch (const std::exception& e) {
      skip(arg, e.what());
    }
  }
  world_changes_ = 0;
  drawLook(0);
  state_.position = starts().front().position;
  state_.yaw_rad = starts().front().yaw_rad;
  prefetch(worldFor(static_cast<uint64_t>(config_.world_block_episodes)));
}

Simulator::~Simulator() {
  if (pending_.valid()) pending_.wait();
}

std::string Simulator::worldFor(uint64_t draw) {
  if (!set_) return world_arg_;
  const uint64_t block = draw / static_cast<uint64_t>(config_.world_block_episodes);
  for (uint64_t attempt = 0;; ++attempt) {
    const std::string arg = config_.world_cycle ? set_->at((block + attempt) % set_->size())
                                                : set_->draw(config_.seed, block + attempt * 0x9E3779B97F4A7C15ull);
    bool refused = false;
    for (const auto& s : skipped_) refused |= s.first == arg;
    if (!refused) return arg;
    if (attempt >= 1000)
      throw WorldError("world set '" + set_->text() + "': 1000 worlds in a row were refused, the last: " + skipped_.back().second);
  }
}

void Simulator::skip(const std::string& arg, const std::string& why) {
  skipped_.emplace_back(arg, why);
  if (skipped_.size() >= 1000 || (set_ && skipped_.size() >= set_->size()))
    throw WorldError("world set '" + (set_ ? set_->text() : arg) + "': every world tried was refused, the last: " + why);
}

std::shared_ptr<Scene> Simulator::sceneFromCache(const std::string& arg) {
  for (auto it = cache_.begin(); it != cache_.end(); ++it)
    if (it->first == arg) {
      cache_.splice(cache_.begin(), cache_, it);  // most recent first
      return cache_.front().second;
    }
  return nullptr;
}

void Simulator::remember(const std::string& arg, std::shared_ptr<Scene> scene) {
  cache_.emplace_front(arg, std::move(scene));
  while (cache_.size() > static_cast<size_t>(config_.world_cache)) cache_.pop_back();
}

std::shared_ptr<Scene> Simulator::sceneFor(const std::string& arg) {
  if (auto scene = sceneFromCache(arg)) return scene;
  if (pending_.valid() && pending_arg_ == arg) {
    pending_arg_.clear();
    std::shared_ptr<Scene> scene = pending_.get();  // waits while it is still being built; rethrows its error
    remember(arg, scene);
    return scene;
  }
  std::shared_ptr<Scene> scene = buildScene(load_(arg), config_);
  remember(arg, scene);
  return scene;
}

void Simulator::prefetch(const std::string& arg) {
  if (arg == world_arg_ || pending_arg_ == arg) return;
  for (const auto& c : cache_)
    if (c.first == arg) return;
  if (pending_.valid()) {
    if (pending_.wait_for(std::chrono::seconds(0)) != std::future_status::ready) return;  // one build at a time
    const std::string done = pending_arg_;
    pending_arg_.clear();
    try {
      remember(done, pending_.get());
    } catch (const std::exception& e) {
      skip(done, e.what());
    }
  }
  pending_arg_ = arg;
  pending_ = std::async(std::launch::async, [load = load_, config = config_, arg] { return buildScene(load(arg), config); });
}

void Simulator::enter(std::shared_ptr<Scene> scene, const std::string& arg) {
  scene_ = std::move(scene);
  world_arg_ = arg;
  ++world_changes_;
}

const DroneState& Simulator::reset(int start_index) {
  if (start_index >= static_cast<int>(starts().size()))
    throw std::out_of_range("start_index " + std::to_string(start_index) + " is out of range: the world has " +
                            std::to_string(starts().size()) + " start poses");
  if (start_index < 0) return resetDrawn(state_.episode + 1ull);
  resetTo(starts()[start_index]);
  reach_m_ = starts()[start_index].reach_m;
  return state_;
}

StartPose Simulator::drawStart(uint64_t draw) const {
  // SplitMix64 of (seed, draw): independent streams per draw, no state carried between resets.
  std::mt19937_64 gen(detail::mix64(config_.seed * 0x9E3779B97F4A7C15ull + (draw + 1) * 0xBF58476D1CE4E5B9ull));
  const StartPose& base = starts()[std::uniform_int_distribution<size_t>(0, starts().size() - 1)(gen)];
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const double yaw_jitter = config_.start_jitter_yaw_deg * M_PI / 180.0;
  for (int tries = 0; tries < 100 && (config_.start_jitter_m > 0 || yaw_jitter > 0); ++tries) {
    Eigen::Vector2d d;
    do d = {unit(gen), unit(gen)};
    while (d.squaredNorm() > 1.0);
    StartPose p = base;
    p.position.head<2>() += config_.start_jitter_m * d;
    p.yaw_rad += yaw_jitter * unit(gen);
    p.reach_m = base.reach_m > 0 ? std::max(0.1, base.reach_m - config_.start_jitter_m) : 0.0;
    if (world().bounds.contains(p.position) && !collision().blocked(p.position) &&
        viewFrom(p).view_m >= config_.start_min_view_m)
      return p;
  }
  return base;
}

const DroneState& Simulator::resetDrawn(uint64_t draw) {
  if (set_) {
    for (;;) {
      const std::string arg = worldFor(draw);
      if (arg == world_arg_) break;
      try {
        enter(sceneFor(arg), arg);
        break;
      } catch (const std::exception& e) {
        skip(arg, e.what());
      }
    }
    const uint64_t block = static_cast<uint64_t>(config_.world_block_episodes);
    prefetch(worldFor((draw / block + 1) * block));
  }
  const StartPose p = drawStart(draw);
  resetTo(p);
  reach_m_ = p.reach_m;
  drawLook(draw);
  return state_;
}

void Simulator::drawLook(uint64_t draw) {
  look_ = drawAppearance(config_.appearance, config_.randomization, config_.seed, draw, scene_->mesh->materials.size());
  sensor_ = drawDepthSensor(config_.depth_sensor, config_.depth_sensor_ranges, config_.seed, draw);
  look_draw_ = draw;
  scene_->renderer->setAppearance(look_);
}

const DroneState& Simulator::resetTo(const StartPose& pose) {
  if (!pose.position.allFinite() || !std::isfinite(pose.yaw_rad))
    throw std::invalid_argument("reset pose is not finite");
  if (!world().bounds.contains(pose.position)) throw std::invalid_argument("reset pose lies outside the world's bounds");
  if (collision().blocked(pose.position)) throw std::invalid_argument("reset pose is inside or touching an obstacle");
  const uint64_t tick = state_.tick + 1;
  const uint32_t episode = state_.episode + 1;
  state_ = DroneState{};
  state_.position = pose.position;
  state_.yaw_rad = std::remainder(pose.yaw_rad, 2.0 * M_PI);
  state_.episode = episode;
  state_.tick = tick;
  reach_m_ = 0.0;  // a given pose: unknown (reset and resetDrawn set it from the start)
  drawLook(episode);  // resetDrawn draws again from its own index
  return state_;
}

const DroneState& Simulator::step(int action) {
  if (state_.episode == 0) throw std::logic_error("no episode: call reset before the first action");
  const ActionModel::Motion m = config_.actions.apply(action, state_.yaw_rad);  // throws out_of_range
  advance(m.displacement, m.yaw_rad);
  state_.step += 1;
  state_.last_action = action;
  state_.tick += 1;
  return state_;
}

const DroneState& Simulator::move(const Eigen::Vector3d& displacement, double yaw_rad, double dt_s) {
  if (state_.episode == 0) throw std::logic_error("no episode: call reset before moving");
  if (!displacement.allFinite() || !std::isfinite(yaw_rad) || !(dt_s > 0.0 && dt_s <= 10.0))
    throw std::invalid_argument("move: a displacement, yaw and dt that are finite (dt in (0, 10] s)");
  advance(displacement, std::remainder(yaw_rad, 2.0 * M_PI));
  continuous_time_s_ += dt_s;
  return state_;
}

void Simulator::advance(const Eigen::Vector3d& displacement, double yaw_rad) {
  const Eigen::Vector3d from = state_.position;
  Eigen::Vector3d to = from + displacement;
  bool collided = false, outside = false;
  // Leaving the bounds: stop where the motion crosses them.
  double fraction = 1.0;
  const Eigen::AlignedBox3d& b = world().bounds;
  for (int a = 0; a < 3; ++a) {
    const double d = displacement[a];
    if (to[a] > b.max()[a]) fraction = std::min(fraction, (b.max()[a] - from[a]) / d);
    if (to[a] < b.min()[a]) fraction = std::min(fraction, (b.min()[a] - from[a]) / d);
  }
  if (fraction < 1.0) {
    outside = true;
    fraction = std::max(0.0, fraction);
  }
  const CollisionWorld::Sweep sweep = collision().sweep(from, from + fraction * displacement);
  if (sweep.hit) {
    collided = true;
    fraction *= sweep.fraction;
  }
  if ((collided || outside) && displacement.norm() > 0) {
    // Stop just short of the contact (1 cm back along the motion).
    const double back = std::min(fraction, 0.01 / displacement.norm());
    fraction -= back;
    to = from + fraction * displacement;
  }
  state_.position = to;
  state_.yaw_rad = yaw_rad;
  state_.collision = collided || outside;
  state_.out_of_bounds = outside;
  state_.distance_m += (to - from).norm();
}

Simulator::View Simulator::viewFrom(const StartPose& pose) const { return viewIn(*scene_, config_, pose); }

Eigen::Isometry3d Simulator::basePose() const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = state_.position;
  T.linear() = Eigen::AngleAxisd(state_.yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}

Eigen::Isometry3d Simulator::opticalInCameraLink() {
  // REP 103: optical z forward = link x, optical x right = link -y, optical y down = link -z.
  Eigen::Matrix3d R;
  R << 0, 0, 1,
      -1, 0, 0,
      0, -1, 0;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  return T;
}

Eigen::Isometry3d Simulator::opticalPose() const {
  Eigen::Isometry3d link = Eigen::Isometry3d::Identity();
  link.translation() = config_.camera_offset_m;
  return basePose() * link * opticalInCameraLink();
}

void Simulator::render(float* depth, uint8_t* rgb, PixelHit* hits) const {
  scene_->renderer->render(opticalPose(), config_.camera, depth, rgb, hits);
  if (!rgb) return;
  blurRgb(rgb, config_.camera.width, config_.camera.height, look_.blur_sigma_px);
  const uint64_t noise_seed = (config_.seed * 0x9E3779B97F4A7C15ull) ^ (look_draw_ << 20) ^ state_.step;
  addNoise(rgb, static_cast<size_t>(config_.camera.width) * config_.camera.height * 3, look_.noise_std, noise_seed);
}

void Simulator::renderSensor(uint16_t* sensor_mm, float* true_depth, uint8_t* rgb) const {
  const size_t n = static_cast<size_t>(config_.camera.width) * config_.camera.height;
  float* depth = true_depth;
  if (!depth) {
    sensor_depth_.resize(n);
    depth = sensor_depth_.data();
  }
  sensor_hits_.resize(n);
  render(depth, rgb, sensor_hits_.data());
  // One noise stream per frame: the episode's draw, its step, and the continuous mode's time.
  uint64_t t_bits = 0;
  static_assert(sizeof(t_bits) == sizeof(continuous_time_s_));
  std::memcpy(&t_bits, &continuous_time_s_, sizeof(t_bits));
  const uint64_t frame_seed =
      detail::splitmix64(detail::splitmix64(detail::splitmix64(config_.seed ^ 0xfea3e5ull) + look_draw_) + state_.step) ^ t_bits;
  senseDepth(depth, sensor_hits_.data(), config_.camera.width, config_.camera.height, sensor_,
             scene_->mesh->grid.resolution, detail::splitmix64(config_.seed ^ 0x5a1fe0ull), frame_seed, sensor_mm);
}

}  // namespace uav_dqn::sim

#include "sim/simulator.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "reward/reward.h"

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
  if (!(start_jitter_m >= 0.0 && start_jitter_m <= 100.0))
    throw std::invalid_argument("start_jitter_m must be in [0, 100], got " + std::to_string(start_jitter_m));
  if (!(start_jitter_yaw_deg >= 0.0 && start_jitter_yaw_deg <= 180.0))
    throw std::invalid_argument("start_jitter_yaw_deg must be in [0, 180], got " + std::to_string(start_jitter_yaw_deg));
  appearance.validate();
  randomization.validate();
}

Simulator::Simulator(World world, SimConfig config)
    : world_(std::move(world)), config_(std::move(config)) {
  config_.validate();
  if (!world_.tree) throw WorldError("simulator: world '" + world_.name + "' has no OctoMap");
  auto mesh = std::make_shared<VoxelMesh>(
      VoxelMesh::build(*world_.tree, size_t(1) << 30, world_.unknown_is_occupied ? &world_.known_free : nullptr));
  if (world_.spec) mesh->assignMaterials(*world_.spec);
  mesh_ = mesh;
  renderer_ = std::make_unique<Renderer>(mesh_);
  drawLook(0);
  collision_ = std::make_unique<CollisionWorld>(*mesh_, config_.body_radius_m);

  starts_ = world_.starts;
  for (size_t i = 0; i < starts_.size(); ++i) {
    StartPose& s = starts_[i];
    char where[160];
    std::snprintf(where, sizeof where, "world '%s': start %zu at (%.2f, %.2f, %.2f)", world_.name.c_str(), i,
                  s.position.x(), s.position.y(), s.position.z());
    if (collision_->blocked(s.position)) throw WorldError(std::string(where) + " is inside or touching an obstacle");
    if (std::isnan(s.yaw_rad)) s.yaw_rad = mostOpenYaw(s.position);
    const double view = viewFrom(s).view_m;
    if (view < config_.start_min_view_m) {
      char what[200];
      std::snprintf(what, sizeof what,
                    ", yaw %.1f deg, sees only %.2f m ahead (the reward's central view; start_min_view_m = %.2f): "
                    "its first steps would crash; turn it (yaw_deg: auto picks the most open heading) or move it",
                    s.yaw_rad * 180.0 / M_PI, view, config_.start_min_view_m);
      throw WorldError(where + std::string(what));
    }
  }
  if (starts_.empty()) {
    // Seeded free poses with clearance of three body radii.
    std::mt19937_64 gen(config_.seed ^ 0x5eedull);
    const Eigen::AlignedBox3d& b = world_.bounds;
    const double clearance = 3.0 * config_.body_radius_m;
    for (int tries = 0; tries < 200000 && static_cast<int>(starts_.size()) < config_.generated_starts; ++tries) {
      Eigen::Vector3d p;
      for (int a = 0; a < 3; ++a)
        p[a] = std::uniform_real_distribution<double>(b.min()[a] + clearance, b.max()[a] - clearance)(gen);
      bool free = !collision_->blocked(p);
      for (int a = 0; a < 3 && free; ++a)
        for (double s : {-1.0, 1.0}) free = free && !collision_->blocked(p + s * clearance * Eigen::Vector3d::Unit(a));
      if (!free) continue;
      (void)std::uniform_real_distribution<double>(-M_PI, M_PI)(gen);  // the heading once drawn here
      const StartPose start{p, mostOpenYaw(p), 0.0};
      if (viewFrom(start).view_m >= config_.start_min_view_m) starts_.push_back(start);
    }
    if (starts_.empty())
      throw WorldError("world '" + world_.name + "': no free start pose found inside its bounds" +
                       (world_.unknown_is_occupied
                            ? std::string(" (its unknown space counts as occupied: a map without observed free space "
                                          "needs unknown_space:=free)")
                            : std::string()));
  }
  state_.position = starts_.front().position;
  state_.yaw_rad = starts_.front().yaw_rad;
}

const DroneState& Simulator::reset(int start_index) {
  if (start_index >= static_cast<int>(starts_.size()))
    throw std::out_of_range("start_index " + std::to_string(start_index) + " is out of range: the world has " +
                            std::to_string(starts_.size()) + " start poses");
  if (start_index < 0) return resetDrawn(state_.episode + 1ull);
  resetTo(starts_[start_index]);
  reach_m_ = starts_[start_index].reach_m;
  return state_;
}

StartPose Simulator::drawStart(uint64_t draw) const {
  // SplitMix64 of (seed, draw): independent streams per draw, no state carried between resets.
  uint64_t z = config_.seed * 0x9E3779B97F4A7C15ull + (draw + 1) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  std::mt19937_64 gen(z ^ (z >> 31));
  const StartPose& base = starts_[std::uniform_int_distribution<size_t>(0, starts_.size() - 1)(gen)];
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
    if (world_.bounds.contains(p.position) && !collision_->blocked(p.position) &&
        viewFrom(p).view_m >= config_.start_min_view_m)
      return p;
  }
  return base;
}

const DroneState& Simulator::resetDrawn(uint64_t draw) {
  const StartPose p = drawStart(draw);
  resetTo(p);
  reach_m_ = p.reach_m;
  drawLook(draw);
  return state_;
}

void Simulator::drawLook(uint64_t draw) {
  look_ = drawAppearance(config_.appearance, config_.randomization, config_.seed, draw, mesh_->materials.size());
  look_draw_ = draw;
  renderer_->setAppearance(look_);
}

const DroneState& Simulator::resetTo(const StartPose& pose) {
  if (!pose.position.allFinite() || !std::isfinite(pose.yaw_rad))
    throw std::invalid_argument("reset pose is not finite");
  if (!world_.bounds.contains(pose.position)) throw std::invalid_argument("reset pose lies outside the world's bounds");
  if (collision_->blocked(pose.position)) throw std::invalid_argument("reset pose is inside or touching an obstacle");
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
  const Eigen::Vector3d from = state_.position;
  Eigen::Vector3d to = from + m.displacement;
  bool collided = false, outside = false;
  // Leaving the bounds: stop where the motion crosses them.
  double fraction = 1.0;
  const Eigen::AlignedBox3d& b = world_.bounds;
  for (int a = 0; a < 3; ++a) {
    const double d = m.displacement[a];
    if (to[a] > b.max()[a]) fraction = std::min(fraction, (b.max()[a] - from[a]) / d);
    if (to[a] < b.min()[a]) fraction = std::min(fraction, (b.min()[a] - from[a]) / d);
  }
  if (fraction < 1.0) {
    outside = true;
    fraction = std::max(0.0, fraction);
  }
  const CollisionWorld::Sweep sweep = collision_->sweep(from, from + fraction * m.displacement);
  if (sweep.hit) {
    collided = true;
    fraction *= sweep.fraction;
  }
  if (collided || outside) {
    // Stop just short of the contact.
    const double back = std::min(fraction, 0.01 / config_.actions.step_m);
    fraction -= back;
    to = from + fraction * m.displacement;
  }
  state_.position = to;
  state_.yaw_rad = m.yaw_rad;
  state_.step += 1;
  state_.last_action = action;
  state_.collision = collided || outside;
  state_.out_of_bounds = outside;
  state_.distance_m += (to - from).norm();
  state_.tick += 1;
  return state_;
}

Simulator::View Simulator::viewFrom(const StartPose& pose) const {
  const CameraModel& cam = config_.camera;
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  base.translation() = pose.position;
  base.linear() = Eigen::AngleAxisd(pose.yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Eigen::Isometry3d link = Eigen::Isometry3d::Identity();
  link.translation() = config_.camera_offset_m;
  std::vector<float> depth(static_cast<size_t>(cam.width) * cam.height);
  renderer_->render(base * link * opticalInCameraLink(), cam, depth.data(), nullptr);
  const reward::DepthReward score{reward::RewardConfig{}};
  View v;
  v.view_m = score.compute(depth.data(), cam.width, cam.height, cam.width).depth_score * score.config().thresh_m;
  size_t none = 0;
  for (float d : depth) none += std::isnan(d);
  v.no_hit_fraction = static_cast<double>(none) / depth.size();
  return v;
}

double Simulator::mostOpenYaw(const Eigen::Vector3d& position) const {
  double best = 0.0, best_view = -1.0;
  for (int k = 0; k < 16; ++k) {
    const double yaw = -M_PI + k * M_PI / 8;
    const double view = viewFrom({position, yaw, 0.0}).view_m;
    if (view > best_view + 1e-9) best = yaw, best_view = view;
  }
  return best;
}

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
  renderer_->render(opticalPose(), config_.camera, depth, rgb, hits);
  if (!rgb) return;
  blurRgb(rgb, config_.camera.width, config_.camera.height, look_.blur_sigma_px);
  const uint64_t noise_seed = (config_.seed * 0x9E3779B97F4A7C15ull) ^ (look_draw_ << 20) ^ state_.step;
  addNoise(rgb, static_cast<size_t>(config_.camera.width) * config_.camera.height * 3, look_.noise_std, noise_seed);
}

}  // namespace uav_dqn::sim

// The training's per-step work without ROS, for the benches: render, reward, the actor's core and
// the replay, in one process (pipeline_bench: the ROS transport's share; world_set_bench: what
// switching worlds costs).
#pragma once

#include <chrono>
#include <stdexcept>
#include <string>
#include <vector>

#include "actor/actor_core.h"
#include "learner/dqn.h"
#include "reward/reward.h"
#include "sim/simulator.h"

namespace uav_dqn::bench {

inline double nowSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// The sim as train.launch runs it by default: the paper's camera (config/camera/pedra.yaml: 320 x
// 180) and a look drawn per episode (config/appearance/randomized.yaml).
inline sim::SimConfig trainingSim() {
  sim::SimConfig c;
  c.camera.width = 320, c.camera.height = 180;
  c.randomization = sim::loadAppearanceRanges(std::string(UAV_DQN_SOURCE_DIR) + "/config/appearance/randomized.yaml");
  return c;
}

// The actor's and the learner's per-step work of the random phase, in one process: the same
// ActorCore as the actor node, the same replay as the learner.
inline double inProcessStepsPerSecond(sim::Simulator& sim, const learner::LearnerConfig& cfg, int steps) {
  reward::DepthReward reward(reward::RewardConfig{});
  actor::ActorConfig ac;
  ac.seed = 1;
  actor::ActorCore core(cfg, ac);
  learner::ReplayBuffer replay(learner::replayLayout(cfg), cfg.network.input_size * cfg.network.input_size * cfg.network.channels(),
                               cfg.network.recurrent ? cfg.network.lstm_units : 0);
  const sim::CameraModel& cam = sim.config().camera;
  std::vector<float> depth(cam.width * cam.height);
  std::vector<uint8_t> rgb(cam.width * cam.height * 3);
  sim.reset(-1);
  core.startEpisode();
  const double t0 = nowSeconds();
  for (int i = 0; i < steps; ++i) {
    sim.render(depth.data(), rgb.data());
    const reward::RewardResult r = reward.compute(depth.data(), cam.width, cam.height, cam.width);
    actor::Observation o;
    o.episode = sim.state().episode, o.step = sim.state().step;
    o.rgb = rgb.data(), o.rgb_bytes = rgb.size(), o.width = cam.width, o.height = cam.height, o.row_bytes = cam.width * 3;
    // The depth image as the actor node gets it (32FC1 metres): a network that sees depth needs it.
    o.depth = actor::ImageView{reinterpret_cast<const uint8_t*>(depth.data()), depth.size() * sizeof(float), cam.width,
                               cam.height, cam.width * static_cast<int>(sizeof(float))};
    o.reward = r.reward, o.crash = r.crash, o.collision = sim.state().collision, o.position = sim.state().position;
    o.wall_time_s = nowSeconds();
    const actor::Decision d = core.step(o);
    if (d.kind == actor::Decision::Kind::kIgnore) throw std::logic_error("in-process steps: an episode was not started");
    learner::ObservationRecord rec;
    rec.episode = o.episode, rec.step = o.step, rec.pixels = d.frame->data(), rec.reward = d.reward;
    rec.terminal = d.terminal, rec.truncated = d.truncated, rec.action = d.action;
    if (!d.h.empty()) rec.h = d.h.data(), rec.c = d.c.data();
    replay.add(rec);
    if (d.kind == actor::Decision::Kind::kEnd) sim.reset(-1), core.startEpisode();
    else sim.step(d.action);
  }
  return steps / (nowSeconds() - t0);
}

}  // namespace uav_dqn::bench

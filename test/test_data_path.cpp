// The path that turns flights into training data, end to end on the cores and the message
// conversions (no master): scripted episodes with known rewards, a crash, a collision and a
// timeout go through the actor's core (ActorCore), the Experience message the actor node publishes
// (ActorRos::experienceOf), the learner node's intake conversion (LearnerRos::recordOf) and the
// learner's replay; what the replay samples must be exactly what happened.
#include <gtest/gtest.h>

#include <map>
#include <memory>
#include <random>
#include <set>

#include "actor/actor_core.h"
#include "actor/actor_ros.h"
#include "learner/learner_ros.h"
#include "uav_dqn/Action.h"

using namespace uav_dqn;

namespace {

constexpr int kInput = 64, kCamera = 128;

// A camera image of one colour that names (agent, episode, step): the frame's first pixel after
// the resize must carry the same colour.
std::vector<uint8_t> cameraImage(int agent, uint32_t episode, uint32_t step) {
  std::vector<uint8_t> px(static_cast<size_t>(kCamera) * kCamera * 3);
  for (size_t i = 0; i < px.size(); i += 3)
    px[i] = static_cast<uint8_t>(40 * agent + 1), px[i + 1] = static_cast<uint8_t>(episode), px[i + 2] = static_cast<uint8_t>(step);
  return px;
}

struct Step {
  float reward;       // earned by the previous action, arriving with this observation
  bool crash, collision;
};

struct Truth {
  float reward_into_next = 0;  // the reward stored with the next frame
  bool terminal = false;       // the next frame ends the episode by a crash or collision
  bool has_next = false;
  std::vector<float> h, c;     // the LSTM state before this frame
};

learner::LearnerConfig config() {
  learner::LearnerConfig c;
  c.network.input_size = kInput, c.network.num_actions = 25, c.network.lstm_units = 16, c.network.fc_units = 32;
  c.network.feature_noise_std = 0;
  c.replay.capacity = 200, c.replay.prioritized = false, c.replay.stored_state = true;
  c.replay.sequence_length = 1, c.replay.burn_in = 0;
  c.update.batch_size = 8;
  c.exploration.wait_before_train = 0, c.exploration.saturation = 10;
  return c;
}

}  // namespace

TEST(DataPath, ActorCoreToReplayKeepsRewardsFlagsAndStates) {
  const learner::LearnerConfig cfg = config();
  learner::DqnLearner learner(cfg);
  std::map<std::tuple<int, uint32_t, uint32_t>, Truth> truth;  // (agent, episode, step)
  // Two agents, each: episode 1 crashes at step 3, episode 2 collides at step 1, episode 3 times
  // out at step 4 (max_steps 4: truncated, bootstrapped), episode 4 reaches the distance cap.
  // The reward node scores a start's view too (0.9 here): that reward belongs to no transition, and
  // the Experience of step 0 carries 0 (msg/Experience.msg).
  const std::vector<std::vector<Step>> episodes = {
      {{0.9f, false, false}, {0.5f, false, false}, {0.25f, false, false}, {-1.0f, true, false}},
      {{0.9f, false, false}, {0.75f, false, true}},
      {{0.9f, false, false}, {0.1f, false, false}, {0.2f, false, false}, {0.3f, false, false}, {0.4f, false, false}},
      {{0.9f, false, false}, {0.6f, false, false}, {0.7f, false, false}}};
  // The agents take their steps in turn (agent 0's step t, then agent 1's), with the same episode
  // and step numbers: only the agent id keeps their transitions apart in the learner.
  std::vector<std::unique_ptr<actor::ActorCore>> cores;
  std::vector<std::unique_ptr<learner::Policy>> references;  // the same weights, fed the same frames, reset by the test
  std::vector<learner::RecurrentState> reference_states(2);
  const std::string weights = learner.exportPolicy();
  for (int agent = 0; agent < 2; ++agent) {
    actor::ActorConfig ac;
    ac.limits.max_steps = 4;
    ac.seed = static_cast<uint64_t>(agent);
    cores.push_back(std::make_unique<actor::ActorCore>(cfg, ac));
    cores.back()->loadWeights(weights, 0);
    references.push_back(std::make_unique<learner::Policy>(cfg.network, 0));
    references.back()->loadWeights(weights);
  }
  const size_t units = static_cast<size_t>(cfg.network.lstm_units);
  auto values = [&](const at::Tensor& t) {
    if (!t.defined()) return std::vector<float>(units, 0.0f);  // zero at an episode's start
    const at::Tensor f = t.flatten().contiguous();
    return std::vector<float>(f.data_ptr<float>(), f.data_ptr<float>() + f.numel());
  };
  for (uint32_t e = 0; e < episodes.size(); ++e) {
    const uint32_t episode = e + 1;
    for (int agent = 0; agent < 2; ++agent) {
      cores[agent]->limits().distance_cap_m = episode == 4 ? 0.75 : 0.0;  // two steps of 0.4 m reach it
      cores[agent]->startEpisode();
      reference_states[agent] = {};
    }
    for (uint32_t t = 0; t < episodes[e].size(); ++t)
      for (int agent = 0; agent < 2; ++agent) {
        actor::ActorCore& core = *cores[agent];
        const std::vector<uint8_t> px = cameraImage(agent, episode, t);
        actor::Observation o;
        o.episode = episode, o.step = t, o.rgb = px.data(), o.rgb_bytes = px.size();
        o.width = o.height = kCamera, o.row_bytes = kCamera * 3;
        o.reward = episodes[e][t].reward, o.crash = episodes[e][t].crash, o.collision = episodes[e][t].collision;
        o.position = Eigen::Vector3d(0.4 * t, 0, 1);
        Truth& now = truth[{agent, episode, t}];
        // The state before this frame, computed without the actor: a policy fed this episode's
        // frames from a reset at its start.
        now.h = values(reference_states[agent].h), now.c = values(reference_states[agent].c);
        const actor::Decision d = core.step(o);
        ASSERT_NE(d.kind, actor::Decision::Kind::kIgnore);
        ASSERT_TRUE(d.has_experience);
        if (d.kind == actor::Decision::Kind::kAct) references[agent]->act(d.frame->data(), reference_states[agent], 1.0, false);
        if (t > 0) {
          Truth& before = truth[{agent, episode, t - 1}];
          before.has_next = true, before.reward_into_next = episodes[e][t].reward;
          before.terminal = episodes[e][t].crash || episodes[e][t].collision;
        }
        // Where the episode ends, as scripted.
        const bool last = t + 1 == episodes[e].size();
        ASSERT_EQ(d.kind == actor::Decision::Kind::kEnd, last) << "episode " << episode << " step " << t;
        if (last) {
          const actor::EndReason expected = e == 0   ? actor::EndReason::kCrash
                                            : e == 1 ? actor::EndReason::kCollision
                                            : e == 2 ? actor::EndReason::kTimeout
                                                     : actor::EndReason::kDistance;
          EXPECT_EQ(d.end, expected) << "episode " << episode;
          EXPECT_EQ(d.terminal, e <= 1) << "episode " << episode;
          EXPECT_EQ(d.truncated, e >= 2) << "episode " << episode;
        }
        // Through the messages, as the nodes do.
        StepReward r;
        r.episode = episode, r.step = t;
        sensor_msgs::Image image;
        const Experience msg = ActorRos::experienceOf(d, r, image, "uav" + std::to_string(agent), cfg.network, 0);
        EXPECT_EQ(msg.action == Experience::NO_ACTION, last);
        EXPECT_FLOAT_EQ(msg.reward, t == 0 ? 0.0f : episodes[e][t].reward) << "episode " << episode << " step " << t;
        EXPECT_EQ(msg.recurrent_h, now.h) << "h sent with a frame is not the state before it (episode " << episode
                                          << ", step " << t << ")";
        EXPECT_EQ(msg.recurrent_c, now.c) << "c sent with a frame is not the state before it (episode " << episode
                                          << ", step " << t << ")";
        EXPECT_TRUE(LearnerRos::checkExperience(msg, cfg.network).empty()) << LearnerRos::checkExperience(msg, cfg.network);
        learner.observe(LearnerRos::recordOf(agent, msg));
      }
  }
  // The states are not all zero: a check of zeros against zeros would prove nothing.
  EXPECT_NE(truth.at({0, 1, 2}).h, std::vector<float>(units, 0.0f));
  EXPECT_NE(truth.at({0, 1, 2}).c, std::vector<float>(units, 0.0f));

  // Every sampled transition is what happened: its reward, its terminal flag, its start state.
  std::mt19937_64 rng(3);
  std::set<std::tuple<int, uint32_t, uint32_t>> seen;
  std::set<int> agents;
  const size_t frame_bytes = static_cast<size_t>(kInput) * kInput * 3;
  for (int draw = 0; draw < 200; ++draw) {
    const learner::SequenceBatch b = learner.replay().sample(8, 1.0, rng);
    for (int i = 0; i < b.n; ++i) {
      const uint8_t* f = &b.frames[static_cast<size_t>(i) * frame_bytes];  // frame 0: the start
      const uint8_t* g = &b.frames[(static_cast<size_t>(b.n) + i) * frame_bytes];  // frame 1: the next
      const int agent = (f[0] - 1) / 40;
      const std::tuple<int, uint32_t, uint32_t> key{agent, f[1], f[2]};
      ASSERT_TRUE(truth.count(key)) << "a frame that was never observed";
      const Truth& t = truth.at(key);
      ASSERT_TRUE(t.has_next) << "an episode's last frame was sampled as a start";
      EXPECT_EQ((g[0] - 1) / 40, agent) << "a transition links one agent's frame to another's";
      EXPECT_EQ(g[1], f[1]) << "a transition crosses episodes";
      EXPECT_EQ(g[2], f[2] + 1) << "the next frame is not the next step";
      // The resize keeps the colour exactly (a plain image), on every pixel.
      for (size_t k = 0; k < frame_bytes; k += 997) EXPECT_EQ(f[k], f[k % 3]);
      EXPECT_FLOAT_EQ(b.rewards[i], t.reward_into_next);
      EXPECT_EQ(b.terminals[i] > 0, t.terminal);
      EXPECT_EQ(b.mask[i], 1.0f);
      const std::vector<float> h0(b.h0.begin() + i * b.state_size, b.h0.begin() + (i + 1) * b.state_size);
      EXPECT_EQ(h0, t.h) << "the update starts from another h than the one stored";
      const std::vector<float> c0(b.c0.begin() + i * b.state_size, b.c0.begin() + (i + 1) * b.state_size);
      EXPECT_EQ(c0, t.c) << "the update starts from another c than the one stored";
      seen.insert(key);
      agents.insert(agent);
    }
  }
  // All 2 x (3 + 1 + 4 + 2) transitions were sampled; the replay holds both agents'.
  EXPECT_EQ(seen.size(), 20u);
  EXPECT_EQ(agents, (std::set<int>{0, 1}));
  // And they train: an update runs on them.
  EXPECT_TRUE(std::isfinite(learner.update().loss));
}

// A network that sees depth (network.input depth): the actor's core turns the depth image into the
// frame (as the reward reads the depth), the Experience carries it as mono8 at the input size, the
// learner's intake takes it and refuses it for an RGB network, and the replay holds its bytes.
TEST(DataPath, DepthObservationsReachTheReplayAsTheNetworkSeesThem) {
  learner::LearnerConfig cfg = config();
  cfg.network.input = "depth";
  actor::ActorConfig ac;
  ac.seed = 1;
  actor::ActorCore core(cfg, ac);
  learner::DqnLearner learner(cfg);
  const std::vector<uint8_t> rgb(static_cast<size_t>(kCamera) * kCamera * 3, 90);
  for (uint32_t t = 0; t < 3; ++t) {
    const std::vector<float> depth(static_cast<size_t>(kCamera) * kCamera, 4.0f * (t + 1));  // 4, 8, 12 m
    actor::Observation o;
    o.episode = 1, o.step = t, o.rgb = rgb.data(), o.rgb_bytes = rgb.size();
    o.width = o.height = kCamera, o.row_bytes = kCamera * 3;
    o.depth = actor::ImageView{reinterpret_cast<const uint8_t*>(depth.data()), depth.size() * 4, kCamera, kCamera, kCamera * 4};
    o.reward = 0.5f, o.position = Eigen::Vector3d(0.4 * t, 0, 1);
    const actor::Decision d = core.step(o);
    ASSERT_TRUE(d.has_experience);
    ASSERT_EQ(d.frame->size(), static_cast<size_t>(kInput) * kInput);
    const uint8_t want = static_cast<uint8_t>(std::lround(255.0 * 4.0 * (t + 1) / cfg.network.depth_max_m));
    for (const uint8_t v : *d.frame) ASSERT_EQ(v, want) << "step " << t;
    StepReward r;
    r.episode = 1, r.step = t;
    const Experience msg = ActorRos::experienceOf(d, r, sensor_msgs::Image(), "uav0", cfg.network, 0);
    EXPECT_EQ(msg.observation.encoding, "mono8");
    EXPECT_EQ(msg.observation.step, static_cast<uint32_t>(kInput));
    EXPECT_TRUE(LearnerRos::checkExperience(msg, cfg.network).empty()) << LearnerRos::checkExperience(msg, cfg.network);
    EXPECT_FALSE(LearnerRos::checkExperience(msg, config().network).empty()) << "an RGB network took a depth frame";
    learner.observe(LearnerRos::recordOf(0, msg));
  }
  std::mt19937_64 rng(1);
  const learner::SequenceBatch b = learner.replay().sample(4, 1.0, rng);
  ASSERT_EQ(b.frames.size() % (static_cast<size_t>(kInput) * kInput), 0u);
  EXPECT_TRUE(b.frames[0] == 51 || b.frames[0] == 102) << int(b.frames[0]);  // a start: 4 m or 8 m
  // Without the depth image the core refuses the observation instead of guessing.
  actor::ActorCore blind(cfg, ac);
  actor::Observation o;
  o.episode = 1, o.step = 0, o.rgb = rgb.data(), o.rgb_bytes = rgb.size(), o.width = o.height = kCamera, o.row_bytes = kCamera * 3;
  EXPECT_THROW(blind.step(o), std::invalid_argument);
}

// Demonstrations (the algorithm's demonstrations section): an exploring network's episode is the
// rule's with the configured share, each of its actions the rule's (while the network still sees
// every frame), sent as SOURCE_SCRIPTED and marked in the replay as it happened; none after
// `until` iterations, and a greedy actor (an evaluation) never demonstrates.
TEST(DataPath, DemonstrationEpisodesFlyTheRuleAndReachTheReplayMarked) {
  learner::LearnerConfig cfg = config();
  cfg.demonstrations.episode_share = 0.5, cfg.demonstrations.until = 120;
  learner::DqnLearner learner(cfg);
  actor::ActorConfig ac;
  ac.seed = 4, ac.limits.max_steps = 3;
  actor::ActorConfig greedy = ac;
  greedy.greedy = true;
  actor::ActorCore core(cfg, ac), evaluation(cfg, greedy);
  core.loadWeights(learner.exportPolicy(), 0);
  evaluation.loadWeights(learner.exportPolicy(), 0);
  std::map<uint32_t, bool> demonstrated;  // episode -> flown by the rule
  for (uint32_t episode = 1; episode <= 80; ++episode) {
    core.startEpisode(), evaluation.startEpisode();
    EXPECT_FALSE(evaluation.demonstrating());
    demonstrated[episode] = core.demonstrating();
    for (uint32_t t = 0; t <= 3; ++t) {
      const std::vector<uint8_t> px = cameraImage(0, episode, t);
      actor::Observation o;
      o.episode = episode, o.step = t, o.rgb = px.data(), o.rgb_bytes = px.size();
      o.width = o.height = kCamera, o.row_bytes = kCamera * 3, o.reward = 0.1f;
      o.position = Eigen::Vector3d(0.1 * t, 0, 1);
      o.reference_action = static_cast<int>((7 * episode + t) % 25);  // the rule's, for this frame
      const actor::Decision d = core.step(o);
      ASSERT_TRUE(d.has_experience);
      if (d.kind == actor::Decision::Kind::kAct) {
        EXPECT_EQ(d.demonstration, demonstrated[episode]) << "episode " << episode;
        if (d.demonstration) EXPECT_EQ(d.action, o.reference_action) << "episode " << episode << " step " << t;
        EXPECT_EQ(ActorRos::actionSource(actor::PolicyKind::kNetwork, d) == Action::SOURCE_SCRIPTED, d.demonstration);
        EXPECT_FALSE(evaluation.step(o).demonstration);
      }
      StepReward r;
      r.episode = episode, r.step = t;
      Experience msg = ActorRos::experienceOf(d, r, sensor_msgs::Image(), "uav0", cfg.network, 0);
      msg.action_source = ActorRos::actionSource(actor::PolicyKind::kNetwork, d);  // as the node sends it
      learner.observe(LearnerRos::recordOf(0, msg));
    }
  }
  // Episodes of 3 actions: the first 40 start before iteration 120, about half of them the rule's.
  int before = 0, after = 0;
  for (const auto& [episode, rule] : demonstrated) (episode <= 40 ? before : after) += rule;
  EXPECT_GE(before, 12);
  EXPECT_LE(before, 28);
  EXPECT_EQ(after, 0);
  EXPECT_EQ(ActorRos::actionSource(actor::PolicyKind::kReference, actor::Decision{}), Action::SOURCE_SCRIPTED);
  // The replay marks exactly the rule's transitions (the frame's second colour names the episode).
  std::mt19937_64 rng(3);
  int marked = 0;
  const size_t frame_bytes = static_cast<size_t>(kInput) * kInput * 3;
  for (int draw = 0; draw < 100; ++draw) {
    const learner::SequenceBatch b = learner.replay().sample(8, 1.0, rng);
    for (int i = 0; i < b.n; ++i) {
      const uint32_t episode = b.frames[static_cast<size_t>(i) * frame_bytes + 1];
      ASSERT_TRUE(demonstrated.count(episode));
      EXPECT_EQ(b.demonstrations[i] > 0, demonstrated[episode]) << "episode " << episode;
      marked += b.demonstrations[i] > 0;
    }
  }
  EXPECT_GT(marked, 0);
}

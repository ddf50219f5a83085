// Learner core with networks: Double DQN targets, burn-in, learning on small image tasks,
// checkpoints and exported policies, determinism.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

#include "learner/dqn.h"

using namespace uav_dqn::learner;
namespace fs = std::filesystem;

namespace {

constexpr int kSize = 64;  // the smallest convenient input of the C3F2 backbone (it needs 55)

LearnerConfig small(bool improved) {
  LearnerConfig c;
  c.name = improved ? "improved" : "traditional";
  c.network.input_size = kSize;
  c.network.num_actions = 3;
  c.network.recurrent = improved;
  c.network.lstm_units = 32;
  c.network.fc_units = 64;
  c.network.feature_noise_std = improved ? 0.1 : 0.0;
  c.network.feature_noise_until = 200;
  c.replay.capacity = 2000;
  c.replay.prioritized = improved;
  c.replay.beta_anneal_updates = 300;
  c.update.batch_size = 32;
  c.update.learning_rate = 1e-3;
  c.update.target_update_interval = 50;
  c.update.gamma = 0.9;
  c.exploration.wait_before_train = 0;
  c.exploration.saturation = 100;
  c.seed = 3;
  return c;
}

// A plain coloured image with a little noise; colour k in {0, 1, 2} or grey (k = 3).
std::vector<uint8_t> image(int k, int size, std::mt19937_64& rng) {
  static const uint8_t colours[4][3] = {{220, 40, 40}, {40, 200, 60}, {50, 60, 230}, {128, 128, 128}};
  std::vector<uint8_t> px(static_cast<size_t>(size) * size * 3);
  for (size_t i = 0; i < px.size(); ++i)
    px[i] = static_cast<uint8_t>(std::clamp<int>(colours[k][i % 3] + static_cast<int>(rng() % 31) - 15, 0, 255));
  // A bright square in a corner that moves with k, so that per-image standardisation keeps a cue.
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x)
      for (int ch = 0; ch < 3; ++ch) px[((y + 4 * (k % 2)) * size + x + 8 * (k / 2)) * 3 + ch] = 255;
  return px;
}

// One-step episodes: colour k, action k % 3 (or k % 2), reward `reward`, then the terminal frame.
void fillOneStepEpisodes(DqnLearner& l, uint32_t episodes, int actions, float reward, std::mt19937_64& rng) {
  for (uint32_t e = 0; e < episodes; ++e) {
    const auto px = image(static_cast<int>(e % 3), kSize, rng), end = image(3, kSize, rng);
    ObservationRecord o;
    o.episode = e, o.pixels = px.data(), o.action = static_cast<int>(e % actions);
    l.observe(o);
    o.step = 1, o.pixels = end.data(), o.action = -1, o.reward = reward, o.terminal = true;
    l.observe(o);
  }
}

std::string tmpFile(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("uav_dqn_test_learner_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return (dir / name).string();
}

}  // namespace

TEST(DoubleDqn, TargetsByHand) {
  // Two next states, three actions. Online picks the argmax, the target network evaluates it.
  const torch::Tensor q_online = torch::tensor({{1.0f, 3.0f, 2.0f}, {5.0f, 0.0f, 1.0f}});
  const torch::Tensor q_target = torch::tensor({{10.0f, 20.0f, 30.0f}, {7.0f, 100.0f, 9.0f}});
  const torch::Tensor r = torch::tensor({1.0f, -1.0f});
  const torch::Tensor terminal = torch::tensor({0.0f, 1.0f});
  const torch::Tensor y = doubleDqnTargets(q_online, q_target, r, terminal, 0.9);
  EXPECT_NEAR(y[0].item<float>(), 1.0f + 0.9f * 20.0f, 1e-5);  // argmax online = 1 -> Q_target = 20 (not 30)
  EXPECT_NEAR(y[1].item<float>(), -1.0f, 1e-6);                 // terminal: no bootstrap
  // A truncated transition is not terminal: it bootstraps.
  const torch::Tensor y2 = doubleDqnTargets(q_online, q_target, r, torch::zeros({2}), 0.5);
  EXPECT_NEAR(y2[1].item<float>(), -1.0f + 0.5f * 7.0f, 1e-5);
}

TEST(Network, ShapesAndBurnInCarriesNoGradient) {
  NetworkConfig c;
  c.input_size = kSize, c.num_actions = 4, c.lstm_units = 16, c.fc_units = 8;
  QNetwork net(c);
  const torch::Tensor x = torch::randn({5, 2, 3, kSize, kSize}).requires_grad_(true);
  RecurrentState state;
  const torch::Tensor reset = torch::zeros({5, 2}, torch::kBool).index_put_({0}, true);
  const torch::Tensor q = net->forward(x, state, false, reset, {}, 2);
  EXPECT_EQ(q.sizes(), (std::vector<int64_t>{5, 2, 4}));
  EXPECT_EQ(state.h.sizes(), (std::vector<int64_t>{1, 2, 16}));
  q.slice(0, 2, 5).sum().backward();
  EXPECT_EQ(x.grad().slice(0, 0, 2).abs().sum().item<float>(), 0.0f);  // burn-in frames: no gradient
  EXPECT_GT(x.grad().slice(0, 2, 5).abs().sum().item<float>(), 0.0f);
  // The fused unroll and the step-by-step one agree.
  RecurrentState a, b;
  torch::NoGradGuard no_grad;
  const torch::Tensor fused = net->forward(x, a, false);
  const torch::Tensor stepped = net->forward(x, b, false, reset, {}, 0);
  EXPECT_TRUE(torch::allclose(fused, stepped, 1e-5, 1e-6));
  // Per-image standardisation.
  const torch::Tensor img = torch::randint(0, 255, {2, 8, 8, 3}).to(torch::kUInt8);
  const torch::Tensor p = preprocess(img);
  EXPECT_EQ(p.sizes(), (std::vector<int64_t>{2, 3, 8, 8}));
  EXPECT_NEAR(p[0].mean().item<float>(), 0.0f, 1e-5);
  EXPECT_NEAR(p[1].std(false).item<float>(), 1.0f, 1e-3);
}

namespace {

// Contextual bandit: the image's colour k names the best action; reward 1 for it, else 0.
double trainBandit(bool improved, int updates) {
  DqnLearner learner(small(improved));
  std::mt19937_64 rng(7);
  uint32_t episode = 0;
  auto play = [&](int k, int action) {
    const auto px0 = image(k, kSize, rng), px1 = image(3, kSize, rng);
    ObservationRecord o;
    o.episode = ++episode, o.step = 0, o.pixels = px0.data(), o.action = action;
    learner.observe(o);
    o.step = 1, o.pixels = px1.data(), o.action = -1, o.reward = action == k ? 1.0f : 0.0f, o.terminal = true;
    learner.observe(o);
  };
  for (int i = 0; i < 600; ++i) play(static_cast<int>(rng() % 3), static_cast<int>(rng() % 3));
  for (int u = 0; u < updates; ++u) learner.update();
  Policy policy(learner.config().network, 1);
  policy.loadWeights(learner.exportPolicy());
  int right = 0;
  for (int i = 0; i < 300; ++i) {
    const int k = static_cast<int>(rng() % 3);
    RecurrentState s;
    right += policy.act(image(k, kSize, rng).data(), s, 1.0, false).action == k;
  }
  return right / 300.0;
}

// Memory task: step 0 shows cue k in {0, 1}, step 1 a grey image; at step 1 action k earns 1.
// Without memory no policy can do better than chance (0.5) at step 1.
double trainMemory(bool improved, int updates) {
  LearnerConfig c = small(improved);
  c.network.num_actions = 2;
  if (improved) c.replay.sequence_length = 2;
  DqnLearner learner(c);
  std::mt19937_64 rng(9);
  uint32_t episode = 0;
  for (int i = 0; i < 800; ++i) {
    const int k = static_cast<int>(rng() % 2), a1 = static_cast<int>(rng() % 2);
    const auto cue = image(k, kSize, rng), grey = image(3, kSize, rng), end = image(3, kSize, rng);
    ObservationRecord o;
    o.episode = ++episode, o.step = 0, o.pixels = cue.data(), o.action = static_cast<int>(rng() % 2);
    learner.observe(o);
    o.step = 1, o.pixels = grey.data(), o.action = a1, o.reward = 0.0f;
    learner.observe(o);
    o.step = 2, o.pixels = end.data(), o.action = -1, o.reward = a1 == k ? 1.0f : 0.0f, o.terminal = true;
    learner.observe(o);
  }
  for (int u = 0; u < updates; ++u) learner.update();
  Policy policy(c.network, 1);
  policy.loadWeights(learner.exportPolicy());
  int right = 0;
  for (int i = 0; i < 300; ++i) {
    const int k = static_cast<int>(rng() % 2);
    RecurrentState s;
    policy.act(image(k, kSize, rng).data(), s, 1.0, false);
    right += policy.act(image(3, kSize, rng).data(), s, 1.0, false).action == k;
  }
  return right / 300.0;
}

}  // namespace

TEST(Learning, BothVariantsLearnAContextualBandit) {
  const double traditional = trainBandit(false, 400), improved = trainBandit(true, 400);
  std::printf("bandit accuracy after 400 updates: traditional %.3f, improved %.3f\n", traditional, improved);
  EXPECT_GE(traditional, 0.9);
  EXPECT_GE(improved, 0.9);
}

TEST(Learning, OnlyTheRecurrentVariantSolvesTheMemoryTask) {
  const double traditional = trainMemory(false, 500), improved = trainMemory(true, 500);
  std::printf("memory-task accuracy after 500 updates: traditional %.3f, improved %.3f\n", traditional, improved);
  EXPECT_GE(improved, 0.9);
  EXPECT_LE(traditional, 0.7);
}

TEST(Checkpoint, RoundTripIsExactAndBadFilesAreClearErrors) {
  LearnerConfig c = small(true);
  DqnLearner a(c);
  std::mt19937_64 rng(1);
  fillOneStepEpisodes(a, 100, 3, 1.0f, rng);
  for (int u = 0; u < 20; ++u) a.update();
  const std::string path = tmpFile("a.ckpt");
  a.saveCheckpoint(path, true);
  EXPECT_FALSE(fs::exists(path + ".tmp"));

  // The update after the save, then the same update from the loaded checkpoint (optimizer, replay,
  // sampling and noise random state are all restored).
  const double next_loss = a.update().loss;
  DqnLearner b(c);
  b.loadCheckpoint(path);
  EXPECT_EQ(b.updates(), 20);
  EXPECT_EQ(b.envSteps(), a.envSteps());
  EXPECT_EQ(b.replay().transitions(), a.replay().transitions());
  EXPECT_DOUBLE_EQ(b.update().loss, next_loss);

  // Identical Q-values: both learners after the same update, and the checkpoint file read as a
  // policy against a learner loaded from it.
  const auto px = image(1, kSize, rng);
  auto q = [&](const std::string& weights) {
    Policy p(c.network, 0);
    p.loadWeights(weights);
    RecurrentState s;
    return p.act(px.data(), s, 1.0, false).q;
  };
  EXPECT_EQ(q(a.exportPolicy()), q(b.exportPolicy()));
  DqnLearner loaded(c);
  loaded.loadCheckpoint(path);
  Policy from_file(c.network, 0);
  from_file.loadCheckpointWeights(path);
  RecurrentState s;
  EXPECT_EQ(from_file.act(px.data(), s, 1.0, false).q, q(loaded.exportPolicy()));

  auto error = [&](const std::string& p, DqnLearner& l) {
    try {
      l.loadCheckpoint(p);
    } catch (const CheckpointError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_NE(error(tmpFile("missing.ckpt"), b).find("does not exist"), std::string::npos);
  const std::string corrupt = tmpFile("corrupt.ckpt");
  {
    std::ifstream in(path, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    std::ofstream(corrupt, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  }
  EXPECT_NE(error(corrupt, b).find("corrupt"), std::string::npos);
  std::ofstream(tmpFile("text.ckpt")) << "not a checkpoint";
  EXPECT_NE(error(tmpFile("text.ckpt"), b).find("corrupt"), std::string::npos);
  EXPECT_EQ(b.updates(), 21);  // failed loads changed nothing
  DqnLearner other(small(false));
  EXPECT_NE(error(path, other).find("architecture mismatch"), std::string::npos);
  Policy wrong(small(false).network, 0);
  EXPECT_THROW(wrong.loadWeights(a.exportPolicy()), CheckpointError);
  EXPECT_THROW(wrong.loadWeights("junk"), CheckpointError);
  // An exported policy is small enough for a ROS message.
  EXPECT_LT(a.exportPolicy().size(), 8u << 20);
}

TEST(Determinism, SameSeedSameWeights) {
  auto run = [] {
    DqnLearner l(small(true));
    std::mt19937_64 rng(4);
    fillOneStepEpisodes(l, 80, 2, 0.5f, rng);
    for (int u = 0; u < 10; ++u) l.update();
    std::vector<float> w;
    for (const auto& p : l.online()->parameters()) {
      const torch::Tensor c = p.detach().flatten().contiguous();
      w.insert(w.end(), c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
    }
    return w;
  };
  EXPECT_EQ(run(), run());
}

// Learner core with networks: Double DQN targets, burn-in, learning on small image tasks,
// checkpoints and exported policies, determinism.
#include <gtest/gtest.h>

#include <malloc.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <random>
#include <set>
#include <sstream>

#include "common/process.h"
#include "file_text.h"
#include "learner/adam.h"
#include "learner/checkpoint_file.h"
#include "learner/dqn.h"
#include "learner/lstm.h"
#include "learner/network.h"
#include "learner/network_io.h"

using namespace uav_dqn::learner;
namespace fs = std::filesystem;

namespace {

constexpr int kSize = 55;  // the smallest input of the C3F2 backbone (its VALID 5x5 conv needs 55)

// Explicit precision: `auto` would test float32 on one machine and bfloat16 on another.
LearnerConfig small(bool improved, const std::string& precision = "float32") {
  LearnerConfig c;
  c.name = improved ? "improved" : "traditional";
  c.network.precision = precision;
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

// Both precisions: the burn-in frames run first, without gradient, and the frames after them
// with; every parameter must still get its gradient (in bfloat16 the burn-in's cast copies of the
// weights once reached the frames with gradient through autocast's cache, and no convolution
// trained: issue 32).
TEST(Network, ShapesAndBurnInCarriesNoGradient) {
  for (const char* precision : {"float32", "bfloat16"}) {
    SCOPED_TRACE(precision);
    // 64 hidden units, not 8: with 8 all of fc1's ReLUs were off for every frame on some draws
    // (1 in 61 seeds here; the CI machine's CPU drew one), and no parameter below them had a
    // gradient. 64 failed in none of 301 seeds. Seeded, so that no other test's draws change it.
    torch::manual_seed(1);
    NetworkConfig c;
    c.input_size = kSize, c.num_actions = 4, c.lstm_units = 16, c.fc_units = 64, c.precision = precision;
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
    for (const auto& item : net->named_parameters()) {
      const torch::Tensor& g = item.value().grad();
      if (!g.defined()) {  // every parameter without one is named, not only the first
        ADD_FAILURE() << item.key() << " got no gradient";
        continue;
      }
      EXPECT_GT(g.abs().sum().item<double>(), 0.0) << item.key();
    }
    // The fused unroll and the step-by-step one agree.
    RecurrentState a, b;
    torch::NoGradGuard no_grad;
    const torch::Tensor fused = net->forward(x, a, false);
    const torch::Tensor stepped = net->forward(x, b, false, reset, {}, 0);
    EXPECT_TRUE(torch::allclose(fused, stepped, 1e-5, 1e-6));
  }
  // Per-image standardisation.
  const torch::Tensor img = torch::randint(0, 255, {2, 8, 8, 3}).to(torch::kUInt8);
  const torch::Tensor p = preprocess(img);
  EXPECT_EQ(p.sizes(), (std::vector<int64_t>{2, 3, 8, 8}));
  EXPECT_NEAR(p[0].mean().item<float>(), 0.0f, 1e-5);
  EXPECT_NEAR(p[1].std(false).item<float>(), 1.0f, 1e-3);
}

// The bfloat16 update's gradients against float32's from the same weights and frames: bfloat16
// keeps 8 significant bits, so a parameter's gradient may differ by some per cent of its size, not
// by its size (a product with the wrong operand, a gradient dropped or doubled). Measured here:
// conv1's weight 9.8 % (its gradient has come back through two bfloat16 layers), the others 0.01-
// 3.8 %.
TEST(Precision, Bfloat16GradientsAgreeWithFloat32) {
  torch::manual_seed(3);
  NetworkConfig c;
  c.input_size = kSize, c.num_actions = 4, c.lstm_units = 64, c.fc_units = 64, c.precision = "float32";
  QNetwork f32(c);
  c.precision = "bfloat16";
  QNetwork b16(c);
  copyWeights(f32, b16);
  const torch::Tensor x = torch::randn({6, 3, 3, kSize, kSize}), weight = torch::randn({6, 3, 4});
  const torch::Tensor reset = torch::zeros({6, 3}, torch::kBool);
  for (QNetwork* net : {&f32, &b16}) {
    RecurrentState state;
    ((*net)->forward(x, state, false, reset, {}, 2, 5) * weight).sum().backward();
  }
  auto grads = b16->named_parameters();
  for (const auto& item : f32->named_parameters()) {
    const torch::Tensor g = item.value().grad(), h = grads[item.key()].grad();
    ASSERT_TRUE(g.defined() && h.defined()) << item.key();
    const double err = (g - h).norm().item<double>() / g.norm().item<double>();
    std::printf("%s: bfloat16 gradient off float32's by %.4f of its norm\n", item.key().c_str(), err);
    EXPECT_LE(err, 0.15) << item.key();
  }
}

TEST(Network, BackboneIsPedrasReluThenPoolInValuesAndGradients) {
  // features() pools before its ReLUs; the reference is PEDRA's order (ReLU, then max-pool), from
  // the same weights. Negative inputs of whole pooling windows are in it (a large negative bias).
  NetworkConfig c;
  c.input_size = kSize, c.num_actions = 3, c.recurrent = false, c.fc_units = 8;
  torch::manual_seed(5);
  QNetwork net(c);
  auto params = net->named_parameters();
  {
    torch::NoGradGuard no_grad;
    params["conv1.bias"].sub_(0.2);
  }
  const torch::Tensor x = torch::randn({4, 3, kSize, kSize});
  auto reference = [&] {
    namespace F = torch::nn::functional;
    torch::Tensor y = F::max_pool2d(torch::relu(torch::conv2d(x, params["conv1.weight"], params["conv1.bias"], 4)),
                                    F::MaxPool2dFuncOptions(3).stride(2));
    y = F::max_pool2d(torch::relu(torch::conv2d(y, params["conv2.weight"], params["conv2.bias"])),
                      F::MaxPool2dFuncOptions(2).stride(2));
    return torch::relu(torch::conv2d(y, params["conv3.weight"], params["conv3.bias"], 1, 1)).contiguous().flatten(1);
  };
  const torch::Tensor w = torch::randn({net->featureSize()});
  auto gradients = [&](const torch::Tensor& f) {
    for (auto& p : net->parameters()) p.mutable_grad().reset();
    (f * w).sum().backward();
    std::vector<torch::Tensor> g;
    for (const char* name : {"conv1.weight", "conv1.bias", "conv2.weight", "conv3.weight"})
      g.push_back(params[name].grad().clone());
    return g;
  };
  const torch::Tensor ours = net->features(x), theirs = reference();
  ASSERT_EQ(ours.sizes(), theirs.sizes());
  EXPECT_GT((theirs == 0).sum().item<int64_t>(), 0) << "no ReLU was active";
  EXPECT_TRUE(torch::allclose(ours, theirs, 1e-5, 1e-6));
  const auto g_ours = gradients(ours), g_theirs = gradients(theirs);
  for (size_t i = 0; i < g_ours.size(); ++i) {
    EXPECT_GT(g_theirs[i].abs().sum().item<float>(), 0.0f) << i;
    EXPECT_TRUE(torch::allclose(g_ours[i], g_theirs[i], 1e-4, 1e-5)) << i;
  }
}

// lstmRecurrence (its own backward) against the LSTM cell written in LibTorch's operations and
// differentiated by autograd: 7 steps of N sequences, a restart of sequence 1 at step 3 (inside
// the range with gradient) and of sequence 2 at step 1 (in the burn-in), gradient in [2, 5).
void expectRecurrenceMatchesAutograd(int64_t N, int64_t U) {
  SCOPED_TRACE("N = " + std::to_string(N) + ", U = " + std::to_string(U));
  torch::manual_seed(8);
  const int64_t T = 7;
  const torch::Tensor xp0 = torch::randn({T, N, 4 * U}), w0 = std::min(0.5, 2.0 / std::sqrt(U)) * torch::randn({4 * U, U}),
                      b0 = torch::randn({4 * U});
  const torch::Tensor h_start = torch::randn({N, U}), c_start = torch::randn({N, U});
  const torch::Tensor h0 = torch::randn({N, U}), c0 = torch::randn({N, U});
  torch::Tensor reset = torch::zeros({T, N}, torch::kBool);
  reset[3][1] = true, reset[1][2] = true;
  const torch::Tensor weight = torch::randn({T, N, U});  // a loss over every output
  auto run = [&](bool ours) {
    torch::Tensor xp = xp0.clone().requires_grad_(), w = w0.clone().requires_grad_(), b = b0.clone().requires_grad_();
    torch::Tensor h = h_start, c = c_start, out;
    if (ours) {
      out = lstmRecurrence(xp, h, c, reset, h0, c0, w, b, 2, 5);
    } else {
      std::vector<torch::Tensor> steps;
      for (int64_t t = 0; t < T; ++t) {
        const torch::Tensor r = reset[t].view({N, 1});
        h = torch::where(r, h0, h), c = torch::where(r, c0, c);
        if (t == 2) h = h.detach(), c = c.detach();
        torch::AutoGradMode mode(t >= 2 && t < 5);
        const auto g = (xp[t] + torch::linear(h, w, b)).chunk(4, 1);
        c = torch::sigmoid(g[1]) * c + torch::sigmoid(g[0]) * torch::tanh(g[2]);
        h = torch::sigmoid(g[3]) * torch::tanh(c);
        steps.push_back(h);
      }
      out = torch::stack(steps);
    }
    (out * weight).sum().backward();
    return std::vector<torch::Tensor>{out.detach(), h.detach(), c.detach(), xp.grad(), w.grad(), b.grad()};
  };
  const auto ours = run(true), reference = run(false);
  const char* names[] = {"outputs", "last h", "last c", "d xp", "d w_hh", "d b_hh"};
  for (size_t i = 0; i < ours.size(); ++i) {
    ASSERT_TRUE(ours[i].defined()) << names[i];
    EXPECT_TRUE(torch::allclose(ours[i], reference[i], 1e-4, 1e-5))
        << names[i] << ": largest difference " << (ours[i] - reference[i]).abs().max().item<float>();
  }
  EXPECT_EQ(ours[3].slice(0, 0, 2).abs().sum().item<float>(), 0.0f);  // the burn-in: no gradient
  EXPECT_EQ(ours[3].slice(0, 5).abs().sum().item<float>(), 0.0f);     // after the range: none
  EXPECT_GT(ours[3].slice(0, 2, 5).abs().min().item<float>(), 0.0f);
}

TEST(Network, RecurrenceMatchesAutogradOfLibTorchsCellWithResetsAndAGradientRange) {
  // Small, and of the sizes where the recurrence's own products (4 rows by 64 columns at a time)
  // have whole and partial blocks of both: 5 sequences (4 + 1), 4U = 160 gates (2 x 64 + 32), and
  // U = 130 (2 x 64 + 2) for the backward's product.
  expectRecurrenceMatchesAutograd(3, 5);
  expectRecurrenceMatchesAutograd(5, 40);
  expectRecurrenceMatchesAutograd(4, 130);
}

TEST(Network, PreprocessMatchesLibTorchStandardisation) {
  // The reference: LibTorch's std_mean over each frame (what preprocess() did before its own
  // loop), here on a batch of sequences, a constant frame (std 0: clamped) included.
  torch::manual_seed(3);
  torch::Tensor frames = torch::randint(0, 256, {3, 2, 21, 21, 3}).to(torch::kUInt8);
  frames[1][0].fill_(200);
  const int64_t numel = 21 * 21 * 3;
  torch::Tensor flat = frames.reshape({-1, numel}).to(torch::kFloat32);
  auto [sd, mean] = torch::std_mean(flat, 1, false, true);
  const torch::Tensor reference =
      flat.sub(mean).div(sd.clamp_min(1.0 / std::sqrt(static_cast<double>(numel)))).view(frames.sizes()).permute({0, 1, 4, 2, 3});
  const torch::Tensor f32 = preprocess(frames);
  ASSERT_EQ(f32.scalar_type(), torch::kFloat32);
  EXPECT_EQ(f32.sizes(), reference.sizes());
  EXPECT_LT((f32 - reference).abs().max().item<float>(), 1e-5f);
  EXPECT_EQ(f32[1][0].abs().max().item<float>(), 0.0f);  // a constant frame is all zeros
  // bfloat16: the float32 values rounded (8 bits of mantissa: relative error under 2^-8).
  const torch::Tensor b16 = preprocess(frames, torch::kBFloat16);
  ASSERT_EQ(b16.scalar_type(), torch::kBFloat16);
  EXPECT_LT((b16.to(torch::kFloat32) - reference).abs().max().item<float>(), 1e-2f);
  // Anything but uint8 frames, or another output type, is refused.
  EXPECT_THROW(preprocess(flat), std::invalid_argument);
  EXPECT_THROW(preprocess(frames, torch::kFloat16), std::invalid_argument);
}

// Depth input (network.input depth, rgbd): the depth channel reaches the convolutions as x / 255
// (its scale is the distance), the colour channels of rgbd standardised over the colour alone; the
// first convolution takes the input's channels, and frames of another channel count are refused.
TEST(DepthInput, DepthChannelsAreScaledNotStandardised) {
  torch::manual_seed(1);
  const torch::Tensor rgbd = torch::randint(0, 256, {2, 6, 6, 4}, torch::kUInt8);
  const torch::Tensor x = preprocess(rgbd, torch::kFloat32, 3);
  ASSERT_EQ(x.sizes(), (std::vector<int64_t>{2, 4, 6, 6}));
  EXPECT_LT((x.select(1, 3) - rgbd.select(3, 3).to(torch::kFloat32) / 255.0f).abs().max().item<float>(), 1e-6f);
  for (int f = 0; f < 2; ++f) {
    const torch::Tensor colour = x[f].slice(0, 0, 3);
    EXPECT_NEAR(colour.mean().item<float>(), 0.0f, 1e-4f);
    EXPECT_NEAR(colour.pow(2).mean().item<float>(), 1.0f, 1e-3f);  // the std over the colour alone
  }
  const torch::Tensor depth = preprocess(rgbd.slice(3, 3, 4), torch::kFloat32, 0);
  EXPECT_LT((depth.squeeze(1) - rgbd.select(3, 3).to(torch::kFloat32) / 255.0f).abs().max().item<float>(), 1e-6f);
  for (const char* input : {"rgb", "depth", "rgbd"}) {
    LearnerConfig c = small(true);
    c.network.input = input;
    QNetwork net(c.network);
    EXPECT_EQ(net->named_parameters()["conv1.weight"].size(1), c.network.channels()) << input;
    const torch::Tensor frames = torch::randint(0, 256, {1, 1, kSize, kSize, c.network.channels()}, torch::kUInt8);
    RecurrentState s;
    EXPECT_EQ(net->forward(net->input(frames), s, false).sizes(), (std::vector<int64_t>{1, 1, 3})) << input;
    const torch::Tensor other = torch::randint(0, 256, {1, 1, kSize, kSize, c.network.channels() == 3 ? 1 : 3}, torch::kUInt8);
    EXPECT_THROW(net->input(other), std::invalid_argument) << input;
  }
  // The signature names the input (rgb's stays what it was: older checkpoints load), and a wrong
  // input is a clear error.
  LearnerConfig c = small(true);
  const std::string rgb = c.network.signature();
  EXPECT_EQ(rgb.find("rgb"), std::string::npos);
  c.network.input = "depth";
  EXPECT_EQ(c.network.signature(), rgb + "-depth");
  c.network.depth_valid_channel = true;  // two input channels: another shape of conv1's weights
  EXPECT_EQ(c.network.signature(), rgb + "-depth-valid");
  {
    QNetwork net(c.network);
    EXPECT_EQ(net->named_parameters()["conv1.weight"].size(1), 2);
    const torch::Tensor frames = torch::randint(0, 256, {1, 1, kSize, kSize, 2}, torch::kUInt8);
    RecurrentState s;
    EXPECT_EQ(net->forward(net->input(frames), s, false).sizes(), (std::vector<int64_t>{1, 1, 3}));
  }
  c.network.input = "rgbd";
  try {
    c.validate();
    ADD_FAILURE() << "network.depth_valid_channel was accepted with input rgbd";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("depth_valid_channel"), std::string::npos) << e.what();
  }
  c.network.depth_valid_channel = false;
  c.network.input = "lidar";
  try {
    c.validate();
    ADD_FAILURE() << "network.input lidar was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("network.input"), std::string::npos) << e.what();
  }
}

namespace {

// The share of 300 fresh frames frame(k), k in {0, 1, 2}, on which the learner's greedy action is k.
double greedyAccuracy(const DqnLearner& learner, std::mt19937_64& rng, const std::function<std::vector<uint8_t>(int)>& frame) {
  Policy policy(learner.config().network, 1);
  policy.loadWeights(learner.exportPolicy());
  int right = 0;
  for (int i = 0; i < 300; ++i) {
    const int k = static_cast<int>(rng() % 3);
    RecurrentState s;
    right += policy.act(frame(k).data(), s, 1.0, false).action == k;
  }
  return right / 300.0;
}

// A one-step bandit: frame(k) for k in {0, 1, 2} names the best action k (reward 1, else 0), frame(3)
// is the terminal frame. 600 random plays, `updates` updates, then the share of 300 fresh frames
// on which the learned policy's greedy action is right.
double banditAccuracy(const LearnerConfig& c, int updates, std::mt19937_64& rng,
                      const std::function<std::vector<uint8_t>(int)>& frame) {
  DqnLearner learner(c);
  uint32_t episode = 0;
  auto play = [&](int k, int action) {
    const auto px0 = frame(k), px1 = frame(3);
    ObservationRecord o;
    o.episode = ++episode, o.step = 0, o.pixels = px0.data(), o.action = action;
    learner.observe(o);
    o.step = 1, o.pixels = px1.data(), o.action = -1, o.reward = action == k ? 1.0f : 0.0f, o.terminal = true;
    learner.observe(o);
  };
  for (int i = 0; i < 600; ++i) play(static_cast<int>(rng() % 3), static_cast<int>(rng() % 3));
  for (int u = 0; u < updates; ++u) learner.update();
  return greedyAccuracy(learner, rng, frame);
}

// Contextual bandit: the image's colour k names the best action; reward 1 for it, else 0.
double trainBandit(bool improved, int updates, const std::string& precision = "float32") {
  LearnerConfig c = small(improved);
  c.network.precision = precision;
  std::mt19937_64 rng(7);
  return banditAccuracy(c, updates, rng, [&](int k) { return image(k, kSize, rng); });
}

// Memory task: step 0 shows cue k in {0, 1}, then grey images; at the last step action k earns 1.
// Without memory no policy can do better than chance (0.5) there. The improved network trains with
// the shipped preset's sequences (length, burn-in, batch of sequences) from the states stored while
// acting, as in a training run: the data is collected by a Policy with the learner's weights of the
// time, and each observation carries the LSTM state before it.
double trainMemory(bool improved, int updates, const std::string& precision = "float32") {
  LearnerConfig c = small(improved);
  c.network.num_actions = 2;
  c.network.precision = precision;
  if (improved) {
    const LearnerConfig shipped = loadLearnerConfig(std::string(UAV_DQN_SOURCE_DIR) + "/config/algorithms/improved.yaml");
    c.replay.sequence_length = shipped.replay.sequence_length;
    c.replay.burn_in = shipped.replay.burn_in;
    c.replay.stored_state = shipped.replay.stored_state;
    c.update.batch_size = shipped.update.batch_size * 4;  // the task's episodes are shorter than L
  }
  DqnLearner learner(c);
  Policy actor(c.network, 2);
  std::mt19937_64 rng(9);
  const int greys = 2;
  uint32_t episode = 0;
  for (int i = 0; i < 800; ++i) {
    if (i % 100 == 0) actor.loadWeights(learner.exportPolicy());
    const int k = static_cast<int>(rng() % 2);
    RecurrentState state;
    ObservationRecord o;
    o.episode = ++episode;
    std::vector<float> h(c.network.lstm_units), cc(c.network.lstm_units);
    for (int t = 0; t <= greys + 1; ++t) {
      const auto px = t == 0 ? image(k, kSize, rng) : image(3, kSize, rng);
      if (state.defined()) {
        std::copy_n(state.h.data_ptr<float>(), h.size(), h.begin());
        std::copy_n(state.c.data_ptr<float>(), cc.size(), cc.begin());
      } else {
        std::fill(h.begin(), h.end(), 0.0f), std::fill(cc.begin(), cc.end(), 0.0f);
      }
      o.step = t, o.pixels = px.data(), o.h = h.data(), o.c = cc.data();
      const int a = static_cast<int>(rng() % 2);
      if (t <= greys) actor.act(px.data(), state, 0.0, false);  // the state advances as when acting
      o.action = t <= greys ? a : -1;
      o.terminal = t == greys + 1;
      learner.observe(o);
      o.reward = t == greys ? (a == k ? 1.0f : 0.0f) : 0.0f;  // arrives with the next observation
    }
  }
  for (int u = 0; u < updates; ++u) learner.update();
  Policy policy(c.network, 1);
  policy.loadWeights(learner.exportPolicy());
  int right = 0;
  for (int i = 0; i < 300; ++i) {
    const int k = static_cast<int>(rng() % 2);
    RecurrentState s;
    policy.act(image(k, kSize, rng).data(), s, 1.0, false);
    for (int t = 1; t < greys; ++t) policy.act(image(3, kSize, rng).data(), s, 1.0, false);
    right += policy.act(image(3, kSize, rng).data(), s, 1.0, false).action == k;
  }
  return right / 300.0;
}

}  // namespace

// The precision. Without AVX-512, oneDNN has no bfloat16 kernels and LibTorch falls back to
// generic code: on an AMD EPYC (Zen 3, AVX2) the bfloat16 memory task took 945 s against 47 s in
// float32 and the bandit 229 s against 9.7 s, which alone would put CI past its time. There the
// bfloat16 learning cases are skipped, saying why (`auto` never picks bfloat16 on such a CPU; the
// bfloat16 Q-values against float32 and the checkpoints across precisions are tested everywhere).
class Learning : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    if (GetParam() == "bfloat16" && !__builtin_cpu_supports("avx512bw"))
      GTEST_SKIP() << "bfloat16 learning: this CPU has no AVX-512, where bfloat16 runs about 20x slower than float32";
  }
};

// The budgets: both bandit variants were at 1.000 after 50 updates in both precisions, the
// recurrent one solved the memory task after 150 updates in float32 and 250 in bfloat16, and the
// chain's Q-values were within 0.01 of their targets after 100-150 (probed every 50 updates).
TEST_P(Learning, BothVariantsLearnAContextualBandit) {
  const double traditional = trainBandit(false, 200, GetParam()), improved = trainBandit(true, 200, GetParam());
  std::printf("%s bandit accuracy after 200 updates: traditional %.3f, improved %.3f\n", GetParam().c_str(),
              traditional, improved);
  EXPECT_GE(traditional, 0.9);
  EXPECT_GE(improved, 0.9);
}

// A network that sees depth (network.input depth or rgbd) learns from the distance itself: each
// frame is one distance (plus noise) and the distance alone names the best action, while the
// colour of the rgbd frames is the same grey for every k. Depth standardised per image like RGB
// (or a training path that reads the frames otherwise than acting does) leaves only the noise.
TEST(DepthInput, LearnsWhatOnlyTheDistanceTells) {
  for (const char* input : {"depth", "rgbd"}) {
    LearnerConfig c = small(false);
    c.network.input = input;
    const int channels = c.network.channels();
    std::mt19937_64 rng(11);
    auto frame = [&](int k) {  // k: near, middle, far
      static const int distance[3] = {30, 120, 220};
      std::vector<uint8_t> px(static_cast<size_t>(kSize) * kSize * channels);
      for (size_t i = 0; i < px.size(); i += channels) {
        for (int ch = 0; ch + 1 < channels; ++ch) px[i + ch] = static_cast<uint8_t>(128 + rng() % 31 - 15);
        px[i + channels - 1] = static_cast<uint8_t>(distance[k] + static_cast<int>(rng() % 7) - 3);
      }
      return px;
    };
    const double accuracy = banditAccuracy(c, 200, rng, [&](int k) { return frame(k == 3 ? 1 : k); });
    std::printf("%s input: distance bandit accuracy after 200 updates %.3f\n", input, accuracy);
    EXPECT_GE(accuracy, 0.9) << input;
  }
}

TEST_P(Learning, OnlyTheRecurrentVariantSolvesTheMemoryTask) {
  const double traditional = trainMemory(false, 400, GetParam()), improved = trainMemory(true, 400, GetParam());
  std::printf("%s memory-task accuracy after 400 updates: traditional %.3f, improved %.3f\n", GetParam().c_str(),
              traditional, improved);
  EXPECT_GE(improved, 0.9);
  EXPECT_LE(traditional, 0.7);
}


namespace {

// Q(image of colour k, action 0) of the learner's exported policy, for each colour in turn (the
// LSTM state carried from one to the next, as when the chain is flown).
std::vector<double> actionZeroValues(const DqnLearner& learner, std::initializer_list<int> colours, std::mt19937_64& rng) {
  Policy p(learner.config().network, 0);
  p.loadWeights(learner.exportPolicy());
  RecurrentState s;
  std::vector<double> q;
  for (const int k : colours) q.push_back(p.act(image(k, kSize, rng).data(), s, 1.0, false).q[0]);
  return q;
}

// A two-step chain: frame A (action 0, reward 0, not terminal) -> frame B (action 0) -> the end
// (reward 1, terminal). Q(B, 0) must learn 1 and Q(A, 0) must learn gamma * 1 through the target
// network: it checks gamma, the next-state frame and the target copy (with n-step returns, the
// two-step return directly).
std::pair<double, double> trainChain(LearnerConfig c) {
  c.network.num_actions = 2;
  c.update.target_update_interval = 25;
  DqnLearner learner(c);
  std::mt19937_64 rng(5);
  std::vector<float> zeros(c.network.lstm_units, 0.0f);
  for (uint32_t e = 0; e < 300; ++e) {
    ObservationRecord o;
    o.episode = e, o.h = zeros.data(), o.c = zeros.data();
    const auto a = image(0, kSize, rng), b = image(1, kSize, rng), end = image(3, kSize, rng);
    o.step = 0, o.pixels = a.data(), o.action = 0;
    learner.observe(o);
    o.step = 1, o.pixels = b.data(), o.reward = 0.0f;
    learner.observe(o);
    o.step = 2, o.pixels = end.data(), o.action = -1, o.reward = 1.0f, o.terminal = true;
    learner.observe(o);
  }
  for (int u = 0; u < 300; ++u) learner.update();
  const std::vector<double> q = actionZeroValues(learner, {0, 1}, rng);
  return {q[0], q[1]};
}

}  // namespace

TEST_P(Learning, ATwoStepChainLearnsGammaTimesTheReward) {
  for (const char* variant : {"traditional", "improved", "traditional n_step 2"}) {
    LearnerConfig c = small(std::string(variant) == "improved", GetParam());
    c.network.feature_noise_std = 0;
    c.update.gamma = 0.8;
    if (std::string(variant) == "traditional n_step 2") c.update.n_step = 2;
    if (std::string(variant) == "improved") {
      // The shipped preset's sequences: A and B in one unrolled sequence, so that Q(B) is trained
      // at the LSTM state after A, the state its target for A is read at. (From stored zero
      // states, sequences of one step trained Q(B) at a state the target never sees: 1.18 and
      // 0.95 in float32.)
      const LearnerConfig shipped = loadLearnerConfig(std::string(UAV_DQN_SOURCE_DIR) + "/config/algorithms/improved.yaml");
      c.replay.sequence_length = shipped.replay.sequence_length;
      c.replay.burn_in = shipped.replay.burn_in;
      c.replay.stored_state = shipped.replay.stored_state;
      c.update.batch_size = shipped.update.batch_size * 4;  // the chain is shorter than L
    }
    const auto [qa, qb] = trainChain(c);
    std::printf("%s %s: Q(A) %.3f (expected 0.8), Q(B) %.3f (expected 1)\n", GetParam().c_str(), variant, qa, qb);
    EXPECT_NEAR(qb, 1.0, 0.1) << variant;
    EXPECT_NEAR(qa, 0.8, 0.1) << variant;
  }
}

INSTANTIATE_TEST_SUITE_P(Precisions, Learning, ::testing::Values("float32", "bfloat16"));

// n-step returns bootstrap with gamma^k through a chain that ends without a terminal: episodes
// A -> B -> C cut by the time limit at C (a truncation: C's value counts), and C -> the end
// (reward 1, a crash) so that Q(C) = 1. With n = 3, A's chain is cut at C after 2 transitions
// (target 0 + 0 + gamma^2 Q(C) = 0.64) and B's after 1 (gamma Q(C) = 0.8): a discount of gamma^n
// or gamma whatever the chain's length gives other values.
TEST_P(Learning, NStepReturnsBootstrapThroughATruncation) {
  LearnerConfig c = small(false, GetParam());
  c.network.num_actions = 2;
  c.update.n_step = 3;
  c.update.gamma = 0.8;
  c.update.target_update_interval = 25;
  DqnLearner learner(c);
  std::mt19937_64 rng(5);
  for (uint32_t e = 0; e < 400; ++e) {
    ObservationRecord o;
    o.episode = e;
    if (e % 2 == 0) {  // A -> B -> C, truncated at C
      const auto a = image(0, kSize, rng), b = image(1, kSize, rng), cc = image(2, kSize, rng);
      o.step = 0, o.pixels = a.data(), o.action = 0;
      learner.observe(o);
      o.step = 1, o.pixels = b.data(), o.reward = 0.0f;
      learner.observe(o);
      o.step = 2, o.pixels = cc.data(), o.action = -1, o.truncated = true;
      learner.observe(o);
    } else {  // C -> the end, reward 1
      const auto cc = image(2, kSize, rng), end = image(3, kSize, rng);
      o.step = 0, o.pixels = cc.data(), o.action = 0;
      learner.observe(o);
      o.step = 1, o.pixels = end.data(), o.action = -1, o.reward = 1.0f, o.terminal = true;
      learner.observe(o);
    }
  }
  for (int u = 0; u < 400; ++u) learner.update();
  const std::vector<double> q = actionZeroValues(learner, {0, 1, 2}, rng);
  const double qa = q[0], qb = q[1], qc = q[2];
  std::printf("%s n-step through a truncation: Q(A) %.3f (expected 0.64), Q(B) %.3f (0.8), Q(C) %.3f (1)\n",
              GetParam().c_str(), qa, qb, qc);
  EXPECT_NEAR(qc, 1.0, 0.08);
  EXPECT_NEAR(qb, 0.8, 0.08);
  EXPECT_NEAR(qa, 0.64, 0.08);
}

TEST(Loss, ImportanceWeightsScaleEachSample) {
  // Two samples, one transition each: MSE 4 and 1; weights 0.5 and 1 -> (0.5 * 4 + 1 * 1) / 2.
  const torch::Tensor q = torch::tensor({{1.0f, 2.0f}}), y = torch::tensor({{3.0f, 3.0f}});
  const torch::Tensor valid = torch::ones({1, 2}), w = torch::tensor({0.5f, 1.0f});
  EXPECT_NEAR(weightedLoss(q, y, valid, w, false).item<float>(), 1.5f, 1e-6);
  // Huber: |d| = 2 -> 1.5, |d| = 1 -> 0.5.
  EXPECT_NEAR(weightedLoss(q, y, valid, w, true).item<float>(), (0.5f * 1.5f + 0.5f) / 2, 1e-6);
  // Sequences: the mean over each sample's valid steps (the masked step does not count).
  const torch::Tensor q2 = torch::tensor({{1.0f, 2.0f}, {0.0f, 100.0f}}), y2 = torch::tensor({{3.0f, 3.0f}, {0.0f, 0.0f}});
  const torch::Tensor valid2 = torch::tensor({{1.0f, 1.0f}, {1.0f, 0.0f}});
  EXPECT_NEAR(weightedLoss(q2, y2, valid2, torch::ones({2}), false).item<float>(), (4.0f / 2 + 1.0f) / 2, 1e-6);
}

TEST(Loss, MarginLossIsDqfdsOnDemonstratedStepsOnly) {
  // q [2 steps, 2 samples, 3 actions]. Sample 0: step 0 (rule's action 0) max(1, 2 + 0.8, 0.5 + 0.8)
  // - 1 = 1.8; step 1 (action 0 leads by more than the margin) 0; mean over its 2 steps 0.9.
  // Sample 1: step 0 is not a demonstration, step 1 is masked: 0 over its 1 valid step.
  const torch::Tensor q = torch::tensor({1.0f, 2.0f, 0.5f, 0.0f, 0.0f, 0.0f, 3.0f, 1.0f, 2.0f, 1.0f, 1.0f, 5.0f})
                              .view({2, 2, 3})
                              .requires_grad_();
  const torch::Tensor actions = torch::tensor({{0, 2}, {0, 1}}, torch::kInt64);
  const torch::Tensor demonstrations = torch::tensor({{1.0f, 0.0f}, {1.0f, 1.0f}});
  const torch::Tensor valid = torch::tensor({{1.0f, 1.0f}, {1.0f, 0.0f}}), w = torch::tensor({0.5f, 1.0f});
  const torch::Tensor loss = marginLoss(q, actions, demonstrations, valid, w, 0.8);
  EXPECT_NEAR(loss.item<float>(), (0.5f * 0.9f + 0.0f) / 2, 1e-6);
  // It pushes the rule's action up and the leading other one down (weight 0.5, 2 steps, 2 samples).
  loss.backward();
  EXPECT_NEAR(q.grad()[0][0][0].item<float>(), -0.125f, 1e-6);
  EXPECT_NEAR(q.grad()[0][0][1].item<float>(), 0.125f, 1e-6);
  EXPECT_EQ(q.grad()[0][1].abs().sum().item<float>(), 0.0f);  // not a demonstration
  EXPECT_EQ(q.grad()[1][1].abs().sum().item<float>(), 0.0f);  // masked
  // Sample 1's first step as a demonstration: 0.8 over its valid step.
  const torch::Tensor all = torch::tensor({{1.0f, 1.0f}, {1.0f, 1.0f}});
  EXPECT_NEAR(marginLoss(q, actions, all, valid, w, 0.8).item<float>(), (0.5f * 0.9f + 0.8f) / 2, 1e-6);
}

// Rewards that say nothing (0 for every action), and frames whose transitions are half the rule's
// (action k on frame k, marked) and half another actor's (action k + 1, unmarked): only the margin
// loss on the marked ones can make the greedy action the rule's, and only if it leaves the others
// alone. Both variants, through the update as a training runs it.
TEST(Demonstrations, TheMarginLossTeachesTheRulesChoiceWhereRewardsSayNothing) {
  for (bool improved : {false, true}) {
    LearnerConfig c = small(improved);
    c.demonstrations.episode_share = 0.5;
    DqnLearner learner(c);
    std::mt19937_64 rng(11);
    uint32_t episode = 0;
    for (int i = 0; i < 600; ++i) {
      const int k = static_cast<int>(rng() % 3);
      const bool rule = rng() % 2 == 0;
      const auto px0 = image(k, kSize, rng), px1 = image(3, kSize, rng);
      ObservationRecord o;
      o.episode = ++episode, o.step = 0, o.pixels = px0.data(), o.action = rule ? k : (k + 1) % 3;
      o.demonstration = rule;
      learner.observe(o);
      o.step = 1, o.pixels = px1.data(), o.action = -1, o.demonstration = false, o.reward = 0.0f, o.terminal = true;
      learner.observe(o);
    }
    double share = 0, margin = 0;
    for (int u = 0; u < 200; ++u) {
      const UpdateStats s = learner.update();
      share += s.demonstration_share / 200, margin += s.margin_loss;
    }
    EXPECT_NEAR(share, 0.5, 0.1) << "improved " << improved;
    EXPECT_GT(margin, 0) << "improved " << improved;
    const double accuracy = greedyAccuracy(learner, rng, [&](int k) { return image(k, kSize, rng); });
    std::printf("demonstrations, %s: the rule's action greedy on %.3f of the frames\n",
                improved ? "improved" : "traditional", accuracy);
    EXPECT_GE(accuracy, 0.9) << "improved " << improved;
  }
}

TEST(Priorities, AnUpdateSetsThePrioritiesOfTheSampledSlotsOnly) {
  for (bool improved : {false, true}) {
    LearnerConfig c = small(true);
    c.network.recurrent = improved;
    if (!improved) c.replay.sequence_length = 1, c.replay.burn_in = 0;
    c.replay.prioritized = true;
    DqnLearner l(c);
    std::mt19937_64 rng(2);
    fillOneStepEpisodes(l, 200, 3, 1.0f, rng);
    std::vector<double> before(c.replay.capacity);
    for (size_t i = 0; i < before.size(); ++i) before[i] = l.replay().priority(i);
    const UpdateStats s = l.update();
    ASSERT_EQ(s.sampled_slots.size(), static_cast<size_t>(c.update.batch_size));
    std::set<size_t> sampled(s.sampled_slots.begin(), s.sampled_slots.end());
    int changed = 0;
    for (size_t i = 0; i < before.size(); ++i) {
      if (sampled.count(i)) {
        EXPECT_GT(before[i], 0.0);
        changed += l.replay().priority(i) != before[i];
      } else {
        EXPECT_EQ(l.replay().priority(i), before[i]) << "slot " << i << " was not sampled";
      }
    }
    EXPECT_GT(changed, 0);
  }
}

// update() weighs each sample's loss by its importance-sampling weight (Eq. 8): two learners alike
// but for beta (0: every weight 1; 1: the full correction) sample the same batches, since sampling
// does not depend on beta; their first updates agree (equal priorities: equal weights), their
// second differ, and the corrected one is the smaller (weights normalised by their maximum <= 1).
TEST(Loss, UpdateWeighsEachSampleByItsImportanceWeight) {
  for (const bool improved : {false, true}) {
    SCOPED_TRACE(improved ? "improved" : "traditional");
    LearnerConfig c = small(improved);
    c.replay.prioritized = true;
    c.replay.beta_anneal_updates = 1 << 30;  // beta stays at beta0
    c.network.feature_noise_std = 0;
    LearnerConfig none = c, full = c;
    none.replay.beta0 = 0.0, full.replay.beta0 = 1.0;
    DqnLearner a(none), b(full);
    std::mt19937_64 ra(2), rb(2);
    fillOneStepEpisodes(a, 300, 3, 1.0f, ra);
    fillOneStepEpisodes(b, 300, 3, 1.0f, rb);
    const UpdateStats a1 = a.update(), b1 = b.update();
    EXPECT_EQ(a1.sampled_slots, b1.sampled_slots);
    EXPECT_NEAR(a1.loss, b1.loss, 1e-6 * std::abs(a1.loss));
    const UpdateStats a2 = a.update(), b2 = b.update();
    EXPECT_EQ(a2.sampled_slots, b2.sampled_slots) << "the batches differ: the comparison says nothing";
    EXPECT_LT(b2.loss, a2.loss * (1 - 1e-3)) << "the importance-sampling weights are not applied to the loss";
  }
}

// A sequence's priority is eta * max + (1 - eta) * mean of its |TD| errors (R2D2): two learners
// alike but for eta (1: the max; 0: the mean) take the same first update on the same batch, and
// set every sampled sequence's priority at least as high with eta = 1, higher where its errors
// differ along the sequence.
TEST(Priorities, ASequencesPriorityMixesItsLargestAndItsMeanError) {
  LearnerConfig c = small(true);
  c.replay.prioritized = true;
  c.replay.sequence_length = 4, c.replay.burn_in = 0;
  c.update.batch_size = 8;
  c.network.feature_noise_std = 0;
  LearnerConfig max_only = c, mean_only = c;
  max_only.replay.eta = 1.0, mean_only.replay.eta = 0.0;
  DqnLearner a(max_only), b(mean_only);
  for (DqnLearner* l : {&a, &b}) {
    std::mt19937_64 rng(11);
    for (uint32_t e = 0; e < 60; ++e)
      for (uint32_t t = 0; t < 7; ++t) {  // rewards that differ along each episode
        const auto px = image(static_cast<int>((e + t) % 4), kSize, rng);
        ObservationRecord o;
        o.episode = e, o.step = t, o.pixels = px.data(), o.action = t < 6 ? static_cast<int>(t % 3) : -1;
        o.reward = t == 0 ? 0.0f : static_cast<float>((e * 7 + t) % 5) - 1.5f, o.terminal = t == 6;
        l->observe(o);
      }
  }
  const UpdateStats sa = a.update(), sb = b.update();
  ASSERT_EQ(sa.sampled_slots, sb.sampled_slots);
  int higher = 0;
  for (size_t slot : sa.sampled_slots) {
    EXPECT_GE(a.replay().priority(slot), b.replay().priority(slot) * (1 - 1e-6)) << "slot " << slot;
    higher += a.replay().priority(slot) > b.replay().priority(slot) * 1.01;
  }
  EXPECT_GT(higher, 0) << "eta changes no priority: the largest error does not enter it";
}

// A transition enters the prioritised replay at the largest priority given so far (Schaul et al.:
// every new transition is replayed at least once soon). Rewards of 10 give priorities above the
// initial 1, so the maximum is one an update set.
TEST(Priorities, ANewTransitionEntersAtTheMaximumPriority) {
  LearnerConfig c = small(false);
  c.replay.prioritized = true;
  DqnLearner l(c);
  std::mt19937_64 rng(6);
  fillOneStepEpisodes(l, 100, 3, 10.0f, rng);  // slots 0 .. 199
  for (int u = 0; u < 5; ++u) l.update();
  double highest = 0;
  for (size_t i = 0; i < 200; ++i) highest = std::max(highest, l.replay().priority(i));
  ASSERT_GT(highest, 1.5) << "no priority above the initial one: the test would prove nothing";
  fillOneStepEpisodes(l, 1, 3, 10.0f, rng);  // slots 200 (its start) and 201
  // The largest given so far: at least the largest the replay holds now (a slot's priority may
  // have been set higher before an update lowered it).
  EXPECT_GE(l.replay().priority(200), highest);
}

TEST(FeatureNoise, OnOnlyInTheEarlyPhaseAndRelativeToTheFeatures) {
  LearnerConfig c = small(true);
  c.network.feature_noise_until = 150;
  DqnLearner l(c);
  std::mt19937_64 rng(3);
  fillOneStepEpisodes(l, 100, 3, 1.0f, rng);  // 100 env steps
  UpdateStats s = l.update();
  EXPECT_TRUE(s.noise);
  EXPECT_GT(s.feature_std, 0.0);
  EXPECT_TRUE(std::isfinite(s.feature_std));
  fillOneStepEpisodes(l, 60, 3, 1.0f, rng);  // 160 env steps: past the early phase
  s = l.update();
  EXPECT_FALSE(s.noise);
  c.network.feature_noise_std = 0;
  DqnLearner quiet(c);
  fillOneStepEpisodes(quiet, 50, 3, 1.0f, rng);
  EXPECT_FALSE(quiet.update().noise);
}

TEST(Precision, Bfloat16QValuesAgreeWithFloat32AndWeightsLoadAcross) {
  for (bool improved : {false, true}) {
    LearnerConfig c = small(improved);
    c.network.input_size = 103, c.network.num_actions = 25, c.network.lstm_units = 512, c.network.fc_units = 1024;
    c.network.precision = "float32";
    DqnLearner f32(c);
    std::mt19937_64 rng(6);
    std::vector<uint8_t> px(103 * 103 * 3);
    for (uint32_t e = 0; e < 40; ++e)
      for (uint32_t t = 0; t < 3; ++t) {
        for (auto& v : px) v = static_cast<uint8_t>(rng());
        ObservationRecord o;
        o.episode = e, o.step = t, o.pixels = px.data(), o.action = t < 2 ? static_cast<int>(rng() % 25) : -1;
        o.reward = 0.5f, o.terminal = t == 2;
        f32.observe(o);
      }
    for (int u = 0; u < 5; ++u) f32.update();
    // The same weights in both precisions, on the same frames.
    const std::string weights = f32.exportPolicy();
    NetworkConfig nb = c.network;
    nb.precision = "bfloat16";
    Policy pf(c.network, 0), pb(nb, 0);
    pf.loadWeights(weights);
    pb.loadWeights(weights);  // a policy written in float32 loads in bfloat16
    double max_err = 0, max_q = 0;
    int same_action = 0;
    for (int i = 0; i < 20; ++i) {
      for (auto& v : px) v = static_cast<uint8_t>(rng());
      RecurrentState sf, sb;
      const ActResult a = pf.act(px.data(), sf, 1.0, false), b = pb.act(px.data(), sb, 1.0, false);
      for (size_t k = 0; k < a.q.size(); ++k) {
        max_err = std::max(max_err, std::abs(static_cast<double>(a.q[k] - b.q[k])));
        max_q = std::max(max_q, std::abs(static_cast<double>(a.q[k])));
      }
      same_action += a.action == b.action;
    }
    std::printf("%s: bfloat16 vs float32 Q-values: max |error| %.4f of max |Q| %.4f; same greedy action %d/20\n",
                improved ? "improved" : "traditional", max_err, max_q, same_action);
    // Stated tolerance: bfloat16 keeps 8 significant bits (relative error 2^-8 per rounding).
    EXPECT_LE(max_err, 0.03 * max_q + 1e-3);
    // A checkpoint written in bfloat16 loads in float32 and continues.
    LearnerConfig cb = c;
    cb.network.precision = "bfloat16";
    DqnLearner b16(cb);
    b16.loadCheckpoint([&] {
      const std::string path = tmpFile(improved ? "f32_i.ckpt" : "f32_t.ckpt");
      f32.saveCheckpoint(path, true);
      return path;
    }());
    EXPECT_EQ(b16.updates(), 5);
    EXPECT_TRUE(std::isfinite(b16.update().loss));
    const std::string path = tmpFile(improved ? "b16_i.ckpt" : "b16_t.ckpt");
    b16.saveCheckpoint(path, true);
    DqnLearner back(c);
    back.loadCheckpoint(path);
    EXPECT_EQ(back.updates(), 6);
  }
}

TEST(Checkpoint, RoundTripIsExactAndBadFilesAreClearErrors) {
  LearnerConfig c = small(true);
  DqnLearner a(c);
  std::mt19937_64 rng(1);
  fillOneStepEpisodes(a, 100, 3, 1.0f, rng);
  for (int u = 0; u < 20; ++u) a.update();
  for (int e = 0; e < 7; ++e) a.countEpisode();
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
  EXPECT_EQ(b.episodes(), 7);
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
}

// The two halves of a save apart, as learner_ros's periodic checkpoint uses them: the bytes taken
// at one update and written after the learner has gone on are the checkpoint of that update, the
// same file saveCheckpoint writes then; a write that fails is a clear error and leaves no file.
TEST(Checkpoint, BytesTakenNowAreWrittenLaterAsTheyWere) {
  LearnerConfig c = small(true);
  DqnLearner a(c);
  std::mt19937_64 rng(1);
  fillOneStepEpisodes(a, 100, 3, 1.0f, rng);
  for (int u = 0; u < 20; ++u) a.update();
  std::string bytes = a.checkpointBytes(true);
  const int64_t env_steps = a.envSteps();
  const std::string now = tmpFile("now.ckpt"), later = tmpFile("later.ckpt");
  a.saveCheckpoint(now, true);
  fillOneStepEpisodes(a, 10, 3, 1.0f, rng);
  for (int u = 0; u < 5; ++u) a.update();  // the learner goes on while the bytes wait for their write
  EXPECT_THROW(writeCheckpointFile(tmpFile("no_such_dir/x.ckpt"), bytes), CheckpointError);
  EXPECT_FALSE(fs::exists(tmpFile("no_such_dir")));
  writeCheckpointFile(later, std::move(bytes));
  EXPECT_FALSE(fs::exists(later + ".tmp"));
  EXPECT_EQ(fileText(later), fileText(now));
  DqnLearner b(c);
  b.loadCheckpoint(later);
  EXPECT_EQ(b.updates(), 20);
  EXPECT_EQ(b.envSteps(), env_steps);
  EXPECT_GT(a.envSteps(), env_steps);
}

// learner_ros's periodic checkpoint goes through a CheckpointWriter: one write at a time, so that an
// older checkpoint written in the background never lands on a newer one; a background write that
// fails reports its error and leaves the previous file.
TEST(Checkpoint, TheWriterWritesOneAtATimeAndReportsEachOnce) {
  const std::string path = tmpFile("writer.ckpt");
  CheckpointWriter w;
  EXPECT_FALSE(w.finished(true));
  const std::string big(64 << 20, 'a');
  w.start(path, big);
  EXPECT_THROW(w.write(path, "b"), std::logic_error);  // the first is unfinished or untaken
  EXPECT_THROW(w.start(path, "b"), std::logic_error);
  const auto first = w.finished(/*wait=*/true);
  ASSERT_TRUE(first);
  EXPECT_EQ(first->error, "");
  EXPECT_GT(first->seconds, 0.0);
  EXPECT_FALSE(w.finished(true)) << "an outcome is reported once";
  EXPECT_EQ(fileText(path), big);
  w.write(path, "b");
  EXPECT_EQ(fileText(path), "b");
  w.start(tmpFile("no_such_dir/writer.ckpt"), "c");
  const auto failed = w.finished(true);
  ASSERT_TRUE(failed);
  EXPECT_NE(failed->error.find("cannot create"), std::string::npos) << failed->error;
  EXPECT_EQ(fileText(path), "b");
  EXPECT_THROW(w.write(tmpFile("no_such_dir/writer.ckpt"), "d"), CheckpointError);
  fs::remove(path);
}

// glibc keeps freed memory below M_TRIM_THRESHOLD (1 GiB, tuneProcess): without handing back what a
// checkpoint's save and load leave free (the archive's record, its byte copy, the replaced replay),
// a resumed learner held 2.1 GB where a fresh one held 0.6. After a load, the process holds the
// replay it read, not its copies.
TEST(Checkpoint, ALoadHoldsTheReplayNotItsCopies) {
  LearnerConfig c = small(false);
  c.replay.capacity = 20000;  // 20000 frames of 64 x 64 x 3: 246 MB
  const double replay_bytes = 20000.0 * kSize * kSize * 3;
  const std::string path = tmpFile("big.ckpt");
  {
    DqnLearner a(c);
    std::mt19937_64 rng(1);
    fillOneStepEpisodes(a, 10000, 3, 1.0f, rng);
    a.saveCheckpoint(path, true);
  }
  malloc_trim(0);  // what the first learner freed: not this load's
  const double before = static_cast<double>(uav_dqn::residentBytes());
  DqnLearner b(c);
  b.loadCheckpoint(path);
  const double grown = static_cast<double>(uav_dqn::residentBytes()) - before;
  std::printf("load: resident memory +%.0f MB for a replay of %.0f MB\n", grown / 1e6, replay_bytes / 1e6);
  EXPECT_EQ(b.replay().size(), 20000u);
  EXPECT_LT(grown, 1.3 * replay_bytes) << "resident memory grew by " << grown / 1e6 << " MB for a replay of "
                                       << replay_bytes / 1e6 << " MB";
  fs::remove(path);
}

TEST(Export, PresetPolicySizesAndCompactBfloat16Policies) {
  // What PolicyWeights carries every 50 updates and what a committed policy weighs (README).
  const std::string dir = std::string(UAV_DQN_SOURCE_DIR) + "/config/algorithms/";
  for (const char* preset : {"traditional", "improved", "tuned"}) {
    LearnerConfig c = loadLearnerConfig(dir + preset + ".yaml");
    c.replay.capacity = 100;
    DqnLearner l(c);
    const std::string full = l.exportPolicy(), compact = l.exportPolicy(true);
    std::printf("%s policy: %.2f MB (float32), %.2f MB (bfloat16 weights)\n", preset, full.size() / 1e6,
                compact.size() / 1e6);
    EXPECT_LT(full.size(), 20u * 1000 * 1000) << preset;  // README: improved ~16 MB, the others ~5 MB
    EXPECT_NEAR(static_cast<double>(compact.size()) / full.size(), 0.5, 0.05) << preset;
    // The compact policy acts like the full one, within bfloat16's rounding of the weights.
    Policy pf(c.network, 0), pc(c.network, 0);
    pf.loadWeights(full);
    pc.loadWeights(compact);
    std::mt19937_64 rng(1);
    std::vector<uint8_t> px(103 * 103 * 3);
    for (auto& v : px) v = static_cast<uint8_t>(rng());
    RecurrentState sf, sc;
    const auto qf = pf.act(px.data(), sf, 1.0, false).q, qc = pc.act(px.data(), sc, 1.0, false).q;
    double max_q = 0, err = 0;
    for (size_t k = 0; k < qf.size(); ++k)
      max_q = std::max(max_q, std::abs(double(qf[k]))), err = std::max(err, std::abs(double(qf[k] - qc[k])));
    EXPECT_LE(err, 0.03 * max_q + 1e-3) << preset;
  }
}

TEST(Adam, OnePassStepIsLibTorchsAdamAndItsStateLoadsAcross) {
  // Four parameters (a channels-last convolution weight, a matrix, a vector of several parallel
  // chunks, a bias), stepped by adamStep and by LibTorch's Adam::step from the same gradients, one
  // step without a gradient for the bias; then the state is saved, loaded into a fresh Adam over a
  // copy of the weights (its moments come back contiguous) and stepped once more.
  auto copyOf = [](const std::vector<torch::Tensor>& ps) {
    std::vector<torch::Tensor> out;
    for (const auto& p : ps) out.push_back(p.detach().clone().requires_grad_());  // clone keeps the layout
    return out;
  };
  torch::manual_seed(2);
  const std::vector<torch::Tensor> start = {
      torch::randn({8, 3, 5, 5}).contiguous(at::MemoryFormat::ChannelsLast), torch::randn({40, 70}),
      torch::randn({100000}), torch::randn({3})};
  for (const auto& options : {torch::optim::AdamOptions(1e-3),
                              torch::optim::AdamOptions(1e-2).betas({0.8, 0.99}).eps(1e-6).weight_decay(0.1)}) {
    std::vector<torch::Tensor> ours = copyOf(start), theirs = copyOf(start);
    torch::optim::Adam fused(ours, options), reference(theirs, options);
    auto setGradients = [&](std::vector<torch::Tensor>& ps, int step) {
      torch::manual_seed(100 + step);
      for (size_t i = 0; i < ps.size(); ++i) {
        ps[i].mutable_grad() = step == 2 && i == 3 ? torch::Tensor() : torch::randn_like(ps[i]);
      }
    };
    for (int step = 0; step < 5; ++step) {
      setGradients(ours, step), setGradients(theirs, step);
      adamStep(fused);
      reference.step();
    }
    auto expectSame = [&](const std::vector<torch::Tensor>& a, const std::vector<torch::Tensor>& b, const char* what) {
      for (size_t i = 0; i < a.size(); ++i) {
        EXPECT_TRUE(torch::allclose(a[i], b[i], 1e-5, 1e-7)) << what << " parameter " << i;
        EXPECT_EQ(a[i].strides(), b[i].strides()) << what << " parameter " << i;
      }
    };
    expectSame(ours, theirs, "after 5 steps");
    for (size_t i = 0; i < ours.size(); ++i) {
      const auto key = [](const torch::Tensor& p) { return c10::guts::to_string(p.unsafeGetTensorImpl()); };
      const auto& a = static_cast<torch::optim::AdamParamState&>(*fused.state().at(key(ours[i])));
      const auto& b = static_cast<torch::optim::AdamParamState&>(*reference.state().at(key(theirs[i])));
      EXPECT_EQ(a.step(), b.step()) << i;
      EXPECT_EQ(a.step(), i == 3 ? 4 : 5) << i;
      EXPECT_LT((a.exp_avg() - b.exp_avg()).abs().max().item<float>(), 1e-6f) << i;
      EXPECT_LT((a.exp_avg_sq() - b.exp_avg_sq()).abs().max().item<float>(), 1e-6f) << i;
    }
    std::stringstream saved;
    {
      torch::serialize::OutputArchive archive;
      fused.save(archive);
      archive.save_to(saved);
    }
    std::vector<torch::Tensor> loaded = copyOf(ours);
    torch::optim::Adam resumed(loaded, options);
    torch::serialize::InputArchive archive;
    archive.load_from(saved);
    resumed.load(archive);
    setGradients(loaded, 5), setGradients(theirs, 5);
    adamStep(resumed);
    reference.step();
    expectSame(loaded, theirs, "after a save, a load and a sixth step");
  }
  std::vector<torch::Tensor> p = {torch::zeros({2}).requires_grad_()};
  p[0].mutable_grad() = torch::ones({2});
  torch::optim::Adam amsgrad(p, torch::optim::AdamOptions(1e-3).amsgrad(true));
  EXPECT_THROW(adamStep(amsgrad), std::invalid_argument);
}

TEST(Update, EveryParameterOfEveryPresetGetsAGradientAndChangesInBothPrecisions) {
  // The update leaves gradients undefined before its backward (they are written, not added to
  // zeros); a parameter without one would be skipped by Adam and never train. Every preset's
  // network, in float32 and in bfloat16 (LibTorch computes bfloat16 on any CPU, slowly without
  // the units): every parameter gets a non-zero gradient and one update changes every parameter.
  for (const char* precision : {"float32", "bfloat16"})
    for (const char* preset : {"traditional", "improved", "tuned"}) {
      SCOPED_TRACE(std::string(preset) + " in " + precision);
      LearnerConfig c = loadLearnerConfig(std::string(UAV_DQN_SOURCE_DIR) + "/config/algorithms/" + preset + ".yaml");
      c.network.input_size = kSize;
      c.network.num_actions = 3;
      c.network.precision = precision;
      c.replay.capacity = 200;
      c.update.batch_size = 2;
      DqnLearner l(c);
      ASSERT_EQ(precisionName(l.precision()), std::string(precision));
      std::mt19937_64 rng(4);
      for (uint32_t e = 0; e < 10; ++e)
        for (uint32_t t = 0; t < 12; ++t) {  // episodes of 11 steps: the LSTM's state is not reset in them
          const auto px = image(static_cast<int>((e + t) % 4), kSize, rng);
          ObservationRecord o;
          o.episode = e, o.step = t, o.pixels = px.data(), o.action = t < 11 ? static_cast<int>(t % 3) : -1;
          o.reward = 0.1f * static_cast<float>(t % 4), o.terminal = t == 11;
          l.observe(o);
        }
      std::map<std::string, torch::Tensor> before;
      for (const auto& item : l.online()->named_parameters()) before[item.key()] = item.value().detach().clone();
      l.update();
      for (const auto& item : l.online()->named_parameters()) {
        const torch::Tensor& g = item.value().grad();
        if (!g.defined()) {  // every parameter without one is named, not only the first
          ADD_FAILURE() << item.key() << " got no gradient";
          continue;
        }
        EXPECT_GT(g.abs().sum().item<double>(), 0.0) << item.key();
        // Adam's first step moves every element with a non-zero gradient by about the learning rate.
        const double moved = (item.value().detach() - before[item.key()]).abs().max().item<double>();
        EXPECT_GT(moved, 0.1 * c.update.learning_rate) << item.key() << " did not change";
      }
    }
}

TEST(Determinism, SameSeedSamePrecisionSameWeights) {
  for (const char* precision : {"float32", "bfloat16"}) {
  auto run = [precision] {
    LearnerConfig c = small(true);
    c.network.precision = precision;
    DqnLearner l(c);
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
  EXPECT_EQ(run(), run()) << precision;
  }
}

// update.target_feature_cache: the target network's features of each replay frame, computed once
// per target copy, give the updates the same losses as computing them every time (up to float
// rounding), across target copies (every 5 updates) and frames overwritten in a small replay
// (64 slots, 7 new frames per update): a stale feature would change the targets.
//   Tolerances: float32 1e-3; bfloat16 3e-2. The cached target outputs agree with the full unroll
// to 1e-7 in both precisions (checked by hand), but the two learners' weights then differ by that
// much, and a weight that lies near a rounding boundary becomes another bfloat16 value in one of
// them (one unit in the last place: 2^-8 relative): after a few dozen updates the losses differ by
// about 1.4 % in bfloat16 (1e-6 in float32), with the cache correct or not.
TEST(TargetFeatureCache, SameLossesAsWithoutItAcrossTargetCopiesAndOverwrites) {
  for (const char* precision : {"float32", "bfloat16"})
  for (const bool improved : {false, true}) {
    SCOPED_TRACE(precision);
    const double tolerance = std::string(precision) == "float32" ? 1e-3 : 3e-2;
    LearnerConfig c = small(improved, precision);
    c.network.feature_noise_std = 0;  // the two learners would draw different noise
    c.replay.capacity = 64;
    c.update.batch_size = 8;
    c.update.target_update_interval = 5;
    if (!improved) c.update.n_step = 3;
    LearnerConfig off = c;
    off.update.target_feature_cache = false;
    DqnLearner with(c), without(off);
    std::mt19937_64 rng(7);
    double worst = 0;
    int64_t reused = 0;
    for (uint32_t e = 0; e < 40; ++e) {
      for (uint32_t t = 0; t < 7; ++t) {  // an episode of 6 steps ending in a crash
        const auto px = image(static_cast<int>((e + t) % 4), kSize, rng);
        ObservationRecord o;
        o.episode = e, o.step = t, o.pixels = px.data();
        o.action = t < 6 ? static_cast<int>((e * 7 + t) % 3) : -1;
        o.reward = t > 0 ? 0.1f * static_cast<float>(t % 3) : 0.0f;
        o.terminal = t == 6;
        with.observe(o);
        without.observe(o);
      }
      if (!with.ready()) continue;
      const UpdateStats a = with.update(), b = without.update();
      worst = std::max(worst, std::abs(a.loss - b.loss) / std::max(1e-3, std::abs(b.loss)));
      reused += a.target_frames - a.target_frames_computed;
      EXPECT_EQ(b.target_frames_computed, b.target_frames);
      EXPECT_EQ(a.target_frames, b.target_frames);
    }
    EXPECT_GT(reused, 0) << "the cache was never used";
    EXPECT_EQ(with.updates(), without.updates());
    EXPECT_GT(with.updates(), 3 * c.update.target_update_interval);
    std::printf("%s %s: largest relative loss difference with and without the cache %.2e\n", precision,
                improved ? "improved" : "traditional", worst);
    EXPECT_LT(worst, tolerance) << (improved ? "improved" : "traditional") << ": relative loss difference " << worst;
  }
}

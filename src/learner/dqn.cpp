#include "learner/dqn.h"

#include <malloc.h>

#include <algorithm>
#include <filesystem>
#include <sstream>

#include "learner/adam.h"
#include "learner/checkpoint_file.h"
#include "learner/network.h"
#include "learner/network_io.h"

namespace uav_dqn::learner {

struct DqnLearner::Nets {
  QNetwork online{nullptr}, target{nullptr};
  std::unique_ptr<torch::optim::Adam> optimizer;

  // The target network's frame outputs per replay slot ([capacity, frameOutputSize()] float32:
  // what it computes from one frame alone, QNetworkImpl::frameOutputs) and which of them are
  // current: an entry holds until its slot is written again or the target network changes, so a
  // frame goes through the target's convolutions once per target copy instead of once per sample
  // (update.target_feature_cache).
  torch::Tensor target_outputs;
  std::vector<uint8_t> target_cached;
  void forgetTargetFeatures() { std::fill(target_cached.begin(), target_cached.end(), 0); }
  void forgetTargetFeatures(size_t slot) {
    if (slot < target_cached.size()) target_cached[slot] = 0;
  }
  // The target network's Q [T, N, A] for preprocessed frames x [T, N, 3, S, S] copied from the
  // replay slots `slots` ([T * N]): with `cache`, its frame outputs from the cache where current.
  torch::Tensor targetQ(const torch::Tensor& x, const int64_t* slots, size_t capacity, bool cache,
                        const torch::Tensor& reset = {}, const RecurrentState& initial = {});
  int64_t last_computed = 0;  // frames whose features the last targetQ computed
};

torch::Tensor DqnLearner::Nets::targetQ(const torch::Tensor& x, const int64_t* slots, size_t capacity, bool cache,
                                        const torch::Tensor& reset, const RecurrentState& initial) {
  const int64_t T = x.size(0), N = x.size(1), M = T * N;
  RecurrentState state;
  if (!cache) {
    last_computed = M;
    return target->forward(x, state, false, reset, initial);
  }
  if (!target_outputs.defined()) {
    target_outputs = torch::empty({static_cast<int64_t>(capacity), target->frameOutputSize()});
    target_cached.assign(capacity, 0);
  }
  std::vector<int64_t> rows, fresh;  // frames of slots not cached, one per slot
  last_computed = 0;
  for (int64_t m = 0; m < M; ++m)
    if (!target_cached.at(static_cast<size_t>(slots[m]))) {
      target_cached[static_cast<size_t>(slots[m])] = 1;
      rows.push_back(m), fresh.push_back(slots[m]);
    }
  try {
    if (!rows.empty()) {
      const torch::Tensor o = target->frameOutputs(x.flatten(0, 1).index_select(0, torch::tensor(rows)));
      target_outputs.index_copy_(0, torch::tensor(fresh), o);
    }
    last_computed = static_cast<int64_t>(rows.size());
  } catch (...) {
    for (int64_t s : fresh) target_cached[static_cast<size_t>(s)] = 0;
    throw;
  }
  const torch::Tensor index = torch::from_blob(const_cast<int64_t*>(slots), {M}, torch::kInt64);
  return target->forwardFromFrameOutputs(target_outputs.index_select(0, index).view({T, N, -1}), state, reset, initial);
}

namespace {

std::string tensorBytes(const torch::Tensor& t) {
  const torch::Tensor c = t.contiguous();
  return std::string(reinterpret_cast<const char*>(c.data_ptr<uint8_t>()), static_cast<size_t>(c.numel()));
}

// A checkpoint's save or load frees copies as large as the replay (the archive's record, its bytes,
// the replaced buffer); under tuneProcess's 1 GiB trim threshold glibc would keep them all (a
// resumed learner held 2.1 GB, a fresh one 0.6). Handed back here, once per checkpoint: the update
// loop's own buffers stay allocated, so its pages are not faulted again.
void releaseFreedMemory() { malloc_trim(0); }
struct ReleaseFreedMemoryOnExit {
  ~ReleaseFreedMemoryOnExit() { releaseFreedMemory(); }
};

// A per-transition loss [K, N] averaged over each sample's valid transitions, weighted by the
// samples' importance-sampling weights, averaged over the batch.
torch::Tensor sequenceMean(const torch::Tensor& per_step, const torch::Tensor& valid, const torch::Tensor& weights) {
  const torch::Tensor per_sequence = (per_step * valid).sum(0) / valid.sum(0).clamp_min(1.0);  // [N]
  return (weights * per_sequence).mean();
}

}  // namespace

torch::Tensor weightedLoss(const torch::Tensor& q_sa, const torch::Tensor& targets, const torch::Tensor& valid,
                           const torch::Tensor& weights, bool huber) {
  namespace F = torch::nn::functional;
  const torch::Tensor per_step = huber ? F::smooth_l1_loss(q_sa, targets, F::SmoothL1LossFuncOptions().reduction(torch::kNone))
                                       : (q_sa - targets).pow(2);
  return sequenceMean(per_step, valid, weights);
}

torch::Tensor marginLoss(const torch::Tensor& q, const torch::Tensor& actions, const torch::Tensor& demonstrations,
                         const torch::Tensor& valid, const torch::Tensor& weights, double margin) {
  const torch::Tensor a = actions.unsqueeze(2);
  const torch::Tensor margins = torch::full_like(q, margin).scatter_(2, a, 0.0);  // 0 at a_E
  const torch::Tensor per_step = (q + margins).amax(2) - q.gather(2, a).squeeze(2);
  return sequenceMean(per_step * demonstrations, valid, weights);
}

ReplayConfig replayLayout(const LearnerConfig& c) {
  ReplayConfig r = c.replay;
  if (!c.network.recurrent) r.sequence_length = c.update.n_step, r.burn_in = 0;  // chains of n transitions
  return r;
}

DqnLearner::DqnLearner(const LearnerConfig& config)
    : config_(config), nets_(std::make_unique<Nets>()), rng_(config.seed) {
  config_.validate();
  tuneProcess(config_.torch_threads);
  torch::manual_seed(config_.seed);
  nets_->online = QNetwork(config_.network);
  nets_->target = QNetwork(config_.network);
  copyWeights(nets_->online, nets_->target);
  nets_->target->eval();
  nets_->optimizer = std::make_unique<torch::optim::Adam>(
      nets_->online->parameters(), torch::optim::AdamOptions(config_.update.learning_rate));
  const int frame_bytes = config_.network.input_size * config_.network.input_size * config_.network.channels();
  const int state_size = config_.network.recurrent && config_.replay.stored_state ? config_.network.lstm_units : 0;
  replay_ = std::make_unique<ReplayBuffer>(replayLayout(config_), frame_bytes, state_size);
}

DqnLearner::~DqnLearner() = default;

Precision DqnLearner::precision() const { return nets_->online->precision(); }
QNetwork& DqnLearner::online() { return nets_->online; }

void DqnLearner::observe(const ObservationRecord& obs) {
  nets_->forgetTargetFeatures(replay_->add(obs));
  if (obs.step > 0) ++env_steps_;
}

bool DqnLearner::ready() const {
  return replay_->transitions() >= static_cast<size_t>(config_.update.batch_size);
}

double DqnLearner::beta() const {
  return config_.replay.prioritized ? importanceBeta(config_.replay, updates_) : 1.0;
}

UpdateStats DqnLearner::update() {
  if (!ready()) throw std::logic_error("learner: the replay holds fewer complete transitions than a batch");
  const NetworkConfig& net = config_.network;
  const double beta_now = beta();
  SequenceBatch b = replay_->sample(config_.update.batch_size, beta_now, rng_);
  const int64_t T = b.time, N = b.n, L = b.length, B = b.burn_in, S = net.input_size;
  const double gamma = config_.update.gamma;

  const torch::Tensor frames = torch::from_blob(b.frames.data(), {T, N, S, S, net.channels()}, torch::kUInt8);
  const torch::Tensor actions = torch::from_blob(b.actions.data(), {L, N}, torch::kInt64);
  const torch::Tensor rewards = torch::from_blob(b.rewards.data(), {L, N}, torch::kFloat32);
  const torch::Tensor terminals = torch::from_blob(b.terminals.data(), {L, N}, torch::kFloat32);
  const torch::Tensor mask = torch::from_blob(b.mask.data(), {L, N}, torch::kFloat32);
  const torch::Tensor weights = torch::from_blob(b.weights.data(), {N}, torch::kFloat32);
  const bool noise = net.feature_noise_std > 0 && env_steps_ < net.feature_noise_until;

  // q_sa, targets, valid: [K, N], the K transitions of each sample that enter the loss; q_k: [K, N, A].
  torch::Tensor q_sa, q_k, targets, valid;
  RecurrentState s_online;
  const bool cache = config_.update.target_feature_cache;
  if (!net.recurrent) {
    // One transition per sample with an n-step return (n = L; n = 1 is Eq. 5): from frame 0 to
    // the chain's last frame, which the replay pads into frame L.
    const torch::Tensor x = nets_->online->input(frames.index_select(0, torch::tensor({int64_t{0}, L})));  // [2, N, ...]
    const torch::Tensor q = nets_->online->forward(x, s_online, noise, {}, {}, 0, 1);  // grad: frame 0
    q_k = q.slice(0, 0, 1);
    q_sa = q[0].gather(1, actions[0].unsqueeze(1)).squeeze(1).unsqueeze(0);           // [1, N]
    torch::NoGradGuard no_grad;
    const torch::Tensor powers = torch::pow(gamma, torch::arange(L, torch::kFloat32)).unsqueeze(1);  // [L, 1]
    const torch::Tensor returns = (rewards * mask * powers).sum(0);
    const torch::Tensor discount = torch::pow(gamma, mask.sum(0));   // gamma^(transitions in the chain)
    const torch::Tensor terminal = (terminals * mask).amax(0);       // a crash can only end the chain
    const torch::Tensor qt =
        nets_->targetQ(x.slice(0, 1), &b.slots[static_cast<size_t>(L * N)], replay_->capacity(), cache)[0];
    targets = doubleDqnTargets(q[1].detach(), qt, returns, terminal, discount).unsqueeze(0);
    valid = torch::ones({1, N});
  } else {
    const torch::Tensor x = nets_->online->input(frames);
    const torch::Tensor reset = torch::from_blob(b.reset.data(), {T, N}, torch::kUInt8).to(torch::kBool);
    RecurrentState initial;
    if (b.state_size > 0) {
      initial.h = torch::from_blob(b.h0.data(), {1, N, b.state_size}, torch::kFloat32);
      initial.c = torch::from_blob(b.c0.data(), {1, N, b.state_size}, torch::kFloat32);
    }
    // Online: gradient only where Q(s_t, a_t) is taken, frames [B, B + L); the last frame only
    // feeds the argmax. The target network unrolls the same frames from the same state.
    const torch::Tensor q = nets_->online->forward(x, s_online, noise, reset, initial, B, B + L);  // [T, N, A]
    q_k = q.slice(0, B, B + L);
    q_sa = q_k.gather(2, actions.unsqueeze(2)).squeeze(2);                                        // [L, N]
    torch::NoGradGuard no_grad;
    const torch::Tensor qt =
        nets_->targetQ(x, b.slots.data(), replay_->capacity(), cache, reset, initial).slice(0, B + 1);
    targets = doubleDqnTargets(q.slice(0, B + 1, B + L + 1).detach(), qt, rewards, terminals, gamma);
    valid = mask;
  }
  const torch::Tensor td = q_sa - targets;
  const torch::Tensor steps = valid.sum(0).clamp_min(1.0);
  torch::Tensor loss = weightedLoss(q_sa, targets, valid, weights, config_.update.huber);
  const DemonstrationConfig& demo = config_.demonstrations;
  torch::Tensor margin_loss, demonstrations;
  if (demo.on()) {
    const int64_t K = q_sa.size(0);
    demonstrations = torch::from_blob(b.demonstrations.data(), {L, N}, torch::kFloat32).slice(0, 0, K);
    margin_loss = demo.weight * marginLoss(q_k, actions.slice(0, 0, K), demonstrations, valid, weights, demo.margin);
    loss = loss + margin_loss;
  }

  // Gradients start undefined rather than zeroed: the backward writes them instead of adding to
  // zeros (every parameter gets one in every update, so Adam steps them all as before).
  for (auto& p : nets_->online->parameters()) p.mutable_grad().reset();
  loss.backward();
  if (config_.update.grad_clip_norm > 0)
    torch::nn::utils::clip_grad_norm_(nets_->online->parameters(), config_.update.grad_clip_norm);
  adamStep(*nets_->optimizer);

  // Priorities: eta * max + (1 - eta) * mean of |TD| over each sequence's steps.
  const torch::Tensor abs_td = td.detach().abs() * valid;
  const torch::Tensor prio = config_.replay.eta * std::get<0>(abs_td.max(0)) +
                             (1.0 - config_.replay.eta) * abs_td.sum(0) / steps;
  const torch::Tensor prio_d = prio.to(torch::kFloat64).contiguous();
  replay_->updatePriorities(b.starts, std::vector<double>(prio_d.data_ptr<double>(), prio_d.data_ptr<double>() + N));

  ++updates_;
  if (updates_ % config_.update.target_update_interval == 0) {
    copyWeights(nets_->online, nets_->target);
    nets_->forgetTargetFeatures();
  }

  UpdateStats s;
  const torch::Tensor q_valid = q_sa.detach().masked_select(valid > 0);
  s.loss = loss.item<double>();
  s.mean_q = q_valid.mean().item<double>();
  s.max_q = q_valid.max().item<double>();
  s.mean_abs_td = (abs_td.sum() / valid.sum()).item<double>();
  s.beta = beta_now;
  s.feature_std = nets_->online->lastFeatureStd();
  s.sampled_slots = b.starts;
  s.noise = noise;
  s.target_frames = net.recurrent ? T * N : N;
  s.target_frames_computed = nets_->last_computed;
  if (demo.on()) {
    s.margin_loss = margin_loss.item<double>();
    s.demonstration_share = ((demonstrations * valid).sum() / valid.sum().clamp_min(1.0)).item<double>();
  }
  return s;
}

std::string DqnLearner::exportPolicy(bool bfloat16_weights) const {
  return writePolicy(nets_->online, config_.network, config_.name, bfloat16_weights);
}

std::string DqnLearner::checkpointBytes(bool with_replay) const {
  torch::serialize::OutputArchive archive;
  archive.write("meta/format", c10::IValue(std::string(kCheckpointFormat)));
  archive.write("meta/signature", c10::IValue(config_.network.signature()));
  archive.write("meta/algorithm", c10::IValue(config_.name));
  archive.write("meta/config", c10::IValue(toYaml(config_)));
  archive.write("counters", torch::tensor({updates_, env_steps_}, torch::kInt64));
  archive.write("episodes", torch::tensor({episodes_.load()}, torch::kInt64));
  std::ostringstream rng;
  rng << rng_;
  archive.write("rng", c10::IValue(rng.str()));
  archive.write("torch_rng", at::detail::getDefaultCPUGenerator().get_state());
  torch::serialize::OutputArchive online, target, optimizer;
  nets_->online->save(online);
  nets_->target->save(target);
  nets_->optimizer->save(optimizer);
  archive.write("online", online);
  archive.write("target", target);
  archive.write("optimizer", optimizer);
  // The replay's bytes go into the archive without a copy: the tensor views the string, which
  // outlives the save below.
  const std::string replay = with_replay ? replay_->serialize() : std::string();
  if (with_replay)
    archive.write("replay", torch::from_blob(const_cast<char*>(replay.data()), {static_cast<int64_t>(replay.size())},
                                             torch::kUInt8));
  // The archive is the replay, the two networks and Adam's two moments (4 x the weights) and a
  // little more: reserved once, so that a replay of gigabytes is not copied by the string's growth.
  int64_t weight_bytes = 0;
  for (const auto& p : nets_->online->parameters()) weight_bytes += p.numel() * p.element_size();
  std::string bytes;
  bytes.reserve(replay.size() + 4 * static_cast<size_t>(weight_bytes) + (1 << 20));
  try {
    archive.save_to([&](const void* data, size_t n) -> size_t {
      bytes.append(static_cast<const char*>(data), n);
      return n;
    });
  } catch (const c10::Error& e) {
    throw CheckpointError(std::string("cannot serialise the checkpoint: ") + e.what_without_backtrace());
  }
  return bytes;
}

void DqnLearner::saveCheckpoint(const std::string& path, bool with_replay) const {
  writeCheckpointFile(path, checkpointBytes(with_replay));
}

void DqnLearner::loadCheckpoint(const std::string& path) {
  const ReleaseFreedMemoryOnExit release;  // also after a failed load
  if (!std::filesystem::exists(path)) throw CheckpointError(path + ": checkpoint does not exist");
  try {
    torch::serialize::InputArchive archive;
    archive.load_from(path);
    const std::string format = readString(archive, "meta/format");
    if (format != kCheckpointFormat)
      throw CheckpointError(path + ": not a uav_dqn checkpoint (format '" + format + "')");
    // Everything into fresh objects first: a failure leaves this learner as it was.
    QNetwork online = readNetwork(archive, "online", config_.network, path);
    QNetwork target = readNetwork(archive, "target", config_.network, path);
    target->eval();
    auto optimizer = std::make_unique<torch::optim::Adam>(online->parameters(),
                                                          torch::optim::AdamOptions(config_.update.learning_rate));
    torch::serialize::InputArchive opt;
    archive.read("optimizer", opt);
    optimizer->load(opt);
    torch::Tensor counters, torch_rng;
    archive.read("counters", counters);
    archive.read("torch_rng", torch_rng);
    std::mt19937_64 rng;
    std::istringstream(readString(archive, "rng")) >> rng;
    auto replay = std::make_unique<ReplayBuffer>(*replay_);
    torch::Tensor replay_bytes;
    if (archive.try_read("replay", replay_bytes)) replay->deserialize(tensorBytes(replay_bytes));
    if (counters.numel() != 2) throw CheckpointError(path + ": corrupt counters");
    torch::Tensor episodes = torch::zeros({1}, torch::kInt64);  // a checkpoint from before 2026-12-17 has none
    if (archive.try_read("episodes", episodes) && episodes.numel() != 1)
      throw CheckpointError(path + ": corrupt episode count");

    nets_->online = online;
    nets_->target = target;
    nets_->optimizer = std::move(optimizer);
    nets_->forgetTargetFeatures();  // another target network and replay
    replay_ = std::move(replay);
    rng_ = rng;
    updates_ = counters[0].item<int64_t>();
    env_steps_ = counters[1].item<int64_t>();
    episodes_ = episodes[0].item<int64_t>();
    at::Generator generator = at::detail::getDefaultCPUGenerator();
    generator.set_state(torch_rng);
  } catch (const CheckpointError&) {
    throw;
  } catch (const std::exception& e) {
    std::string what = e.what();
    if (const auto* c10e = dynamic_cast<const c10::Error*>(&e)) what = c10e->what_without_backtrace();
    throw CheckpointError(path + ": corrupt or incompatible checkpoint: " + what.substr(0, 300));
  }
}

}  // namespace uav_dqn::learner

#include "learner/policy.h"

#include <malloc.h>

#include <algorithm>
#include <cstdio>
#include <limits>
#include <sstream>

#include "learner/network_io.h"

namespace uav_dqn::learner {
namespace {

const bool kTuned = [] {
  tuneProcess(1);
  return true;
}();

}  // namespace

void tuneProcess(int threads) {
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  // One arena: the thresholds above govern the main arena only. A thread's own arena (the learner
  // node updates in a thread of its own, torch computes in OpenMP threads) is made of heaps of at
  // most 64 MB that glibc unmaps once they are free and maps again on the next update (measured in
  // a training: 18k page faults per second in the learner). Effective for threads started after it.
  mallopt(M_ARENA_MAX, 1);
  at::set_num_threads(threads);
}

void copyWeights(QNetwork& from, QNetwork& to) {
  torch::NoGradGuard no_grad;
  auto src = from->parameters();
  auto dst = to->parameters();
  for (size_t i = 0; i < src.size(); ++i) dst[i].copy_(src[i]);
}

std::string readString(torch::serialize::InputArchive& a, const std::string& key) {
  c10::IValue v;
  a.read(key, v);
  if (!v.isString()) throw CheckpointError("entry '" + key + "' is not a string");
  return v.toStringRef();
}

QNetwork readNetwork(torch::serialize::InputArchive& archive, const std::string& key, const NetworkConfig& config,
                     const std::string& source) {
  const std::string signature = readString(archive, "meta/signature");
  if (signature != config.signature())
    throw CheckpointError(source + ": architecture mismatch: it holds a network '" + signature +
                          "', the configuration needs '" + config.signature() + "'");
  QNetwork net(config);
  c10::IValue weights;
  if (archive.try_read("meta/weights", weights) && weights.isString() && weights.toStringRef() == "bfloat16")
    net->to(torch::kBFloat16);  // the archive's dtype, for loading
  torch::serialize::InputArchive sub;
  if (!archive.try_read(key, sub)) throw CheckpointError(source + ": no '" + key + "' network in it");
  net->load(sub);
  net->restoreLayout();  // weights stored in bfloat16 (a compact policy) compute from float32 again
  return net;
}

std::string writePolicy(QNetwork& net, const NetworkConfig& config, const std::string& algorithm, bool bfloat16_weights) {
  torch::serialize::OutputArchive archive;
  archive.write("meta/format", c10::IValue(std::string(kPolicyFormat)));
  archive.write("meta/signature", c10::IValue(config.signature()));
  archive.write("meta/algorithm", c10::IValue(algorithm));
  archive.write("meta/weights", c10::IValue(std::string(bfloat16_weights ? "bfloat16" : "float32")));
  torch::serialize::OutputArchive weights;
  if (bfloat16_weights) {
    // Half the bytes: every parameter rounded to bfloat16 (after loading, the network computes from
    // float32 weights again, in its configured precision).
    QNetwork compact(config);
    copyWeights(net, compact);
    compact->to(torch::kBFloat16);
    compact->save(weights);
  } else {
    net->save(weights);
  }
  archive.write("online", weights);
  std::ostringstream out;
  archive.save_to(out);
  return out.str();
}

Policy::Policy(const NetworkConfig& config, uint64_t seed) : config_(config), rng_(seed) {
  net_ = std::make_unique<QNetwork>(config_);
  (*net_)->eval();
}

Policy::~Policy() = default;

void Policy::loadWeights(const std::string& bytes) {
  try {
    torch::serialize::InputArchive archive;
    archive.load_from(bytes.data(), bytes.size());
    const std::string format = readString(archive, "meta/format");
    if (format != kPolicyFormat && format != kCheckpointFormat)
      throw CheckpointError("not a uav_dqn policy (format '" + format + "')");
    QNetwork net = readNetwork(archive, "online", config_, "policy");
    net->eval();
    *net_ = net;
  } catch (const CheckpointError&) {
    throw;
  } catch (const std::exception& e) {
    std::string what = e.what();
    if (const auto* c10e = dynamic_cast<const c10::Error*>(&e)) what = c10e->what_without_backtrace();
    throw CheckpointError("corrupt policy weights: " + what.substr(0, 300));
  }
}

void Policy::loadCheckpointWeights(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw CheckpointError(path + ": checkpoint does not exist or cannot be read");
  std::string bytes;
  char buf[1 << 16];
  for (size_t n; (n = std::fread(buf, 1, sizeof(buf), f)) > 0;) bytes.append(buf, n);
  std::fclose(f);
  try {
    loadWeights(bytes);
  } catch (const CheckpointError& e) {
    throw CheckpointError(path + ": " + e.what());
  }
}

std::string Policy::exportWeights(const std::string& algorithm, bool bfloat16_weights) const {
  return writePolicy(*net_, config_, algorithm, bfloat16_weights);
}

ActResult Policy::act(const uint8_t* pixels, RecurrentState& state, double greedy_probability, bool noise) {
  ActResult r;
  r.greedy = std::uniform_real_distribution<double>(0.0, 1.0)(rng_) < greedy_probability;
  // A random action of a feed-forward network needs no forward pass (a recurrent one still
  // advances its state).
  if (!r.greedy && !config_.recurrent) {
    r.action = std::uniform_int_distribution<int>(0, config_.num_actions - 1)(rng_);
    r.q_value = std::numeric_limits<float>::quiet_NaN();
    return r;
  }
  torch::NoGradGuard no_grad;
  const int64_t S = config_.input_size;
  const torch::Tensor x =
      (*net_)->input(torch::from_blob(const_cast<uint8_t*>(pixels), {1, 1, S, S, config_.channels()}, torch::kUInt8));
  const torch::Tensor q = (*net_)->forward(x, state, noise).reshape({-1}).contiguous();
  r.q.assign(q.data_ptr<float>(), q.data_ptr<float>() + q.numel());
  r.action = r.greedy ? static_cast<int>(std::max_element(r.q.begin(), r.q.end()) - r.q.begin())
                      : std::uniform_int_distribution<int>(0, config_.num_actions - 1)(rng_);
  r.q_value = r.q[r.action];
  return r;
}

}  // namespace uav_dqn::learner

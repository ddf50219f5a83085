#include "learner/config.h"

#include <cmath>
#include <fstream>
#include <algorithm>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

namespace uav_dqn::learner {

std::string NetworkConfig::signature() const {
  std::ostringstream s;
  s << "in" << input_size << "-a" << num_actions << "-" << backbone;
  if (recurrent) s << "-lstm" << lstm_units;
  s << "-fc" << fc_units;
  if (dueling) s << "-duel";
  if (input != "rgb") s << "-" << input;  // rgb's signature as before: older checkpoints load
  if (depth_valid_channel) s << "-valid";
  return s.str();
}

void LearnerConfig::validate() const {
  auto need = [](bool ok, const std::string& what) {
    if (!ok) throw ConfigError("learner config: " + what);
  };
  const NetworkConfig& n = network;
  need(n.input_size >= 55 && n.input_size <= 512,
       "network.input_size must be in [55, 512] (the C3F2 backbone's VALID 5x5 conv needs 55 pixels)");
  need(n.backbone == "c3f2" || n.backbone == "same5", "network.backbone must be c3f2 or same5");
  need(n.input == "rgb" || n.input == "depth" || n.input == "rgbd", "network.input must be rgb, depth or rgbd");
  need(n.depth_max_m > 0 && n.depth_max_m <= 1000, "network.depth_max_m must be in (0, 1000]");
  need(n.depth_hole_fill_px >= 0 && n.depth_hole_fill_px <= 64, "network.depth_hole_fill_px must be in [0, 64]");
  need(!n.depth_valid_channel || n.input == "depth", "network.depth_valid_channel needs network.input depth");
  need(n.precision == "auto" || n.precision == "float32" || n.precision == "bfloat16",
       "network.precision must be auto, float32 or bfloat16");
  need(n.num_actions >= 1 && n.num_actions <= 65534, "network.num_actions must be in [1, 65534]");
  need(n.lstm_units >= 1 && n.lstm_units <= 8192, "network.lstm_units must be in [1, 8192]");
  need(n.fc_units >= 1 && n.fc_units <= 16384, "network.fc_units must be in [1, 16384]");
  need(n.feature_noise_std >= 0 && std::isfinite(n.feature_noise_std), "network.feature_noise_std must be >= 0");
  need(n.feature_noise_until >= 0, "network.feature_noise_until must be >= 0");
  const ReplayConfig& r = replay;
  need(r.capacity >= 2 && r.capacity <= 10'000'000, "replay.capacity must be in [2, 1e7]");
  need(r.alpha >= 0 && r.alpha <= 1, "replay.alpha must be in [0, 1]");
  need(r.beta0 >= 0 && r.beta0 <= 1, "replay.beta0 must be in [0, 1]");
  need(r.beta_anneal_updates >= 1, "replay.beta_anneal_updates must be >= 1");
  need(r.priority_floor > 0 && r.priority_floor < 1, "replay.priority_floor must be in (0, 1)");
  need(r.sequence_length >= 1 && r.sequence_length <= 256, "replay.sequence_length must be in [1, 256]");
  need(r.burn_in >= 0 && r.burn_in <= 256, "replay.burn_in must be in [0, 256]");
  need(r.eta >= 0 && r.eta <= 1, "replay.eta must be in [0, 1]");
  need(n.recurrent || (r.sequence_length == 1 && r.burn_in == 0),
       "replay.sequence_length > 1 and burn_in need network.recurrent");
  const ExplorationConfig& e = exploration;
  need(e.eps_min >= 0 && e.eps_min <= e.eps_max && e.eps_max <= 1, "exploration: need 0 <= eps_min <= eps_max <= 1");
  need(e.alpha > 0 && e.beta > 0 && std::isfinite(e.alpha) && std::isfinite(e.beta),
       "exploration.alpha and beta must be positive");
  need(e.wait_before_train >= 0 && e.saturation > e.wait_before_train,
       "exploration: need 0 <= wait_before_train < saturation");
  const UpdateConfig& u = update;
  need(u.batch_size >= 1 && u.batch_size <= 4096, "update.batch_size must be in [1, 4096]");
  need(u.gamma >= 0 && u.gamma <= 1, "update.gamma must be in [0, 1]");
  need(u.learning_rate > 0 && u.learning_rate < 1, "update.learning_rate must be in (0, 1)");
  need(u.grad_clip_norm >= 0 && std::isfinite(u.grad_clip_norm), "update.grad_clip_norm must be >= 0");
  need(u.target_update_interval >= 1, "update.target_update_interval must be >= 1");
  need(u.train_interval >= 1, "update.train_interval must be >= 1");
  need(u.n_step >= 1 && u.n_step <= 64, "update.n_step must be in [1, 64]");
  need(u.n_step == 1 || !n.recurrent, "update.n_step > 1 needs a non-recurrent network (the LSTM trains on sequences)");
  need(r.capacity > u.batch_size, "replay.capacity must exceed update.batch_size");
  need(torch_threads >= 1 && torch_threads <= 64, "torch_threads must be in [1, 64]");
  const DemonstrationConfig& d = demonstrations;
  need(d.episode_share >= 0 && d.episode_share <= 1, "demonstrations.episode_share must be in [0, 1]");
  need(d.until >= 0, "demonstrations.until must be >= 0");
  need(d.margin >= 0 && std::isfinite(d.margin), "demonstrations.margin must be >= 0");
  need(d.weight >= 0 && std::isfinite(d.weight), "demonstrations.weight must be >= 0");
}

namespace {

// Reads a map's keys into fields; anything unknown is an error naming it.
class Fields {
 public:
  Fields(const YAML::Node& node, std::string where) : node_(node), where_(std::move(where)) {
    if (node_ && !node_.IsMap()) throw ConfigError(where_ + " must be a map");
  }
  template <typename T>
  void get(const std::string& key, T& out) {
    seen_.insert(key);
    if (!node_ || !node_[key]) return;
    try {
      out = node_[key].as<T>();
    } catch (const YAML::Exception&) {
      throw ConfigError(where_ + "." + key + " has the wrong type");
    }
  }
  void allow(const std::string& key) { seen_.insert(key); }  // read elsewhere
  void finish() const {
    if (!node_) return;
    for (const auto& kv : node_) {
      const std::string k = kv.first.as<std::string>();
      if (!seen_.count(k)) throw ConfigError(where_ + ": unknown key '" + k + "'");
    }
  }

 private:
  YAML::Node node_;
  std::string where_;
  std::set<std::string> seen_;
};

}  // namespace

LearnerConfig parseLearnerConfig(const std::string& text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(source + ": line " + std::to_string(e.mark.line + 1) + ": invalid YAML: " + e.msg);
  }
  if (!root.IsMap()) throw ConfigError(source + ": an algorithm file must be a YAML map");
  LearnerConfig c;
  Fields top(root, source);
  top.get("name", c.name);
  int64_t seed = static_cast<int64_t>(c.seed);
  top.get("seed", seed);
  if (seed < 0) throw ConfigError(source + ": seed must be >= 0");
  c.seed = static_cast<uint64_t>(seed);
  top.get("torch_threads", c.torch_threads);
  for (const char* section : {"network", "replay", "exploration", "update", "demonstrations"}) top.allow(section);
  top.finish();

  Fields n(root["network"], source + ": network");
  n.get("input_size", c.network.input_size);
  n.get("input", c.network.input);
  n.get("depth_max_m", c.network.depth_max_m);
  n.get("depth_hole_fill_px", c.network.depth_hole_fill_px);
  n.get("depth_valid_channel", c.network.depth_valid_channel);
  n.get("num_actions", c.network.num_actions);
  n.get("recurrent", c.network.recurrent);
  n.get("lstm_units", c.network.lstm_units);
  n.get("fc_units", c.network.fc_units);
  n.get("feature_noise_std", c.network.feature_noise_std);
  n.get("feature_noise_until", c.network.feature_noise_until);
  n.get("noise_when_acting", c.network.noise_when_acting);
  n.get("dueling", c.network.dueling);
  n.get("backbone", c.network.backbone);
  n.get("precision", c.network.precision);
  n.finish();

  Fields r(root["replay"], source + ": replay");
  r.get("capacity", c.replay.capacity);
  r.get("prioritized", c.replay.prioritized);
  r.get("alpha", c.replay.alpha);
  r.get("beta0", c.replay.beta0);
  r.get("beta_anneal_updates", c.replay.beta_anneal_updates);
  r.get("priority_floor", c.replay.priority_floor);
  r.get("sequence_length", c.replay.sequence_length);
  r.get("burn_in", c.replay.burn_in);
  r.get("stored_state", c.replay.stored_state);
  r.get("eta", c.replay.eta);
  r.finish();

  Fields e(root["exploration"], source + ": exploration");
  std::string schedule = c.exploration.schedule == ExplorationConfig::Schedule::kDynamic ? "dynamic" : "linear";
  e.get("schedule", schedule);
  if (schedule == "dynamic") c.exploration.schedule = ExplorationConfig::Schedule::kDynamic;
  else if (schedule == "linear") c.exploration.schedule = ExplorationConfig::Schedule::kLinear;
  else throw ConfigError(source + ": exploration.schedule must be dynamic or linear, got '" + schedule + "'");
  e.get("eps_min", c.exploration.eps_min);
  e.get("eps_max", c.exploration.eps_max);
  e.get("alpha", c.exploration.alpha);
  e.get("beta", c.exploration.beta);
  e.get("wait_before_train", c.exploration.wait_before_train);
  e.get("saturation", c.exploration.saturation);
  e.finish();

  Fields u(root["update"], source + ": update");
  u.get("batch_size", c.update.batch_size);
  u.get("gamma", c.update.gamma);
  u.get("learning_rate", c.update.learning_rate);
  std::string loss = c.update.huber ? "huber" : "mse";
  u.get("loss", loss);
  if (loss != "mse" && loss != "huber") throw ConfigError(source + ": update.loss must be mse or huber");
  c.update.huber = loss == "huber";
  u.get("grad_clip_norm", c.update.grad_clip_norm);
  u.get("target_update_interval", c.update.target_update_interval);
  u.get("train_interval", c.update.train_interval);
  u.get("n_step", c.update.n_step);
  u.get("target_feature_cache", c.update.target_feature_cache);
  u.finish();

  Fields d(root["demonstrations"], source + ": demonstrations");
  d.get("episode_share", c.demonstrations.episode_share);
  d.get("until", c.demonstrations.until);
  d.get("margin", c.demonstrations.margin);
  d.get("weight", c.demonstrations.weight);
  d.finish();

  try {
    c.validate();
  } catch (const ConfigError& err) {
    throw ConfigError(source + ": " + err.what());
  }
  return c;
}

LearnerConfig loadLearnerConfig(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open algorithm file (missing or unreadable)");
  std::stringstream ss;
  ss << in.rdbuf();
  return parseLearnerConfig(ss.str(), path);
}

std::string toYaml(const LearnerConfig& c) {
  YAML::Emitter y;
  y << YAML::BeginMap << YAML::Key << "name" << YAML::Value << c.name << YAML::Key << "seed" << YAML::Value
    << c.seed << YAML::Key << "torch_threads" << YAML::Value << c.torch_threads;
  y << YAML::Key << "network" << YAML::Value << YAML::BeginMap << YAML::Key << "input_size" << YAML::Value
    << c.network.input_size << YAML::Key << "input" << YAML::Value << c.network.input << YAML::Key
    << "depth_max_m" << YAML::Value << c.network.depth_max_m << YAML::Key << "depth_hole_fill_px" << YAML::Value
    << c.network.depth_hole_fill_px << YAML::Key << "depth_valid_channel" << YAML::Value
    << c.network.depth_valid_channel << YAML::Key << "num_actions" << YAML::Value << c.network.num_actions << YAML::Key
    << "recurrent" << YAML::Value << c.network.recurrent << YAML::Key << "lstm_units" << YAML::Value
    << c.network.lstm_units << YAML::Key << "fc_units" << YAML::Value << c.network.fc_units << YAML::Key
    << "feature_noise_std" << YAML::Value << c.network.feature_noise_std << YAML::Key << "feature_noise_until"
    << YAML::Value << c.network.feature_noise_until << YAML::Key << "noise_when_acting" << YAML::Value
    << c.network.noise_when_acting << YAML::Key << "dueling" << YAML::Value << c.network.dueling << YAML::Key
    << "backbone" << YAML::Value << c.network.backbone << YAML::Key << "precision" << YAML::Value
    << c.network.precision << YAML::EndMap;
  y << YAML::Key << "replay" << YAML::Value << YAML::BeginMap << YAML::Key << "capacity" << YAML::Value
    << c.replay.capacity << YAML::Key << "prioritized" << YAML::Value << c.replay.prioritized << YAML::Key
    << "alpha" << YAML::Value << c.replay.alpha << YAML::Key << "beta0" << YAML::Value << c.replay.beta0
    << YAML::Key << "beta_anneal_updates" << YAML::Value << c.replay.beta_anneal_updates << YAML::Key
    << "priority_floor" << YAML::Value << c.replay.priority_floor << YAML::Key << "sequence_length"
    << YAML::Value << c.replay.sequence_length << YAML::Key << "burn_in" << YAML::Value << c.replay.burn_in
    << YAML::Key << "stored_state" << YAML::Value << c.replay.stored_state << YAML::Key << "eta" << YAML::Value
    << c.replay.eta << YAML::EndMap;
  y << YAML::Key << "exploration" << YAML::Value << YAML::BeginMap << YAML::Key << "schedule" << YAML::Value
    << (c.exploration.schedule == ExplorationConfig::Schedule::kDynamic ? "dynamic" : "linear") << YAML::Key
    << "eps_min" << YAML::Value << c.exploration.eps_min << YAML::Key << "eps_max" << YAML::Value
    << c.exploration.eps_max << YAML::Key << "alpha" << YAML::Value << c.exploration.alpha << YAML::Key << "beta"
    << YAML::Value << c.exploration.beta << YAML::Key << "wait_before_train" << YAML::Value
    << c.exploration.wait_before_train << YAML::Key << "saturation" << YAML::Value << c.exploration.saturation
    << YAML::EndMap;
  y << YAML::Key << "update" << YAML::Value << YAML::BeginMap << YAML::Key << "batch_size" << YAML::Value
    << c.update.batch_size << YAML::Key << "gamma" << YAML::Value << c.update.gamma << YAML::Key
    << "learning_rate" << YAML::Value << c.update.learning_rate << YAML::Key << "loss" << YAML::Value
    << (c.update.huber ? "huber" : "mse") << YAML::Key << "grad_clip_norm" << YAML::Value
    << c.update.grad_clip_norm << YAML::Key << "target_update_interval" << YAML::Value
    << c.update.target_update_interval << YAML::Key << "train_interval" << YAML::Value << c.update.train_interval
    << YAML::Key << "n_step" << YAML::Value << c.update.n_step << YAML::Key << "target_feature_cache" << YAML::Value
    << c.update.target_feature_cache << YAML::EndMap;
  y << YAML::Key << "demonstrations" << YAML::Value << YAML::BeginMap << YAML::Key << "episode_share" << YAML::Value
    << c.demonstrations.episode_share << YAML::Key << "until" << YAML::Value << c.demonstrations.until << YAML::Key
    << "margin" << YAML::Value << c.demonstrations.margin << YAML::Key << "weight" << YAML::Value
    << c.demonstrations.weight << YAML::EndMap << YAML::EndMap;
  return std::string(y.c_str()) + "\n";
}

double greedyProbability(const ExplorationConfig& c, int64_t t) {
  if (t < c.wait_before_train) return 0.0;
  const double x = static_cast<double>(t - c.wait_before_train) / static_cast<double>(c.saturation - c.wait_before_train);
  double eps;
  if (c.schedule == ExplorationConfig::Schedule::kDynamic)
    eps = c.eps_min + (c.eps_max - c.eps_min) * (1.0 - std::exp(-c.alpha * std::pow(x, c.beta)));
  else
    eps = c.eps_min + (c.eps_max - c.eps_min) * x;
  return std::clamp(eps, c.eps_min, c.eps_max);
}

double importanceBeta(const ReplayConfig& c, int64_t updates) {
  const double f = std::min(1.0, static_cast<double>(std::max<int64_t>(updates, 0)) / c.beta_anneal_updates);
  return c.beta0 + (1.0 - c.beta0) * f;
}

void overridePrecision(LearnerConfig& config, const std::string& precision) {
  if (precision.empty()) return;
  if (precision != "auto" && precision != "float32" && precision != "bfloat16")
    throw ConfigError("precision must be auto, float32 or bfloat16 (or empty: the algorithm file's), got '" +
                      precision + "'");
  config.network.precision = precision;
}

}  // namespace uav_dqn::learner

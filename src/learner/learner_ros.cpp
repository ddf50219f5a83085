#include "learner/learner_ros.h"

#include <chrono>
#include <ctime>
#include <filesystem>

#include <ros/package.h>
#include <sensor_msgs/image_encodings.h>

#include "common/atomic_file.h"
#include "common/params.h"
#include "common/wall_throttle.h"
#include "common/run_dir.h"
#include "common/process.h"
#include "learner/progress.h"
#include "uav_dqn/Action.h"
#include "uav_dqn/TrainStats.h"

namespace uav_dqn {
namespace fs = std::filesystem;

namespace {

std::string newestRunWithCheckpoint(const std::string& root) {
  std::string best;
  fs::file_time_type best_time;
  if (!fs::is_directory(root)) return best;
  for (const auto& e : fs::directory_iterator(root)) {
    const fs::path ck = e.path() / "checkpoint.pt";
    if (fs::exists(ck) && (best.empty() || fs::last_write_time(ck) > best_time))
      best = e.path().string(), best_time = fs::last_write_time(ck);
  }
  return best;
}

}  // namespace

std::string LearnerRos::checkExperience(const Experience& e, const learner::NetworkConfig& net) {
  const auto& img = e.observation;
  if (img.encoding != net.encoding())
    return "observation encoding '" + img.encoding + "' is not " + net.encoding() + " (network.input " + net.input + ")";
  if (static_cast<int>(img.width) != net.input_size || static_cast<int>(img.height) != net.input_size)
    return "observation is " + std::to_string(img.width) + "x" + std::to_string(img.height) + ", the network takes " +
           std::to_string(net.input_size) + "x" + std::to_string(net.input_size);
  if (img.step != img.width * static_cast<uint32_t>(net.channels()) || img.data.size() != static_cast<size_t>(img.step) * img.height)
    return "observation data size does not match its width, height and step";
  if (e.action != Experience::NO_ACTION && e.action >= net.num_actions)
    return "action " + std::to_string(e.action) + " is out of range [0, " + std::to_string(net.num_actions) + ")";
  if (!std::isfinite(e.reward)) return "reward is not finite";
  const size_t units = net.recurrent ? static_cast<size_t>(net.lstm_units) : 0;
  if (!e.recurrent_h.empty() && (e.recurrent_h.size() != units || e.recurrent_c.size() != units))
    return "recurrent state of " + std::to_string(e.recurrent_h.size()) + " units, the network has " +
           std::to_string(units);
  return {};
}

learner::ObservationRecord LearnerRos::recordOf(int agent, const Experience& msg) {
  learner::ObservationRecord o;
  o.agent = agent;
  o.episode = msg.episode;
  o.step = msg.step;
  o.pixels = msg.observation.data.data();
  o.reward = msg.reward;
  o.terminal = msg.terminal;
  o.truncated = msg.truncated;
  o.action = msg.action == Experience::NO_ACTION ? -1 : msg.action;
  o.demonstration = o.action >= 0 && msg.action_source == Action::SOURCE_SCRIPTED;  // the rule's (demonstrations)
  if (!msg.recurrent_h.empty()) o.h = msg.recurrent_h.data(), o.c = msg.recurrent_c.data();
  return o;
}

LearnerRos::LearnerRos(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh) {
  const Params p(pnh);
  learner::LearnerConfig cfg = learner::loadLearnerConfig(
      p.text("algorithm", ros::package::getPath("uav_dqn") + "/config/algorithms/improved.yaml"));
  cfg.seed = static_cast<uint64_t>(p.integer("seed", static_cast<int>(cfg.seed), 0, std::numeric_limits<int>::max()));
  cfg.torch_threads = p.integer("torch_threads", cfg.torch_threads, 1, 64);
  learner::overridePrecision(cfg, p.text("precision", ""));
  // No limit unless given: the budget is train.launch's (its max_iterations), the one owner of it.
  max_iterations_ = static_cast<int64_t>(p.number("max_iterations", 0, 0, 1e12));
  weights_every_ = p.integer("weights_every_updates", 50, 1, 1 << 30);
  checkpoint_every_ = p.integer("checkpoint_every_updates", 1000, 1, 1 << 30);
  stats_period_s_ = p.number("stats_period_s", 0.5, 0.01, 3600);
  progress_period_s_ = p.number("progress_period_s", 5.0, 0.1, 3600);
  // The replay goes into every checkpoint by default: a resumed run trains on what it had, not on
  // the first batch of new transitions.
  save_replay_ = p.flag("save_replay", true);
  const bool resume = p.flag("resume", false);
  const std::string runs_root = p.text("runs_root", std::string(std::getenv("HOME") ? std::getenv("HOME") : ".") +
                                                        "/uav_dqn_runs");
  run_dir_ = p.text("run_dir", "");
  if (run_dir_.empty() && resume) {
    run_dir_ = newestRunWithCheckpoint(runs_root);
    if (run_dir_.empty()) throw ParamError("resume: no run with a checkpoint.pt under " + runs_root);
  }
  if (run_dir_.empty()) run_dir_ = runs_root + "/" + timestamp();
  fs::create_directories(run_dir_);
  checkpoint_path_ = run_dir_ + "/checkpoint.pt";
  // A run that goes on (resumed, perhaps to a larger max_iterations) is not done until it says so.
  fs::remove(run_dir_ + "/done");

  learner_ = std::make_unique<learner::DqnLearner>(cfg);
  if (resume) {
    if (!fs::exists(checkpoint_path_)) throw ParamError("resume: " + checkpoint_path_ + " does not exist");
    learner_->loadCheckpoint(checkpoint_path_);
    ROS_INFO("learner: resumed %s at %ld updates, %ld env steps, %ld episodes", checkpoint_path_.c_str(),
             static_cast<long>(learner_->updates()), static_cast<long>(learner_->envSteps()),
             static_cast<long>(learner_->episodes()));
  }
  writeFileAtomically(run_dir_ + "/algorithm.yaml", learner::toYaml(cfg));
  // What a flight of this policy should match (train.launch passes them): evaluate.launch's actor
  // warns when it flies with another camera, and it and policy_node refuse another action grid.
  const std::string camera = p.text("training_camera", ""), appearance = p.text("training_appearance", "");
  const std::string world = p.text("training_world", ""), actions = p.text("training_actions", "");
  if (!camera.empty() || !appearance.empty() || !world.empty() || !actions.empty())
    writeFileAtomically(run_dir_ + "/training.yaml",
                        "# How this policy was trained (the learner wrote it); evaluate.launch compares the camera\n"
                        "# and the action grid.\n"
                        "camera: '" + camera + "'\nappearance: '" + appearance + "'\nworld: '" + world + "'\n" +
                        (actions.empty() ? "" : "actions: '" + actions + "'\n"));

  // Agents: a count (uav0 .. uavN-1) or a list of namespaces.
  std::vector<std::string> names;
  int count = 0;
  if (pnh.getParam("agents", count)) {
    if (count < 1) throw ParamError("parameter " + p.fullName("agents") + " must be >= 1");
    for (int i = 0; i < count; ++i) names.push_back("uav" + std::to_string(i));
  } else if (!pnh.getParam("agents", names)) {
    names = {"uav0"};
  }
  weights_pub_ = nh_.advertise<PolicyWeights>("policy_weights", 1, true);
  stats_pub_ = nh_.advertise<TrainStats>("train_stats", 10);
  save_srv_ = nh_.advertiseService("save_checkpoint", &LearnerRos::onSave, this);
  for (const std::string& name : names) {
    auto a = std::make_unique<Agent>();
    a->name = name;
    a->id = static_cast<int>(agents_.size());
    const int id = a->id;
    a->experience_sub = ros::NodeHandle().subscribe<Experience>(
        "/" + name + "/experience", 200, [this, id](const Experience::ConstPtr& m) { onExperience(id, m); },
        ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
    a->stats_sub = ros::NodeHandle().subscribe("/" + name + "/episode_stats", 50, &LearnerRos::onEpisodeStats, this);
    agents_.push_back(std::move(a));
  }
  // For the run's recorder: where this run lives, tagged with the launch's run token.
  pnh.setParam("active_run_dir", p.text("run_token", "") + "|" + run_dir_);
  publishWeights();
  const std::string blas = learner::blasCore();
  ROS_INFO("learner: %s (%s, %s arithmetic%s, BLAS %s), %zu agent(s), run directory %s, %s", cfg.name.c_str(),
           cfg.network.signature().c_str(), learner::precisionName(learner_->precision()),
           learner::cpuHasBf16MatrixUnits() ? "; the CPU has bfloat16 matrix units" : "; the CPU has no bfloat16 matrix units",
           blas.empty() ? "not OpenBLAS" : ("OpenBLAS " + blas).c_str(), agents_.size(), run_dir_.c_str(),
           max_iterations_ > 0 ? ("until " + std::to_string(max_iterations_) + " iterations").c_str() : "no limit");
  if (cfg.demonstrations.on())
    ROS_INFO("learner: demonstrations: the rule flies %.0f %% of the exploring episodes%s; margin %.2f, weight %.2f",
             100 * cfg.demonstrations.episode_share,
             cfg.demonstrations.until > 0 ? (" until iteration " + std::to_string(cfg.demonstrations.until)).c_str() : "",
             cfg.demonstrations.margin, cfg.demonstrations.weight);
  if (learner_->precision() == learner::Precision::kBFloat16 && !learner::cpuHasBf16MatrixUnits())
    ROS_WARN("learner: network.precision is bfloat16 on a CPU without bfloat16 matrix units (AMX-BF16 or "
             "AVX512-BF16): LibTorch runs it in slower generic code (on an AMD EPYC without AVX-512 about 20x "
             "slower than float32); precision auto uses float32 here");
  updates_at_report_ = updates_at_progress_ = learner_->updates();
  env_at_report_ = env_at_progress_ = learner_->envSteps();
  thread_ = std::thread(&LearnerRos::trainLoop, this);
}

LearnerRos::~LearnerRos() {
  stop_ = true;
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void LearnerRos::onExperience(int agent, const Experience::ConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  queue_.emplace_back(agent, msg);
  wake_.notify_one();
}

void LearnerRos::onEpisodeStats(const EpisodeStats::ConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  episodes_.push_back(*msg);
  if (episodes_.size() > 20) episodes_.pop_front();
  learner_->countEpisode();
}

bool LearnerRos::onSave(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  std::unique_lock<std::mutex> lock(mutex_);
  save_requested_ = true, save_done_ = false;
  wake_.notify_one();
  if (!saved_.wait_for(lock, std::chrono::seconds(120), [this] { return save_done_; })) {
    res.success = false;
    res.message = "the training thread did not save within 120 s";
    return true;
  }
  res.success = save_message_.rfind("saved", 0) == 0;
  res.message = save_message_;
  return true;
}

PolicyWeights LearnerRos::weightsMessage(const learner::DqnLearner& learner, uint32_t version) {
  PolicyWeights w;
  w.header.stamp = ros::Time::now();
  w.version = version;
  w.updates = static_cast<uint64_t>(learner.updates());
  w.env_steps = static_cast<uint64_t>(learner.envSteps());
  w.greedy_probability = static_cast<float>(learner.greedyProbability());
  w.algorithm = learner.config().name;
  w.architecture = learner.config().network.signature();
  w.format = PolicyWeights::FORMAT_TORCH_ARCHIVE;
  const std::string bytes = learner.exportPolicy();
  w.data.assign(bytes.begin(), bytes.end());
  return w;
}

void LearnerRos::publishWeights() { weights_pub_.publish(weightsMessage(*learner_, ++version_)); }

void LearnerRos::publishStats(double dt) {
  TrainStats s;
  s.header.stamp = ros::Time::now();
  s.updates = static_cast<uint64_t>(learner_->updates());
  s.env_steps = static_cast<uint64_t>(learner_->envSteps());
  s.episodes = static_cast<uint64_t>(learner_->episodes());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  s.loss = static_cast<float>(n_stats_ ? loss_sum_ / n_stats_ : nan);
  s.mean_q = static_cast<float>(n_stats_ ? q_sum_ / n_stats_ : nan);
  s.max_q = static_cast<float>(n_stats_ ? q_max_ : nan);
  s.mean_abs_td_error = static_cast<float>(n_stats_ ? td_sum_ / n_stats_ : nan);
  s.feature_std = static_cast<float>(n_stats_ ? feature_std_sum_ / n_stats_ : nan);
  s.beta = static_cast<float>(learner_->beta());
  s.greedy_probability = static_cast<float>(learner_->greedyProbability());
  s.buffer_size = static_cast<uint32_t>(learner_->replay().size());
  s.buffer_capacity = static_cast<uint32_t>(learner_->replay().capacity());
  s.updates_per_s = static_cast<float>((learner_->updates() - updates_at_report_) / dt);
  s.env_steps_per_s = static_cast<float>((learner_->envSteps() - env_at_report_) / dt);
  s.policy_version = version_;
  s.memory_rss_bytes = residentBytes();
  stats_pub_.publish(s);
  updates_at_report_ = learner_->updates();
  env_at_report_ = learner_->envSteps();
  loss_sum_ = q_sum_ = td_sum_ = feature_std_sum_ = 0;
  q_max_ = -1e30;
  n_stats_ = 0;
}

void LearnerRos::progress(double dt) {
  learner::Progress p;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    p.recent = episodes_.size();
    p.episodes = static_cast<uint64_t>(learner_->episodes());
    if (p.recent) p.last_return = episodes_.back().cumulative_reward;
    for (const auto& e : episodes_) p.mean_return += e.cumulative_reward, p.mean_distance_m += e.safe_flight_distance_m;
  }
  if (p.recent) p.mean_return /= p.recent, p.mean_distance_m /= p.recent;
  p.iterations = learner_->envSteps();
  p.max_iterations = max_iterations_;
  p.greedy_probability = learner_->greedyProbability();
  p.steps_per_s = (learner_->envSteps() - env_at_progress_) / dt;
  p.updates_per_s = (learner_->updates() - updates_at_progress_) / dt;
  p.updates_in_window = progress_n_, p.loss_sum = progress_loss_sum_;
  p.target_frames = progress_target_frames_, p.target_frames_computed = progress_target_computed_;
  p.demonstrations = learner_->config().demonstrations.on();
  p.demonstration_share_sum = progress_demonstration_share_sum_, p.margin_loss_sum = progress_margin_loss_sum_;
  env_at_progress_ = learner_->envSteps();
  updates_at_progress_ = learner_->updates();
  progress_loss_sum_ = 0, progress_n_ = 0, progress_target_frames_ = progress_target_computed_ = 0;
  progress_demonstration_share_sum_ = progress_margin_loss_sum_ = 0;
  ROS_INFO("learner: %s", learner::progressLine(p).c_str());
  if (p.steps_per_s == 0 && !stop_ && (max_iterations_ == 0 || learner_->envSteps() < max_iterations_))
    ROS_WARN("learner: no experience in the last %.0f s (are the actors running?)", dt);
  for (const auto& a : agents_)
    if (a->gaps > 0) {
      ROS_WARN("learner: %lu experience messages of %s were lost (gaps in its steps)",
               static_cast<unsigned long>(a->gaps), a->name.c_str());
      a->gaps = 0;
    }
}

bool LearnerRos::checkpoint(const char* why, bool in_background) {
  finishWrite(/*wait=*/true);
  const auto t0 = std::chrono::steady_clock::now();
  std::string bytes;
  try {
    bytes = learner_->checkpointBytes(save_replay_);
  } catch (const std::exception& e) {
    reportSave(false, e.what());
    return false;
  }
  char timing[96];
  std::snprintf(timing, sizeof timing, "%.1f MB, serialised in %.2f s", bytes.size() / 1e6,
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  const std::string message = "saved " + checkpoint_path_ + " at " + std::to_string(learner_->updates()) +
                              " updates (" + why + "; " + timing;
  if (in_background) {
    write_message_ = message;
    writer_.start(checkpoint_path_, std::move(bytes));
    return true;
  }
  try {
    const double seconds = writer_.write(checkpoint_path_, std::move(bytes));
    std::snprintf(timing, sizeof timing, ", written in %.2f s)", seconds);
  } catch (const std::exception& e) {
    reportSave(false, e.what());
    return false;
  }
  reportSave(true, message + timing);
  return true;
}

void LearnerRos::finishWrite(bool wait) {
  const std::optional<learner::CheckpointWriter::Outcome> o = writer_.finished(wait);
  if (!o) return;
  char timing[96];
  std::snprintf(timing, sizeof timing, ", written in %.2f s while the updates went on)", o->seconds);
  reportSave(o->error.empty(), o->error.empty() ? write_message_ + timing : o->error);
}

void LearnerRos::reportSave(bool ok, const std::string& message) {
  if (ok) {
    save_message_ = message;
    ROS_INFO("learner: %s", save_message_.c_str());
  } else {
    save_message_ = "checkpoint failed: " + message;
    ROS_ERROR("learner: %s", save_message_.c_str());
  }
}

void LearnerRos::markDone() {
  const std::string path = run_dir_ + "/done";
  try {
    writeFileAtomically(path, "# The learner wrote this after its final checkpoint: the training reached max_iterations.\n"
                              "iterations: " + std::to_string(learner_->envSteps()) +
                              "\nmax_iterations: " + std::to_string(max_iterations_) +
                              "\nupdates: " + std::to_string(learner_->updates()) +
                              "\nepisodes: " + std::to_string(learner_->episodes()) +
                              "\ncheckpoint: '" + checkpoint_path_ + "'\n");
  } catch (const std::exception& e) {
    ROS_ERROR("learner: cannot write %s: %s", path.c_str(), e.what());
  }
}

int64_t LearnerRos::updatesDue() const {
  // Steps past max_iterations do not count: the run ends there.
  const learner::LearnerConfig& cfg = learner_->config();
  const int64_t steps = max_iterations_ > 0 ? std::min(learner_->envSteps(), max_iterations_) : learner_->envSteps();
  if (steps < cfg.exploration.wait_before_train) return 0;
  return (steps - cfg.exploration.wait_before_train) / cfg.update.train_interval;
}

void LearnerRos::intake(int id, const Experience& msg) {
  Agent& a = *agents_[id];
  const std::string problem = checkExperience(msg, learner_->config().network);
  if (!problem.empty()) {
    ROS_ERROR_WALL_THROTTLE(1.0, "learner: skipping experience of %s (episode %u step %u): %s", a.name.c_str(),
                       msg.episode, msg.step, problem.c_str());
    return;
  }
  if (a.seen && msg.episode == a.last_episode && msg.step != a.last_step + 1) ++a.gaps;
  a.seen = true, a.last_episode = msg.episode, a.last_step = msg.step;
  const learner::ObservationRecord o = recordOf(id, msg);
  learner_->observe(o);
}

void LearnerRos::trainLoop() {
  auto last_stats = std::chrono::steady_clock::now(), last_progress = last_stats;
  std::deque<std::pair<int, Experience::ConstPtr>> batch;
  while (!stop_) {
    bool save = false;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      if (queue_.empty() && !updateDue() && !save_requested_)
        wake_.wait_for(lock, std::chrono::milliseconds(50));
      batch.swap(queue_);
      save = save_requested_;
    }
    for (const auto& [id, msg] : batch) {  // intake: into the replay, in arrival order
      if (max_iterations_ > 0 && learner_->envSteps() >= max_iterations_) break;  // the run is complete
      intake(id, *msg);
    }
    batch.clear();

    if (updateDue()) {
      const learner::UpdateStats s = learner_->update();
      loss_sum_ += s.loss, q_sum_ += s.mean_q, td_sum_ += s.mean_abs_td, q_max_ = std::max(q_max_, s.max_q);
      feature_std_sum_ += s.feature_std;
      ++n_stats_;
      progress_loss_sum_ += s.loss, ++progress_n_;
      progress_target_frames_ += s.target_frames, progress_target_computed_ += s.target_frames_computed;
      progress_demonstration_share_sum_ += s.demonstration_share, progress_margin_loss_sum_ += s.margin_loss;
      if (learner_->updates() % weights_every_ == 0) publishWeights();
      if (learner_->updates() % checkpoint_every_ == 0) checkpoint("periodic", /*in_background=*/true);
    }
    if (save) {
      checkpoint("requested");
      std::lock_guard<std::mutex> lock(mutex_);
      save_requested_ = false, save_done_ = true;
      saved_.notify_all();
    }
    finishWrite(/*wait=*/false);
    const auto now = std::chrono::steady_clock::now();
    const double since_stats = std::chrono::duration<double>(now - last_stats).count();
    if (since_stats >= stats_period_s_) publishStats(since_stats), last_stats = now;
    const double since_progress = std::chrono::duration<double>(now - last_progress).count();
    if (since_progress >= progress_period_s_) progress(since_progress), last_progress = now;
    // The end: max_iterations reached and the updates they are due (the replay ratio holds).
    if (max_iterations_ > 0 && learner_->envSteps() >= max_iterations_ && !updateDue() && !done_) {
      ROS_INFO("learner: %ld iterations and %ld updates: done", static_cast<long>(learner_->envSteps()),
               static_cast<long>(learner_->updates()));
      publishWeights();
      publishStats(std::max(since_stats, 1e-3));
      done_ = true;
      break;
    }
  }
  if (checkpoint(done_ ? "final" : "shutdown") && done_) markDone();
}

}  // namespace uav_dqn

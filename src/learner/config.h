// Configuration of the learner core: network, replay, exploration and updates. Defaults are the
// paper's improved Double DQN with PEDRA's values where the paper is silent; config/algorithms/
// improved.yaml and traditional.yaml are the two presets, and every improvement can be switched on
// its own (recurrent, feature_noise_std, prioritized, schedule) for ablations.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

namespace uav_dqn::learner {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct NetworkConfig {
  int input_size = 103;   // square input, pixels (at least 55 for the C3F2 backbone)
  // What the network sees: "rgb" (the camera image, the paper's), "depth" (the depth image as the
  // reward reads it: min(depth, depth_max_m) / depth_max_m, no return counting as depth_max_m, in
  // 8 bits) or "rgbd" (both: 4 channels). RGB is standardised per image, depth is not (its scale is
  // the distance).
  std::string input = "rgb";
  double depth_max_m = 20.0;  // the reward's thresh_m
  // A depth camera's holes (no data: 0 in its 16UC1 image) within a wall read as depth_max_m, i.e.
  // as an opening. N > 0 fills a pixel without data with the nearest surface around it (the smallest
  // depth of the valid pixels within N pixels, Chebyshev distance, of the camera's image) before it
  // is resized; a region without data wider than 2N (far space beyond the sensor's range) stays
  // depth_max_m. 0: no filling (the shipped depth policy's).
  int depth_hole_fill_px = 0;
  // Input depth only: a second channel after the depth, the share of the camera pixels behind each
  // input pixel that have data (255: all, 0: none), so that no data (a hole in a wall, or beyond
  // the sensor's range) is told apart from a far surface, which the depth channel alone reads alike.
  bool depth_valid_channel = false;
  int channels() const { return input == "depth" ? (depth_valid_channel ? 2 : 1) : input == "rgbd" ? 4 : 3; }
  int colourChannels() const { return input == "depth" ? 0 : 3; }  // the first ones, standardised
  // The Experience observation's encoding (sensor_msgs names): rgb8, mono8 (depth), 8UC2 (depth and
  // its valid share, interleaved per pixel) or 8UC4 (rgbd).
  const char* encoding() const {
    return input == "depth" ? (depth_valid_channel ? "8UC2" : "mono8") : input == "rgbd" ? "8UC4" : "rgb8";
  }
  int num_actions = 25;
  bool recurrent = true;  // improved: LSTM after the backbone; traditional: none
  int lstm_units = 512;
  int fc_units = 1024;
  // Gaussian noise on the backbone's features, its std in units of the features' own std (measured
  // on each batch and logged in TrainStats); 0 disables.
  double feature_noise_std = 0.1;
  int64_t feature_noise_until = 50000;  // env steps (iterations) during which the noise is on
  bool noise_when_acting = false;       // also add the noise when acting (during the noise phase)
  bool dueling = false;                 // dueling head: Q = V + A - mean(A) (Wang et al. 2016)
  std::string backbone = "c3f2";        // PEDRA's C3F2 (VALID 5x5 conv); "same5": the old padded one
  // Arithmetic of the layers: "auto" (bfloat16 where the CPU has AMX-BF16 or AVX512-BF16, else
  // float32), "float32" or "bfloat16". Weights, optimizer, targets, loss and priorities are float32
  // either way, and weights load in either precision.
  std::string precision = "auto";

  // Everything that fixes the shape of the weights, e.g. "in103-a25-c3f2-lstm512-fc1024".
  std::string signature() const;
};

struct ReplayConfig {
  int capacity = 10000;           // observations (one frame each)
  bool prioritized = true;        // proportional prioritised replay (Eqs. 7-8); false: uniform
  double alpha = 0.6;             // priority exponent
  double beta0 = 0.4;             // IS exponent at the first update, annealed to 1
  int64_t beta_anneal_updates = 70000;
  double priority_floor = 1e-6;   // added to |TD| so that nothing has zero probability
  int sequence_length = 1;        // L transitions per sample (1: the paper's literal reading)
  int burn_in = 0;                // B frames before the sequence that only warm up the LSTM
  bool stored_state = true;       // start from the recurrent state stored when acting (else zero)
  double eta = 0.9;               // sequence priority: eta * max + (1 - eta) * mean of |TD|
};

struct ExplorationConfig {
  enum class Schedule { kDynamic, kLinear };
  Schedule schedule = Schedule::kDynamic;  // Eq. 6, or linear growth
  double eps_min = 0.1;     // probability of the GREEDY action at the start (paper's convention)
  double eps_max = 0.95;    // ... and at saturation
  double alpha = 4.6;       // Eq. 6 rate
  double beta = 1.0;        // Eq. 6 shape
  int64_t wait_before_train = 5000;  // w: before it every action is random
  int64_t saturation = 100000;       // b
};

struct UpdateConfig {
  int batch_size = 32;
  double gamma = 0.99;
  double learning_rate = 1e-4;  // Adam
  bool huber = false;           // false: MSE (Eq. 4)
  int n_step = 1;               // n-step returns (non-recurrent networks); 1: Eq. 5 as written
  double grad_clip_norm = 10.0; // 0 disables
  int target_update_interval = 2000;  // updates between target copies (Dopamine's ~2000 updates)
  int train_interval = 2;             // iterations (env steps) per update, used by the learner node
  // The target network's conv features of each replay frame computed once per target copy and
  // reused while the frame is in the replay: the same targets (up to float rounding) for less work.
  bool target_feature_cache = true;
};

// Demonstrations in the style of DQfD (Hester et al. 2018), off in the paper's presets: a share
// of the exploring episodes is flown by the gap rule (the reference rule of the evaluation, on the
// depth image the actor sees), its transitions are marked as the rule's in the replay, and on them
// a large-margin loss joins the TD loss: weight * (max_a [Q(s, a) + margin * (a != a_E)] - Q(s, a_E)),
// which holds the rule's action a_E above every other by the margin. Unlike DQfD the rule's
// flights are not kept apart: they age out of the replay like any other, and new ones come in.
struct DemonstrationConfig {
  double episode_share = 0.0;  // of the exploring episodes, drawn per episode; 0 switches them off
  int64_t until = 0;           // iterations (env steps) during which they are drawn; 0: the whole training
  double margin = 0.8;         // DQfD's
  double weight = 1.0;         // DQfD's lambda_2
  bool on() const { return episode_share > 0; }
};

struct LearnerConfig {
  std::string name = "improved";
  NetworkConfig network;
  ReplayConfig replay;
  ExplorationConfig exploration;
  UpdateConfig update;
  DemonstrationConfig demonstrations;
  uint64_t seed = 0;
  int torch_threads = 1;

  void validate() const;  // throws ConfigError naming the field
};

// Strict YAML loading: unknown keys are errors (a typo must not fall back to a default silently).
LearnerConfig parseLearnerConfig(const std::string& yaml_text, const std::string& source);
LearnerConfig loadLearnerConfig(const std::string& path);
std::string toYaml(const LearnerConfig& config);
// A node's `precision` parameter over the algorithm file's network.precision: empty keeps the
// file's; anything but auto, float32 or bfloat16 throws ConfigError naming the value.
void overridePrecision(LearnerConfig& config, const std::string& precision);

// Probability of the greedy action after t env steps (0 before wait_before_train).
double greedyProbability(const ExplorationConfig& config, int64_t t);

// Importance-sampling exponent after `updates` updates: beta0 annealed linearly to 1.
double importanceBeta(const ReplayConfig& config, int64_t updates);

}  // namespace uav_dqn::learner

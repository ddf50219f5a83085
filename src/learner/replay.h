// Replay memory, free of LibTorch. Observations are stored once, as uint8, in a ring buffer; the
// next observation of a transition is the following observation of the same agent and episode
// (linked when it arrives), so a transition costs one frame. Samples are sequences of up to L
// transitions (L = 1: single transitions) that never cross an episode's end, with up to B burn-in
// frames before them. Sampling is proportional to priority (Eq. 7) on a sum tree, or uniform.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <unordered_map>
#include <vector>

#include "learner/config.h"
#include "learner/sum_tree.h"

namespace uav_dqn::learner {

// One observation of one agent, as the actor sent it.
struct ObservationRecord {
  int agent = 0;
  uint32_t episode = 0;
  uint32_t step = 0;
  const uint8_t* pixels = nullptr;  // frame_bytes bytes (input_size^2 * 3, HWC rgb8)
  float reward = 0.0f;              // received on arriving here
  bool terminal = false;            // crash: no bootstrapping from here
  bool truncated = false;           // time limit: the episode ends here, but bootstrap through it
  int action = -1;                  // taken here; -1 at an episode's end
  bool demonstration = false;       // the action was the demonstrating rule's (DemonstrationConfig)
  const float* h = nullptr;         // recurrent state before this step (state_size floats) or null
  const float* c = nullptr;
};

// A batch of sequences, time-major. Frame index t in [0, time): the burn-in is [0, burn_in), the
// transitions' frames are [burn_in, burn_in + length]; transition k goes from frame burn_in + k to
// burn_in + k + 1.
struct SequenceBatch {
  int n = 0, time = 0, burn_in = 0, length = 0, frame_bytes = 0, state_size = 0;
  std::vector<uint8_t> frames;     // [time][n][frame_bytes]
  std::vector<int64_t> slots;      // [time][n]: the replay slot each frame was copied from
  std::vector<uint8_t> reset;      // [time][n]: 1 where the recurrent state starts (from h0, c0)
  std::vector<float> h0, c0;       // [n][state_size]: the state at the reset frame (stored or zero)
  std::vector<int64_t> actions;    // [length][n]
  std::vector<float> rewards;      // [length][n]
  std::vector<float> terminals;    // [length][n]: 1 when transition k ends in a crash
  std::vector<float> mask;         // [length][n]: 0 past the end of a shorter sequence
  std::vector<float> demonstrations;  // [length][n]: 1 where transition k's action was a demonstration
  std::vector<float> weights;      // [n]: importance-sampling weights (Eq. 8), 1 for uniform
  std::vector<size_t> starts;      // [n]: the start slots, for updatePriorities
  std::vector<double> probabilities;  // [n]: P(i) of each sample
};

class ReplayBuffer {
 public:
  ReplayBuffer(const ReplayConfig& config, int frame_bytes, int state_size);

  size_t add(const ObservationRecord& obs);  // returns the slot it wrote (its previous frame is gone)
  // n sequences, stratified over the priorities; IS exponent beta. Throws std::logic_error when no
  // transition is complete yet.
  SequenceBatch sample(int n, double beta, std::mt19937_64& rng) const;
  // |TD|-based priorities (one per sample of the batch, before the floor and alpha).
  void updatePriorities(const std::vector<size_t>& starts, const std::vector<double>& priorities);

  size_t size() const { return size_; }                    // stored observations
  size_t transitions() const { return tree_.nonZero(); }   // sampleable start transitions
  size_t capacity() const { return capacity_; }
  double priority(size_t slot) const { return tree_.get(slot); }

  std::string serialize() const;           // everything, for checkpoints
  void deserialize(const std::string& data);  // throws std::runtime_error when it does not fit

 private:
  void evict(size_t slot);
  size_t sequenceFrom(size_t start, std::vector<size_t>& chain) const;

  ReplayConfig config_;
  size_t capacity_;
  int frame_bytes_, state_size_;
  std::vector<uint8_t> frames_;
  std::vector<float> h_, c_;
  std::vector<int32_t> agent_, prev_, next_, action_;
  std::vector<uint32_t> episode_, step_;
  std::vector<float> reward_;
  std::vector<uint8_t> terminal_, truncated_, used_, has_state_, demonstration_;
  std::unordered_map<int, int64_t> last_;  // agent -> its newest slot
  SumTree tree_;
  double max_priority_ = 1.0;  // of p^alpha, for new transitions
  size_t head_ = 0, size_ = 0;
};

}  // namespace uav_dqn::learner

#include "learner/replay.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>

namespace uav_dqn::learner {

ReplayBuffer::ReplayBuffer(const ReplayConfig& config, int frame_bytes, int state_size)
    : config_(config),
      capacity_(static_cast<size_t>(config.capacity)),
      frame_bytes_(frame_bytes),
      state_size_(state_size),
      tree_(static_cast<size_t>(config.capacity)) {
  if (frame_bytes <= 0 || state_size < 0) throw std::invalid_argument("replay: bad frame or state size");
  frames_.assign(capacity_ * frame_bytes_, 0);
  h_.assign(capacity_ * state_size_, 0.0f);
  c_.assign(capacity_ * state_size_, 0.0f);
  agent_.assign(capacity_, -1);
  prev_.assign(capacity_, -1);
  next_.assign(capacity_, -1);
  action_.assign(capacity_, -1);
  episode_.assign(capacity_, 0);
  step_.assign(capacity_, 0);
  reward_.assign(capacity_, 0.0f);
  terminal_.assign(capacity_, 0);
  truncated_.assign(capacity_, 0);
  used_.assign(capacity_, 0);
  has_state_.assign(capacity_, 0);
  demonstration_.assign(capacity_, 0);
}

void ReplayBuffer::evict(size_t s) {
  tree_.set(s, 0.0);
  if (prev_[s] >= 0) {  // the transition into s loses its next frame
    next_[prev_[s]] = -1;
    tree_.set(static_cast<size_t>(prev_[s]), 0.0);
  }
  if (next_[s] >= 0) prev_[next_[s]] = -1;
  auto it = last_.find(agent_[s]);
  if (it != last_.end() && it->second == static_cast<int64_t>(s)) last_.erase(it);
  prev_[s] = next_[s] = -1;
  used_[s] = 0;
}

size_t ReplayBuffer::add(const ObservationRecord& o) {
  if (!o.pixels) throw std::invalid_argument("replay: observation without pixels");
  const size_t s = head_;
  if (used_[s]) evict(s);
  else ++size_;
  head_ = (head_ + 1) % capacity_;

  std::memcpy(&frames_[s * frame_bytes_], o.pixels, frame_bytes_);
  has_state_[s] = state_size_ > 0 && o.h && o.c;
  if (has_state_[s]) {
    std::memcpy(&h_[s * state_size_], o.h, sizeof(float) * state_size_);
    std::memcpy(&c_[s * state_size_], o.c, sizeof(float) * state_size_);
  }
  agent_[s] = o.agent;
  episode_[s] = o.episode;
  step_[s] = o.step;
  action_[s] = o.action;
  reward_[s] = o.reward;
  terminal_[s] = o.terminal;
  truncated_[s] = o.truncated;
  demonstration_[s] = o.demonstration;
  used_[s] = 1;
  prev_[s] = next_[s] = -1;

  // Link to this agent's previous observation when it is the step before in the same episode.
  auto it = last_.find(o.agent);
  if (it != last_.end()) {
    const size_t p = static_cast<size_t>(it->second);
    if (used_[p] && episode_[p] == o.episode && step_[p] + 1 == o.step && action_[p] >= 0 && !terminal_[p] &&
        !truncated_[p]) {
      next_[p] = static_cast<int32_t>(s);
      prev_[s] = static_cast<int32_t>(p);
      tree_.set(p, config_.prioritized ? max_priority_ : 1.0);  // its first transition is complete
    }
  }
  last_[o.agent] = static_cast<int64_t>(s);
  return s;
}

size_t ReplayBuffer::sequenceFrom(size_t start, std::vector<size_t>& chain) const {
  // chain: the frames of up to L transitions from start, within one episode.
  chain.assign(1, start);
  size_t cur = start;
  for (int k = 0; k < config_.sequence_length; ++k) {
    if (action_[cur] < 0 || next_[cur] < 0) break;
    cur = static_cast<size_t>(next_[cur]);
    chain.push_back(cur);
  }
  return chain.size() - 1;
}

SequenceBatch ReplayBuffer::sample(int n, double beta, std::mt19937_64& rng) const {
  if (tree_.nonZero() == 0) throw std::logic_error("replay: no complete transition to sample");
  const int L = config_.sequence_length, B = config_.burn_in;
  SequenceBatch b;
  b.n = n, b.time = B + L + 1, b.burn_in = B, b.length = L, b.frame_bytes = frame_bytes_, b.state_size = state_size_;
  b.frames.assign(static_cast<size_t>(b.time) * n * frame_bytes_, 0);
  b.slots.assign(static_cast<size_t>(b.time) * n, 0);
  b.reset.assign(static_cast<size_t>(b.time) * n, 0);
  b.h0.assign(static_cast<size_t>(n) * state_size_, 0.0f);
  b.c0.assign(static_cast<size_t>(n) * state_size_, 0.0f);
  b.actions.assign(static_cast<size_t>(L) * n, 0);
  b.rewards.assign(static_cast<size_t>(L) * n, 0.0f);
  b.terminals.assign(static_cast<size_t>(L) * n, 0.0f);
  b.mask.assign(static_cast<size_t>(L) * n, 0.0f);
  b.demonstrations.assign(static_cast<size_t>(L) * n, 0.0f);
  b.weights.assign(n, 1.0f);
  b.starts.resize(n);
  b.probabilities.resize(n);

  const double total = tree_.total();
  const double segment = total / n;
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::vector<size_t> chain, burn;
  double max_weight = 0.0;
  auto copyFrame = [&](int t, int i, size_t slot) {
    std::memcpy(&b.frames[(static_cast<size_t>(t) * n + i) * frame_bytes_], &frames_[slot * frame_bytes_], frame_bytes_);
    b.slots[static_cast<size_t>(t) * n + i] = static_cast<int64_t>(slot);
  };
  for (int i = 0; i < n; ++i) {
    const size_t start = tree_.find((i + uni(rng)) * segment);  // stratified
    b.starts[i] = start;
    b.probabilities[i] = tree_.get(start) / total;
    const size_t len = sequenceFrom(start, chain);
    // Burn-in: up to B frames before the start, in the same episode.
    burn.clear();
    for (int64_t p = prev_[start]; p >= 0 && static_cast<int>(burn.size()) < B; p = prev_[p])
      burn.push_back(static_cast<size_t>(p));
    std::reverse(burn.begin(), burn.end());
    const int first = B - static_cast<int>(burn.size());  // the frame where the state starts
    const size_t first_slot = burn.empty() ? start : burn.front();
    for (int t = 0; t < first; ++t) copyFrame(t, i, first_slot);
    for (size_t k = 0; k < burn.size(); ++k) copyFrame(first + static_cast<int>(k), i, burn[k]);
    b.reset[static_cast<size_t>(first) * n + i] = 1;
    if (config_.stored_state && has_state_[first_slot]) {
      std::memcpy(&b.h0[static_cast<size_t>(i) * state_size_], &h_[first_slot * state_size_], sizeof(float) * state_size_);
      std::memcpy(&b.c0[static_cast<size_t>(i) * state_size_], &c_[first_slot * state_size_], sizeof(float) * state_size_);
    }
    for (int k = 0; k <= L; ++k) {  // the sequence's frames; past its end, the last frame again
      copyFrame(B + k, i, chain[std::min<size_t>(k, len)]);
    }
    for (size_t k = 0; k < len; ++k) {
      const size_t idx = k * n + i, to = chain[k + 1];
      b.actions[idx] = action_[chain[k]];
      b.rewards[idx] = reward_[to];
      b.terminals[idx] = terminal_[to];
      b.mask[idx] = 1.0f;
      b.demonstrations[idx] = demonstration_[chain[k]];
    }
    if (config_.prioritized) {
      const double w = std::pow(static_cast<double>(tree_.nonZero()) * b.probabilities[i], -beta);  // Eq. 8
      b.weights[i] = static_cast<float>(w);
      max_weight = std::max(max_weight, w);
    }
  }
  if (config_.prioritized && max_weight > 0)
    for (float& w : b.weights) w = static_cast<float>(w / max_weight);
  return b;
}

void ReplayBuffer::updatePriorities(const std::vector<size_t>& starts, const std::vector<double>& priorities) {
  if (!config_.prioritized) return;
  if (starts.size() != priorities.size()) throw std::invalid_argument("replay: starts and priorities differ in size");
  for (size_t i = 0; i < starts.size(); ++i) {
    const size_t s = starts[i];
    if (tree_.get(s) <= 0.0) continue;  // evicted since it was sampled
    const double p = std::pow(std::abs(priorities[i]) + config_.priority_floor, config_.alpha);
    if (!std::isfinite(p)) throw std::invalid_argument("replay: priority is not finite");
    tree_.set(s, p);
    max_priority_ = std::max(max_priority_, p);
  }
}

namespace {
// Appends the checkpoint's bytes to `out`, or only counts them where out is null: serialize()
// counts first and reserves once, so that the replay (200 MB for a depth preset) is copied once
// and not again at each growth of a stream.
struct ByteWriter {
  std::string* out = nullptr;
  size_t size = 0;
  void raw(const void* p, size_t n) {
    if (out) out->append(static_cast<const char*>(p), n);
    size += n;
  }
  template <typename T>
  void put(const std::vector<T>& v) {
    const uint64_t n = v.size();
    raw(&n, sizeof(n));
    raw(v.data(), n * sizeof(T));
  }
};
template <typename T>
void take(std::istringstream& in, std::vector<T>& v) {
  uint64_t n = 0;
  in.read(reinterpret_cast<char*>(&n), sizeof(n));
  if (!in || n != v.size()) throw std::runtime_error("replay data does not match this buffer's configuration");
  in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
  if (!in) throw std::runtime_error("replay data is truncated");
}
}  // namespace

std::string ReplayBuffer::serialize() const {
  const uint64_t header[4] = {capacity_, static_cast<uint64_t>(frame_bytes_), static_cast<uint64_t>(state_size_),
                              static_cast<uint64_t>(config_.prioritized)};
  const uint64_t pos[2] = {head_, size_};
  std::vector<double> priorities(capacity_);
  for (size_t i = 0; i < capacity_; ++i) priorities[i] = tree_.get(i);
  std::vector<int64_t> last;
  for (const auto& [agent, slot] : last_) last.push_back(agent), last.push_back(slot);
  const uint64_t nl = last.size();
  auto write = [&](ByteWriter& w) {
    w.raw(header, sizeof(header));
    w.raw(pos, sizeof(pos));
    w.raw(&max_priority_, sizeof(max_priority_));
    w.put(frames_), w.put(h_), w.put(c_), w.put(agent_), w.put(prev_), w.put(next_);
    w.put(action_), w.put(episode_), w.put(step_), w.put(reward_), w.put(terminal_);
    w.put(truncated_), w.put(used_), w.put(has_state_);
    w.put(priorities);
    w.raw(&nl, sizeof(nl));
    w.raw(last.data(), nl * sizeof(int64_t));
    w.put(demonstration_);  // last: data saved before it existed ends here
  };
  ByteWriter count;
  write(count);
  std::string out;
  out.reserve(count.size);
  ByteWriter append{&out};
  write(append);
  return out;
}

void ReplayBuffer::deserialize(const std::string& data) {
  ReplayBuffer copy(config_, frame_bytes_, state_size_);  // fill a copy: nothing changes on failure
  std::istringstream in(data);
  uint64_t header[4], pos[2];
  in.read(reinterpret_cast<char*>(header), sizeof(header));
  if (!in || header[0] != capacity_ || header[1] != static_cast<uint64_t>(frame_bytes_) ||
      header[2] != static_cast<uint64_t>(state_size_) || header[3] != static_cast<uint64_t>(config_.prioritized))
    throw std::runtime_error("replay data was saved with another capacity, frame size, state size or replay kind");
  in.read(reinterpret_cast<char*>(pos), sizeof(pos));
  in.read(reinterpret_cast<char*>(&copy.max_priority_), sizeof(copy.max_priority_));
  copy.head_ = pos[0], copy.size_ = pos[1];
  take(in, copy.frames_), take(in, copy.h_), take(in, copy.c_), take(in, copy.agent_), take(in, copy.prev_);
  take(in, copy.next_), take(in, copy.action_), take(in, copy.episode_), take(in, copy.step_);
  take(in, copy.reward_), take(in, copy.terminal_), take(in, copy.truncated_), take(in, copy.used_);
  take(in, copy.has_state_);
  std::vector<double> priorities(capacity_);
  take(in, priorities);
  for (size_t i = 0; i < capacity_; ++i) copy.tree_.set(i, priorities[i]);
  uint64_t nl = 0;
  in.read(reinterpret_cast<char*>(&nl), sizeof(nl));
  if (!in || nl % 2 || nl > 2 * 1'000'000) throw std::runtime_error("replay data is truncated");
  std::vector<int64_t> last(nl);
  in.read(reinterpret_cast<char*>(last.data()), static_cast<std::streamsize>(nl * sizeof(int64_t)));
  if (!in || copy.head_ >= capacity_ || copy.size_ > capacity_) throw std::runtime_error("replay data is corrupt");
  for (size_t i = 0; i < nl; i += 2) copy.last_[static_cast<int>(last[i])] = last[i + 1];
  // Replay data saved before demonstrations existed ends here: none of its steps is one.
  if (in.peek() != std::char_traits<char>::eof()) take(in, copy.demonstration_);
  *this = std::move(copy);
}

}  // namespace uav_dqn::learner

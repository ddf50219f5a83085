// A set of worlds to fly (the sim's `world` parameter): items separated by spaces, each an
// embedded name, a .yaml/.bt/.ot file, FAMILY:SEED, or FAMILY:FIRST-LAST (every seed of the range,
// both ends included). Which world an episode flies is a function of (seed, block) alone.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace uav_dqn::sim {

class WorldSet {
 public:
  // Throws WorldError naming the item that is wrong (an empty set, a range with FIRST > LAST...).
  explicit WorldSet(const std::string& text);

  uint64_t size() const;  // worlds in the set, ranges expanded
  bool single() const { return size() == 1; }
  const std::string& text() const { return text_; }
  // The world argument of the i-th world (items in order, a range seed by seed), i < size().
  std::string at(uint64_t i) const;
  // One world for (seed, block): an item drawn uniformly, then a seed of its range uniformly.
  std::string draw(uint64_t seed, uint64_t block) const;
  // The items that name one world (not a range).
  std::vector<std::string> named() const;

 private:
  struct Item {
    std::string arg;     // a single world's argument; empty for a range
    std::string family;  // a range's family
    uint64_t first = 0, last = 0;
    uint64_t size() const { return arg.empty() ? last - first + 1 : 1; }
  };
  std::string text_;
  std::vector<Item> items_;
};

// FNV-1a over the YAML of every world of the set, in order (each must be a generated FAMILY:SEED;
// throws WorldError otherwise): what a benchmark suite pins (config/benchmark/suite.yaml), so that
// a change to the generator cannot pass unseen.
uint64_t generatedDigest(const WorldSet& set);

}  // namespace uav_dqn::sim

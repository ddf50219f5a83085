#include "sim/world_set.h"

#include <cctype>
#include <sstream>

#include "sim/world.h"
#include "sim/world_detail.h"

namespace uav_dqn::sim {
namespace {

bool parseSeed(const std::string& text, uint64_t& value) {
  if (text.empty() || text.size() > 19) return false;
  for (char c : text)
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
  value = std::stoull(text);
  return true;
}

}  // namespace

WorldSet::WorldSet(const std::string& text) : text_(text) {
  std::istringstream in(text);
  for (std::string word; in >> word;) {
    Item item;
    const size_t colon = word.find(':'), dash = word.find('-', colon == std::string::npos ? 0 : colon);
    if (colon != std::string::npos && dash != std::string::npos && word.find('/') == std::string::npos) {
      item.family = word.substr(0, colon);
      if (!parseSeed(word.substr(colon + 1, dash - colon - 1), item.first) || !parseSeed(word.substr(dash + 1), item.last) ||
          item.first > item.last)
        throw WorldError("world set '" + text + "': item '" + word + "' is not FAMILY:FIRST-LAST with 0 <= FIRST <= LAST");
      generateFamily(item.family, item.first);  // throws for an unknown family, naming the families
    } else {
      item.arg = word;
    }
    items_.push_back(item);
  }
  if (items_.empty()) throw WorldError("world set '" + text + "' names no world");
}

uint64_t WorldSet::size() const {
  uint64_t n = 0;
  for (const Item& i : items_) n += i.size();
  return n;
}

std::vector<std::string> WorldSet::named() const {
  std::vector<std::string> out;
  for (const Item& i : items_)
    if (!i.arg.empty()) out.push_back(i.arg);
  return out;
}

std::string WorldSet::at(uint64_t i) const {
  for (const Item& item : items_) {
    if (i < item.size()) return item.arg.empty() ? item.family + ":" + std::to_string(item.first + i) : item.arg;
    i -= item.size();
  }
  throw WorldError("world set '" + text_ + "': world " + std::to_string(i) + " is past its end");
}

std::string WorldSet::draw(uint64_t seed, uint64_t block) const {
  const uint64_t h = detail::splitmix64(detail::splitmix64(seed ^ 0x776f726c64ull) + block);
  const Item& item = items_[h % items_.size()];
  if (!item.arg.empty()) return item.arg;
  const uint64_t span = item.last - item.first + 1;  // 0: the whole 64-bit range
  const uint64_t r = detail::splitmix64(h);
  return item.family + ":" + std::to_string(item.first + (span == 0 ? r : r % span));
}

uint64_t generatedDigest(const WorldSet& set) {
  uint64_t h = 1469598103934665603ull;
  for (uint64_t i = 0; i < set.size(); ++i) {
    const std::string arg = set.at(i);
    const size_t colon = arg.find(':');
    uint64_t seed = 0;
    if (colon == std::string::npos || !parseSeed(arg.substr(colon + 1), seed))
      throw WorldError("digest: '" + arg + "' is not a generated world FAMILY:SEED");
    for (unsigned char c : worldToYaml(generateFamily(arg.substr(0, colon), seed))) h = (h ^ c) * 1099511628211ull;
  }
  return h;
}

}  // namespace uav_dqn::sim

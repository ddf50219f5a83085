// Whole files written atomically: the bytes go to PATH.tmp, then a rename puts them in place, so a
// reader never sees half a file and a failed write leaves the old one.
#pragma once

#include <cstdio>
#include <stdexcept>
#include <string>

namespace uav_dqn {

// Throws std::runtime_error naming the path when the file cannot be written.
inline void writeFileAtomically(const std::string& path, const std::string& bytes) {
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw std::runtime_error(path + ": cannot write");
  const bool written = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  if (std::fclose(f) != 0 || !written || std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": cannot write");
  }
}

}  // namespace uav_dqn

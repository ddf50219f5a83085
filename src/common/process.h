// Facts about this process, for the statistics messages.
#pragma once

#include <cstdint>
#include <cstdio>

#include <unistd.h>

namespace uav_dqn {

// Resident memory of this process, bytes (0 if /proc cannot be read).
inline uint64_t residentBytes() {
  unsigned long pages = 0, resident = 0;
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  if (!f) return 0;
  const int n = std::fscanf(f, "%lu %lu", &pages, &resident);
  std::fclose(f);
  return n == 2 ? static_cast<uint64_t>(resident) * static_cast<uint64_t>(sysconf(_SC_PAGESIZE)) : 0;
}

}  // namespace uav_dqn

// Positional number arguments of the benchmarks: a wrong one is a usage error, not an abort.
#pragma once

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace uav_dqn::bench {

// argv[i] as a positive number (fallback when absent); prints usage and exits 2 when it is not one.
inline double positiveArg(int argc, char** argv, int i, double fallback, const char* usage) {
  if (argc <= i) return fallback;
  char* end = nullptr;
  const double v = std::strtod(argv[i], &end);
  if (end == argv[i] || *end != '\0' || !std::isfinite(v) || v <= 0) {
    std::fprintf(stderr, "usage: %s\n  '%s' is not a positive number\n", usage, argv[i]);
    std::exit(2);
  }
  return v;
}

}  // namespace uav_dqn::bench

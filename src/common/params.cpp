#include "common/params.h"

#include <cmath>
#include <sstream>

namespace uav_dqn {

template <typename T>
bool Params::read(const std::string& name, T& out, const char* type) const {
  if (!nh_.hasParam(name)) return false;
  if (!nh_.getParam(name, out)) throw ParamError("parameter " + fullName(name) + " must be " + type);
  return true;
}

double Params::number(const std::string& name, double fallback, double lo, double hi) const {
  double v = fallback;
  if (!read(name, v, "a number")) {
    int i;
    if (nh_.getParam(name, i)) v = i;  // an integer literal is a number too
  }
  if (!(std::isfinite(v) && v >= lo && v <= hi)) {
    std::ostringstream ss;
    ss << "parameter " << fullName(name) << " must be in [" << lo << ", " << hi << "], got " << v;
    throw ParamError(ss.str());
  }
  return v;
}

int Params::integer(const std::string& name, int fallback, int lo, int hi) const {
  int v = fallback;
  read(name, v, "an integer");
  if (v < lo || v > hi) {
    std::ostringstream ss;
    ss << "parameter " << fullName(name) << " must be an integer in [" << lo << ", " << hi << "], got " << v;
    throw ParamError(ss.str());
  }
  return v;
}

bool Params::flag(const std::string& name, bool fallback) const {
  bool v = fallback;
  read(name, v, "true or false");
  return v;
}

std::string Params::text(const std::string& name, const std::string& fallback) const {
  std::string v = fallback;
  read(name, v, "a string");
  return v;
}

std::vector<double> Params::numbers(const std::string& name, const std::vector<double>& fallback) const {
  std::vector<double> v = fallback;
  if (nh_.hasParam(name) && !nh_.getParam(name, v)) {
    std::vector<int> ints;
    if (!nh_.getParam(name, ints)) throw ParamError("parameter " + fullName(name) + " must be a list of numbers");
    v.assign(ints.begin(), ints.end());
  }
  for (double d : v)
    if (!std::isfinite(d)) throw ParamError("parameter " + fullName(name) + " holds a value that is not finite");
  return v;
}

std::vector<int> Params::integers(const std::string& name, const std::vector<int>& fallback) const {
  std::vector<int> v = fallback;
  read(name, v, "a list of integers");
  return v;
}

}  // namespace uav_dqn

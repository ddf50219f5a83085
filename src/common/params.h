// rosparam loading with validation: every getter names the parameter (with its namespace) and the
// accepted range in the error it throws, so that a node can refuse to start with a clear message.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include <ros/node_handle.h>

namespace uav_dqn {

class ParamError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Params {
 public:
  explicit Params(const ros::NodeHandle& nh) : nh_(nh) {}

  double number(const std::string& name, double fallback, double lo, double hi) const;
  int integer(const std::string& name, int fallback, int lo, int hi) const;
  bool flag(const std::string& name, bool fallback) const;
  std::string text(const std::string& name, const std::string& fallback) const;
  std::vector<double> numbers(const std::string& name, const std::vector<double>& fallback) const;
  std::vector<int> integers(const std::string& name, const std::vector<int>& fallback) const;

  std::string fullName(const std::string& name) const { return nh_.resolveName(name); }

 private:
  template <typename T>
  bool read(const std::string& name, T& out, const char* type) const;
  ros::NodeHandle nh_;
};

}  // namespace uav_dqn

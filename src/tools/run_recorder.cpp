// run_recorder: records a training run into its run directory with rosbag's own recorder. The run
// directory is the learner's (parameter /learner/active_run_dir, tagged with this launch's
// ~run_token so that a value left by an earlier run is never used), or ~run_dir when given.
// Each start writes the next free NAME_N.bag there (~bag_name, "train"); the bag is closed and
// indexed at shutdown.
#include <filesystem>

#include <ros/ros.h>
#include <rosbag/recorder.h>

#include "common/params.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "run_recorder");
  ros::NodeHandle nh, pnh("~");
  try {
    const uav_dqn::Params p(pnh);
    std::string dir = p.text("run_dir", "");
    const std::string token = p.text("run_token", "");
    const std::string source = p.text("run_dir_param", "/learner/active_run_dir");
    const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(p.number("wait_s", 120.0, 0.0, 3600.0));
    while (dir.empty() && ros::ok()) {
      std::string value;
      if (nh.getParam(source, value) && value.rfind(token + "|", 0) == 0) dir = value.substr(token.size() + 1);
      if (ros::WallTime::now() > deadline) throw uav_dqn::ParamError("no run directory at " + source + " in time");
      ros::WallDuration(0.05).sleep();
    }
    std::filesystem::create_directories(dir);
    const std::string name = dir + "/" + p.text("bag_name", "train") + "_";
    int n = 0;
    while (std::filesystem::exists(name + std::to_string(n) + ".bag") ||
           std::filesystem::exists(name + std::to_string(n) + ".bag.active"))
      ++n;
    rosbag::RecorderOptions opts;
    // Regexes are matched against the master's topics once a second of ROS time: with a lock-step
    // clock that stands still until the first step, literal names (~regex false) subscribe at once.
    opts.regex = p.flag("regex", true);
    opts.quiet = true;
    opts.append_date = false;
    opts.prefix = name + std::to_string(n) + ".bag";
    opts.transport_hints = ros::TransportHints().tcpNoDelay();
    std::vector<std::string> topics;
    if (!pnh.getParam("topics", topics) || topics.empty())
      throw uav_dqn::ParamError("parameter " + p.fullName("topics") + " must be a list of topic regexes");
    opts.topics = topics;
    ROS_INFO("run_recorder: recording into %s", opts.prefix.c_str());
    rosbag::Recorder recorder(opts);
    return recorder.run();
  } catch (const std::exception& e) {
    ROS_FATAL("run_recorder: %s", e.what());
    return 1;
  }
}

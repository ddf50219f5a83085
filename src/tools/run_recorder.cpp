// run_recorder: records a training run into its run directory with rosbag's own recorder. The run
// directory is the learner's (parameter /learner/active_run_dir, tagged with this launch's
// ~run_token so that a value left by an earlier run is never used), or ~run_dir when given.
// Each start writes the next free NAME_N.bag there (~bag_name, "train"); the bag is closed and
// indexed at shutdown. ~compression: none, lz4 (rosbag's own; small and fast) or bz2;
// ~split_size_mb > 0 splits it into NAME_N_0.bag, NAME_N_1.bag, ... of about that size, so that a
// crash leaves at most the last chunk to reindex (bag_eval and replay.launch read the chunks as one).
// Memory: rosbag's recorder takes messages on ten spinner threads and frees them on its writer
// thread; with glibc's default of one arena per thread the freed blocks stay spread over the
// arenas and the RSS creeps up in steps over an hour. One arena and a malloc_trim every
// ~trim_period_s (30) hand what the write queue and the closed chunks' indexes freed back.
#include <malloc.h>

#include <filesystem>

#include <ros/ros.h>
#include <rosbag/recorder.h>

#include "common/params.h"

int main(int argc, char** argv) {
  mallopt(M_ARENA_MAX, 1);  // before any thread starts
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
    auto taken = [&](int k) {
      for (const std::string suffix : {".bag", ".bag.active", "_0.bag", "_0.bag.active"})
        if (std::filesystem::exists(name + std::to_string(k) + suffix)) return true;
      return false;
    };
    while (taken(n)) ++n;
    rosbag::RecorderOptions opts;
    // Regexes are matched against the master's topics once a second of ROS time: with a lock-step
    // clock that stands still until the first step, literal names (~regex false) subscribe at once.
    opts.regex = p.flag("regex", true);
    opts.quiet = true;
    opts.append_date = false;
    opts.prefix = name + std::to_string(n) + ".bag";
    opts.transport_hints = ros::TransportHints().tcpNoDelay();
    const std::string compression = p.text("compression", "lz4");
    if (compression == "lz4") opts.compression = rosbag::compression::LZ4;
    else if (compression == "bz2") opts.compression = rosbag::compression::BZ2;
    else if (compression != "none")
      throw uav_dqn::ParamError("parameter " + p.fullName("compression") + " must be none, lz4 or bz2, got '" +
                                compression + "'");
    const int split_mb = p.integer("split_size_mb", 0, 0, 1 << 20);
    if (split_mb > 0) {
      opts.split = true;
      opts.max_size = static_cast<uint64_t>(split_mb) * 1024 * 1024;
    }
    std::vector<std::string> topics;
    if (!pnh.getParam("topics", topics) || topics.empty())
      throw uav_dqn::ParamError("parameter " + p.fullName("topics") + " must be a list of topic regexes");
    opts.topics = topics;
    const std::string split = split_mb > 0 ? ", split every " + std::to_string(split_mb) + " MB" : "";
    ROS_INFO("run_recorder: recording into %s (%s%s)", opts.prefix.c_str(), compression.c_str(), split.c_str());
    const double trim_period = p.number("trim_period_s", 30.0, 0.0, 3600.0);  // 0: never
    ros::WallTimer trim;
    if (trim_period > 0)
      trim = nh.createWallTimer(ros::WallDuration(trim_period), [](const ros::WallTimerEvent&) { malloc_trim(0); });
    rosbag::Recorder recorder(opts);
    return recorder.run();
  } catch (const std::exception& e) {
    ROS_FATAL("run_recorder: %s", e.what());
    return 1;
  }
}

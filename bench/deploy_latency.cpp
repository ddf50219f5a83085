// policy_node's latency, from a camera image's stamp to the action it causes and to the first
// velocity setpoint that carries it, per encoding and image size (deploy_latency.launch runs it
// beside deploy.launch). Images go one at a time at ~rate_hz: each waits for its action on
// /policy_node/action (one per image taken), so every action is paired with its image. The
// setpoint latency is the arrival of the first velocity setpoint stamped once the action was
// decided, as a flight controller sees it. Prints one line per configuration and then
//   deploy_latency: ENCODING_WxH_p50_ms=... ENCODING_WxH_p99_ms=... setpoint_..._p50_ms=... ...
#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include <geometry_msgs/TwistStamped.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <std_msgs/Int32.h>
#include <std_srvs/SetBool.h>

namespace {

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5))];
}

sensor_msgs::Image image(const std::string& encoding, int w, int h, int seq) {
  sensor_msgs::Image img;
  img.encoding = encoding;
  img.width = w, img.height = h;
  const int channels = encoding == "mono8" ? 1 : (encoding == "rgba8" || encoding == "bgra8" ? 4 : 3);
  img.step = w * channels;
  img.data.resize(static_cast<size_t>(img.step) * h);
  for (size_t i = 0; i < img.data.size(); ++i) img.data[i] = static_cast<uint8_t>((i * 31 + seq * 7) % 251);
  img.header.seq = seq;
  img.header.frame_id = "camera_optical_frame";
  return img;
}

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "deploy_latency");
  ros::NodeHandle nh, pnh("~");
  const int frames = pnh.param("frames", 200);
  const double rate = pnh.param("rate_hz", 15.0);
  std::vector<std::string> encodings{"bgr8", "rgb8", "mono8"};
  pnh.getParam("encodings", encodings);
  std::vector<int> sizes{320, 180, 640, 480, 1280, 720};
  pnh.getParam("sizes", sizes);
  ros::AsyncSpinner spinner(1);
  spinner.start();
  std::atomic<int> actions{0};
  // Every setpoint's stamp (when policy_node streamed it) and when it arrived here.
  std::mutex m;
  std::vector<std::pair<double, double>> setpoints;
  ros::Subscriber a = nh.subscribe<std_msgs::Int32>("/policy_node/action", 100, [&](const auto&) { ++actions; });
  ros::Subscriber c = nh.subscribe<geometry_msgs::TwistStamped>("/bench/cmd_vel", 100, [&](const auto& t) {
    const std::lock_guard<std::mutex> lock(m);
    setpoints.emplace_back(t->header.stamp.toSec(), ros::WallTime::now().toSec());
  });
  // The first setpoint streamed once the action was decided (stamped after `decided_s`, less 1 ms
  // for the action's own transport), as wall seconds of its arrival; NaN before `until_s`.
  auto firstSetpointAfter = [&](double decided_s, double until_s) {
    for (;;) {
      {
        const std::lock_guard<std::mutex> lock(m);
        double best = NAN;
        for (const auto& [stamp, arrived] : setpoints)
          if (stamp >= decided_s - 1e-3 && (std::isnan(best) || arrived < best)) best = arrived;
        if (!std::isnan(best)) return best;
      }
      if (ros::WallTime::now().toSec() > until_s) return static_cast<double>(NAN);
      ros::WallDuration(0.0002).sleep();
    }
  };
  ros::Publisher pub = nh.advertise<sensor_msgs::Image>("/bench/image", 2);
  ros::ServiceClient enable = nh.serviceClient<std_srvs::SetBool>("/policy_node/set_enabled");
  if (!enable.waitForExistence(ros::Duration(60.0))) {
    ROS_FATAL("deploy_latency: no policy_node");
    return 1;
  }
  const ros::WallTime until = ros::WallTime::now() + ros::WallDuration(30.0);
  while (pub.getNumSubscribers() == 0 && ros::WallTime::now() < until) ros::WallDuration(0.01).sleep();
  std_srvs::SetBool on;
  on.request.data = true;
  enable.call(on);
  std::ostringstream summary;
  int seq = 0;
  for (const std::string& enc : encodings)
    for (size_t k = 0; k + 1 < sizes.size(); k += 2) {
      const int w = sizes[k], h = sizes[k + 1];
      std::vector<double> decide_ms, setpoint_ms;
      for (int f = 0; f < frames + 10; ++f) {  // the first 10 warm up
        sensor_msgs::Image img = image(enc, w, h, seq++);
        const int before = actions.load();
        img.header.stamp = ros::Time::now();
        const ros::WallTime sent = ros::WallTime::now();
        pub.publish(img);
        const ros::WallTime deadline = sent + ros::WallDuration(2.0);
        while (actions.load() == before && ros::WallTime::now() < deadline) ros::WallDuration(0.0002).sleep();
        if (actions.load() == before) continue;  // dropped (a full queue): not a latency
        const ros::WallTime decided_at = ros::WallTime::now();
        const double decided = (decided_at - sent).toSec() * 1e3;
        const double set = (firstSetpointAfter(decided_at.toSec(), deadline.toSec()) - sent.toSec()) * 1e3;
        if (f >= 10) decide_ms.push_back(decided), setpoint_ms.push_back(set);
        ros::WallDuration(std::max(0.0, 1.0 / rate - (ros::WallTime::now() - sent).toSec())).sleep();
      }
      const std::string key = enc + "_" + std::to_string(w) + "x" + std::to_string(h);
      std::printf("deploy_latency: %-16s %zu frames: image to action p50 %.1f ms p99 %.1f ms; to its setpoint p50 %.1f ms p99 %.1f ms\n",
                  key.c_str(), decide_ms.size(), percentile(decide_ms, 0.5), percentile(decide_ms, 0.99),
                  percentile(setpoint_ms, 0.5), percentile(setpoint_ms, 0.99));
      char buf[300];
      std::snprintf(buf, sizeof buf, "%s_p50_ms=%.1f %s_p99_ms=%.1f setpoint_%s_p50_ms=%.1f setpoint_%s_p99_ms=%.1f ",
                    key.c_str(), percentile(decide_ms, 0.5), key.c_str(), percentile(decide_ms, 0.99), key.c_str(),
                    percentile(setpoint_ms, 0.5), key.c_str(), percentile(setpoint_ms, 0.99));
      summary << buf;
    }
  std::printf("deploy_latency: %s\n", summary.str().c_str());
  std::fflush(stdout);
  ros::shutdown();
  return 0;
}

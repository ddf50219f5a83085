// A scripted actor: flies a fixed, cycled action sequence through the simulator over ROS topics and
// prints what the drone sees and earns. Resets on a crash or collision. Used by the quick start,
// the tests and the lock-step loop benchmark (~bench: prints "loop_bench: steps_per_s=...").
#include <cstdio>
#include <memory>
#include <numeric>

#include <message_filters/pass_through.h>
#include <message_filters/subscriber.h>
#include <message_filters/time_synchronizer.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>

#include "common/params.h"
#include "uav_dqn/Action.h"
#include "uav_dqn/ResetEpisode.h"
#include "uav_dqn/StepInfo.h"
#include "uav_dqn/StepReward.h"

namespace uav_dqn {

class ScriptedActor {
 public:
  ScriptedActor(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh) {
    const Params p(pnh);
    sequence_ = p.integers("actions", {12});
    if (sequence_.empty()) throw ParamError("parameter " + p.fullName("actions") + " must not be empty");
    for (int a : sequence_)
      if (a < 0 || a > 65534) throw ParamError("parameter " + p.fullName("actions") + " holds an invalid index");
    max_steps_ = p.integer("steps", 100, 1, std::numeric_limits<int>::max());
    print_ = p.flag("print", true);
    bench_ = p.flag("bench", false);
    start_index_ = p.integer("start_index", ResetEpisode::Request::RANDOM_START, -1, 1 << 20);

    action_pub_ = nh_.advertise<Action>("action", 10);
    const ros::TransportHints hints = ros::TransportHints().tcpNoDelay();
    reward_sub_.subscribe(nh_, "reward", 5, hints);
    // Only STEPPED infos join an observation; a refused action's answer is printed.
    info_sub_ = nh_.subscribe<StepInfo>("step_info", 5, [this](const StepInfo::ConstPtr& info) {
      if (info->status == StepInfo::STEPPED) stepped_.add(info);
      else ROS_ERROR("scripted_actor: the sim refused action %d: %s", info->action, info->message.c_str());
    }, ros::VoidConstPtr(), hints);
    rgb_sub_.subscribe(nh_, "camera/rgb/image_raw", 5, hints);
    sync_ = std::make_unique<Sync>(reward_sub_, stepped_, rgb_sub_, 10);
    sync_->registerCallback(&ScriptedActor::onStep, this);
  }

  bool start() {
    const std::string service = nh_.resolveName("reset");
    if (!ros::service::waitForService(service, ros::Duration(30.0))) {
      ROS_FATAL("scripted_actor: no reset service at %s after 30 s", service.c_str());
      return false;
    }
    // A persistent client connects when it is made: only once the service exists.
    reset_ = nh_.serviceClient<ResetEpisode>("reset", true);
    // Give the simulator time to see our subscriptions before the first observation.
    const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(10.0);
    while (ros::ok() && ros::WallTime::now() < deadline &&
           (reward_sub_.getSubscriber().getNumPublishers() == 0 || rgb_sub_.getSubscriber().getNumPublishers() == 0 ||
            info_sub_.getNumPublishers() == 0))
      ros::WallDuration(0.01).sleep();
    // Lock-step has no clock of its own: if no observation follows a reset or an action (a node
    // whose connection was not up yet missed it), start a new episode.
    watchdog_ = nh_.createWallTimer(ros::WallDuration(0.25), [this](const ros::WallTimerEvent&) {
      if ((ros::WallTime::now() - last_progress_).toSec() < 1.0) return;
      ROS_WARN("scripted_actor: no observation for 1 s; resetting");
      reset();
    });
    return reset();
  }

 private:
  using Sync = message_filters::TimeSynchronizer<StepReward, StepInfo, sensor_msgs::Image>;

  bool reset() {
    last_progress_ = ros::WallTime::now();
    ResetEpisode srv;
    srv.request.start_index = start_index_;
    if (!reset_.call(srv) || !srv.response.success) {
      ROS_ERROR("scripted_actor: reset failed: %s",
                srv.response.message.empty() ? "the service call failed" : srv.response.message.c_str());
      ros::shutdown();
      return false;
    }
    if (print_)
      std::printf("--- episode %u starts at (%.2f, %.2f, %.2f)\n", srv.response.episode, srv.response.pose.position.x,
                  srv.response.pose.position.y, srv.response.pose.position.z);
    return true;
  }

  void onStep(const StepReward::ConstPtr& r, const StepInfo::ConstPtr& info, const sensor_msgs::Image::ConstPtr& rgb) {
    last_progress_ = ros::WallTime::now();
    if (steps_ == 0 && r->step == 0) t0_ = last_progress_;
    episode_return_ += r->step == 0 ? 0.0 : r->reward;
    if (print_) {
      // What the drone sees: mean colour of the image's central third; what it earns: the reward.
      double mean[3] = {0, 0, 0};
      size_t n = 0;
      for (uint32_t y = rgb->height / 3; y < 2 * rgb->height / 3; ++y)
        for (uint32_t x = rgb->width / 3; x < 2 * rgb->width / 3; ++x, ++n)
          for (int k = 0; k < 3; ++k) mean[k] += rgb->data[y * rgb->step + 3 * x + k];
      for (double& m : mean) m /= std::max<size_t>(n, 1);
      std::printf("ep %3u step %3u  action %3d  pos (%6.2f, %6.2f, %5.2f)  flown %5.1f m  sees %ux%u centre rgb "
                  "(%3.0f,%3.0f,%3.0f)  depth score %.3f  reward %+.3f%s%s\n",
                  r->episode, r->step, info->action, info->pose.position.x, info->pose.position.y,
                  info->pose.position.z, info->distance_m, rgb->width, rgb->height, mean[0], mean[1], mean[2],
                  r->depth_score, r->reward, r->crash ? "  CRASH" : "", r->collision ? "  COLLISION" : "");
      std::fflush(stdout);
    }
    if (steps_ >= max_steps_) return finish();
    if (r->crash || r->collision) {
      if (print_) std::printf("--- episode %u ends after %u steps, return %.3f\n", r->episode, r->step, episode_return_);
      episode_return_ = 0.0;
      ++episodes_;
      reset();
      return;
    }
    Action a;
    a.header = r->header;
    a.episode = r->episode;
    a.step = r->step;
    a.index = static_cast<uint16_t>(sequence_[steps_ % sequence_.size()]);
    a.source = Action::SOURCE_SCRIPTED;
    a.q_value = std::numeric_limits<float>::quiet_NaN();
    action_pub_.publish(a);
    ++steps_;
  }

  void finish() {
    const double s = (ros::WallTime::now() - t0_).toSec();
    std::printf("scripted_actor: %d steps, %d episodes ended, in %.3f s wall\n", steps_, episodes_, s);
    if (bench_) std::printf("loop_bench: steps_per_s=%.1f\n", steps_ / s);
    std::fflush(stdout);
    ros::shutdown();
  }

  ros::NodeHandle nh_;
  std::vector<int> sequence_;
  int max_steps_ = 100, steps_ = 0, episodes_ = 0, start_index_ = -1;
  bool print_ = true, bench_ = false;
  double episode_return_ = 0.0;
  ros::WallTime t0_, last_progress_;
  ros::WallTimer watchdog_;
  ros::Publisher action_pub_;
  ros::ServiceClient reset_;
  message_filters::Subscriber<StepReward> reward_sub_;
  ros::Subscriber info_sub_;
  message_filters::PassThrough<StepInfo> stepped_;  // the STEPPED infos, into the join
  message_filters::Subscriber<sensor_msgs::Image> rgb_sub_;
  std::unique_ptr<Sync> sync_;
};

}  // namespace uav_dqn

int main(int argc, char** argv) {
  ros::init(argc, argv, "scripted_actor");
  // The handles outlive the try block: the last handle's end shuts roscpp (and its logging) down.
  ros::NodeHandle nh, pnh("~");
  try {
    uav_dqn::ScriptedActor actor(nh, pnh);
    if (!actor.start()) return 1;
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("scripted_actor: %s", e.what());
    return 1;
  }
  return 0;
}

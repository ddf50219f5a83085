// replay_node: offline replay of a recorded run (see evaluation/policy_replay.h). replay.launch starts
// the bag paused (`rosbag play --pause --clock --prefix /recorded`); this node indexes the same bag
// to know its Experience topics and how many observations to expect, subscribes to them, and once
// they are connected starts the player (its pause_playback service, ~player_service). It runs the
// checkpoint's policy on each recorded observation and publishes uav_dqn/ReplayStep on
// replay/steps. When every
// recorded observation has arrived it writes the per-step CSV, prints the summary (agreement with
// the recorded actions, mean |TD error|, mean max Q) and exits; when the play stops short
// (~idle_timeout_s without a message) it writes what it got, says how much is missing, and fails.
#include <filesystem>
#include <set>
#include <memory>
#include <sstream>

#include <ros/ros.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <std_srvs/SetBool.h>

#include "common/atomic_file.h"
#include "common/params.h"
#include "evaluation/bag_read.h"
#include "evaluation/policy_replay.h"
#include "learner/config.h"
#include "uav_dqn/Experience.h"
#include "uav_dqn/ReplayStep.h"

namespace fs = std::filesystem;
using namespace uav_dqn::evaluation;

namespace {

class ReplayNode {
 public:
  ReplayNode(ros::NodeHandle nh, ros::NodeHandle pnh) {
    const uav_dqn::Params p(pnh);
    bag_path_ = p.text("bag", "");
    if (bag_path_.empty()) throw uav_dqn::ParamError("parameter " + p.fullName("bag") + " (the recorded bag) is not set");
    const std::string checkpoint = p.text("checkpoint", "");
    if (checkpoint.empty()) throw uav_dqn::ParamError("parameter " + p.fullName("checkpoint") + " is not set");
    std::string algorithm = p.text("algorithm", "");
    if (algorithm.empty()) algorithm = (fs::path(checkpoint).parent_path() / "algorithm.yaml").string();
    prefix_ = p.text("prefix", "/recorded");
    out_ = p.text("out", "");
    const fs::path first = bag_path_.substr(0, bag_path_.find(' '));
    if (out_.empty()) out_ = (first.parent_path() / (first.stem().string() + "_replay.csv")).string();
    idle_timeout_s_ = p.number("idle_timeout_s", 30.0, 1.0, 3600.0);

    if (!fs::exists(checkpoint)) throw uav_dqn::ParamError(checkpoint + ": no such checkpoint");
    if (!fs::exists(algorithm))
      throw uav_dqn::ParamError(algorithm + ": no such algorithm file (set " + p.fullName("algorithm") + ")");
    indexBag();
    player_service_ = nh.resolveName(p.text("player_service", "player/pause_playback"));
    config_ = uav_dqn::learner::loadLearnerConfig(algorithm);
    uav_dqn::learner::tuneProcess(1);
    replay_ = std::make_unique<PolicyReplay>(config_, checkpoint);

    pub_ = nh.advertise<uav_dqn::ReplayStep>("replay/steps", 1000);
    for (const std::string& t : experience_topics_)
      subs_.push_back(nh.subscribe<uav_dqn::Experience>(prefix_ + t, 100000, &ReplayNode::onExperience, this));
    ROS_INFO("replay: %zu recorded observations on %zu topics of %s, replayed into the %s policy of %s", expected_,
             experience_topics_.size(), bag_path_.c_str(), config_.name.c_str(), checkpoint.c_str());
  }

  // Starts the paused player once every recorded topic is connected to this node.
  void start(ros::NodeHandle& nh) {
    const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(30.0);
    for (const ros::Subscriber& s : subs_)
      while (s.getNumPublishers() == 0) {
        if (!ros::ok()) return;
        if (ros::WallTime::now() > deadline)
          throw uav_dqn::ParamError("nothing publishes " + s.getTopic() + " after 30 s: play the bag with `rosbag play "
                                    "--pause --clock --prefix " + prefix_ + " BAG` (replay.launch does)");
        ros::WallDuration(0.02).sleep();
      }
    if (!ros::service::waitForService(player_service_, ros::Duration(30.0)))
      throw uav_dqn::ParamError("no rosbag play service " + player_service_ + " after 30 s (set ~player_service)");
    std_srvs::SetBool unpause;
    unpause.request.data = false;
    if (!ros::service::call(player_service_, unpause))
      throw uav_dqn::ParamError("the call to " + player_service_ + " failed");
    last_message_ = ros::WallTime::now();
    timer_ = nh.createWallTimer(ros::WallDuration(0.5), [this](const ros::WallTimerEvent&) { onTimer(); });
  }

  int exitCode() const { return exit_code_; }

 private:
  // ~bag: one bag, or several separated by spaces (the chunks of a split recording), played as one.
  void indexBag() {
    std::vector<std::unique_ptr<rosbag::Bag>> bags;
    std::istringstream list(bag_path_);
    for (std::string path; list >> path;) {
      if (!fs::exists(path)) throw uav_dqn::ParamError(path + ": no such bag");
      bags.push_back(std::make_unique<rosbag::Bag>());
      try {
        uav_dqn::evaluation::openBag(*bags.back(), path);
      } catch (const std::runtime_error& e) {
        throw uav_dqn::ParamError(e.what());
      }
      experience_topics_.merge(uav_dqn::evaluation::topicsOf(*bags.back(), "uav_dqn/Experience"));
    }
    if (experience_topics_.empty())
      throw uav_dqn::ParamError(bag_path_ + ": the bag has no uav_dqn/Experience topic (*/experience); record the "
                                "observations (train.launch records them; evaluate.launch with record_observations:=true)");
    std::vector<std::string> exp(experience_topics_.begin(), experience_topics_.end());
    expected_ = 0;
    for (const auto& bag : bags) expected_ += rosbag::View(*bag, rosbag::TopicQuery(exp)).size();
  }

  void onExperience(const uav_dqn::Experience::ConstPtr& e) {
    if (done_) return;
    last_message_ = ros::WallTime::now();
    ++received_;
    const auto& net = config_.network;
    const int size = net.input_size;
    const auto& img = e->observation;
    if (img.encoding != net.encoding() || static_cast<int>(img.width) != size || static_cast<int>(img.height) != size ||
        img.step != img.width * static_cast<uint32_t>(net.channels()) || img.data.size() != img.step * img.height) {
      ROS_FATAL("replay: the recorded observation of %s episode %u step %u is a %ux%u %s image; the checkpoint's "
                "network takes %dx%d %s (was the run recorded with another algorithm?)",
                e->agent.c_str(), e->episode, e->step, img.width, img.height, img.encoding.c_str(), size, size,
                net.encoding());
      end(1);
      return;
    }
    RecordedStep s;
    s.agent = e->agent, s.episode = e->episode, s.step = e->step, s.stamp_s = e->header.stamp.toSec();
    s.pixels = img.data.data();
    s.recorded_action = e->action == uav_dqn::Experience::NO_ACTION ? -1 : e->action;
    s.recorded_source = e->action_source;
    s.reward = e->reward, s.terminal = e->terminal;
    for (ReplayedStep& r : replay_->add(s)) publish(std::move(r));
    if (received_ == expected_) end(0);
  }

  void publish(ReplayedStep r) {
    uav_dqn::ReplayStep m;
    m.header.stamp = ros::Time(r.stamp_s);
    m.agent = r.agent, m.episode = r.episode, m.step = r.step;
    m.recorded_action = r.recorded_action, m.recorded_source = r.recorded_source, m.action = r.action;
    m.q_values = r.q, m.agrees = r.agrees(), m.reward = r.next_reward, m.td_error = r.td_error;
    pub_.publish(m);
    rows_.push_back(std::move(r));
  }

  void onTimer() {
    if (done_ || (ros::WallTime::now() - last_message_).toSec() < idle_timeout_s_) return;
    ROS_ERROR("replay: no recorded observation for %.0f s; got %zu of the bag's %zu (did rosbag play stop or drop "
              "messages?)", idle_timeout_s_, received_, expected_);
    end(1);
  }

  void end(int code) {
    done_ = true;
    exit_code_ = code;
    for (ReplayedStep& r : replay_->finish()) publish(std::move(r));
    try {
      writeCsv();
    } catch (const std::exception& e) {
      ROS_FATAL("replay: %s", e.what());
      exit_code_ = 1;
    }
    const ReplaySummary s = summarizeReplay(rows_);
    ROS_INFO("replay: %zu of %zu recorded observations replayed; the policy agrees with %zu of %zu recorded actions "
             "(%.1f %%), with %zu of the %zu greedy ones (%.1f %%); mean |TD error| %.4f over %zu transitions; "
             "mean max Q %.4f; wrote %s",
             s.steps, expected_, s.agreements, s.with_action, 100.0 * s.agreement, s.greedy_agreements, s.greedy,
             100.0 * s.greedy_agreement, s.mean_abs_td, s.with_td, s.mean_max_q, out_.c_str());
    ros::WallDuration(0.5).sleep();  // let subscribers of replay/steps take the last ones
    ros::shutdown();
  }

  void writeCsv() {
    std::ostringstream f;
    f << "agent,episode,step,stamp_s,recorded_action,recorded_source,action,agrees,reward,td_error,q_values\n";
    for (const ReplayedStep& r : rows_) {
      f << r.agent << ',' << r.episode << ',' << r.step << ',' << r.stamp_s << ',' << r.recorded_action << ','
        << r.recorded_source << ',' << r.action << ',' << r.agrees() << ',' << r.next_reward << ',' << r.td_error << ',';
      for (size_t i = 0; i < r.q.size(); ++i) f << (i ? ";" : "") << r.q[i];
      f << '\n';
    }
    uav_dqn::writeFileAtomically(out_, f.str());
  }

  std::string bag_path_, prefix_, out_, player_service_;
  double idle_timeout_s_ = 30;
  uav_dqn::learner::LearnerConfig config_;
  std::unique_ptr<PolicyReplay> replay_;
  std::set<std::string> experience_topics_;
  size_t expected_ = 0, received_ = 0;
  std::vector<ReplayedStep> rows_;
  bool done_ = false;
  int exit_code_ = 0;
  ros::WallTime last_message_;
  ros::Publisher pub_;
  std::vector<ros::Subscriber> subs_;
  ros::WallTimer timer_;
};

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "replay");
  ros::NodeHandle nh, pnh("~");  // outlive the try block (see actor_node.cpp)
  try {
    ReplayNode node(nh, pnh);
    node.start(nh);
    ros::spin();
    return node.exitCode();
  } catch (const std::exception& e) {
    ROS_FATAL("replay: %s", e.what());
    return 1;
  }
}

#include "evaluation/listeners.h"

#include <algorithm>
#include <stdexcept>
#include <vector>

#include "common/connections.h"
#include "common/params.h"
#include "common/run_dir.h"

namespace uav_dqn::evaluation {

Listeners Listeners::fromParams(const ros::NodeHandle& private_nh, const ros::NodeHandle& nh) {
  const Params p(private_nh);
  Listeners l;
  l.recorder = p.text("recorder", "");
  if (!l.recorder.empty()) l.recorder = nh.resolveName(l.recorder);
  l.episode_stats_listeners = p.integer("episode_stats_listeners", 0, 0, 1000);
  return l;
}

std::string Listeners::missing(const ros::Publisher& episode_stats) const {
  uint32_t wanted = static_cast<uint32_t>(episode_stats_listeners);
  if (!recorder.empty()) {
    const std::vector<std::string> recorded = recordedTopics(recorder);
    const std::string what = missingConnection(recorder, recorded);
    if (!what.empty()) return what;
    // The recorder counts among episode_stats' subscribers when it records them.
    if (std::find(recorded.begin(), recorded.end(), episode_stats.getTopic()) != recorded.end()) ++wanted;
  }
  const uint32_t have = episode_stats.getNumSubscribers();
  return have >= wanted ? std::string()
                        : std::to_string(have) + " of the " + std::to_string(wanted) + " expected subscribers of " +
                              episode_stats.getTopic();
}

CameraNote cameraNote(const std::string& checkpoint, const std::string& camera) {
  if (camera.empty()) return {};
  try {
    const std::string trained = trainedCamera(checkpoint);
    if (trained.empty())
      return {"no training.yaml beside " + checkpoint + " names its camera: the camera it was trained with is not known",
              false};
    if (trained != camera)
      return {"this policy was trained with camera:=" + trained + " and flies with camera:=" + camera +
                  ": every image it sees differs from the ones it learned from (fly it with camera:=" + trained + ")",
              true};
    return {};
  } catch (const std::runtime_error& e) {
    return {std::string(e.what()) + ": the camera it was trained with is not known", true};
  }
}

}  // namespace uav_dqn::evaluation

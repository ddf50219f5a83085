// A checkpoint's bytes to disk: written whole or not at all, one write at a time, optionally on a
// thread of its own while the learner goes on (learner_ros's periodic checkpoint). ROS-free.
#pragma once

#include <future>
#include <optional>
#include <string>

namespace uav_dqn::learner {

// Writes bytes to path: a temporary file, fsync, then rename, so that the file is either the
// previous checkpoint or the whole new one. Throws CheckpointError (the previous checkpoint, if
// any, unchanged). The bytes are freed and their memory given back to the system before it returns.
void writeCheckpointFile(const std::string& path, std::string bytes);

// One checkpoint write at a time, in the order they were started: a write can start only once
// the one before has finished and its outcome has been taken (finished()), so that an older
// checkpoint never lands on a newer one.
class CheckpointWriter {
 public:
  struct Outcome {
    std::string error;  // empty: written
    double seconds = 0;
  };
  ~CheckpointWriter();  // waits for the write in flight

  // Starts writing on a thread of its own. Throws std::logic_error while a write is unfinished.
  void start(std::string path, std::string bytes);
  // Writes before it returns; its seconds. Throws CheckpointError, or std::logic_error while a
  // write is unfinished.
  double write(const std::string& path, std::string bytes);
  // The started write's outcome, once: when it has finished, or (wait) after waiting for it.
  // nullopt while it is still writing (and not wait) or when none was started.
  std::optional<Outcome> finished(bool wait);

 private:
  void requireIdle() const;
  std::future<Outcome> write_;
};

}  // namespace uav_dqn::learner

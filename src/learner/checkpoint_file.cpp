#include "learner/checkpoint_file.h"

#include <malloc.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "learner/policy.h"  // CheckpointError

namespace uav_dqn::learner {

namespace {
double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

void writeCheckpointFile(const std::string& path, std::string bytes) {
  struct TrimOnExit {  // after the bytes below are freed, also on a failure (tuneProcess's thresholds keep them)
    ~TrimOnExit() { malloc_trim(0); }
  } trim;
  const std::string held = std::move(bytes);
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw CheckpointError(path + ": cannot create " + tmp + ": " + std::strerror(errno));
  int error = 0;
  if (std::fwrite(held.data(), 1, held.size(), f) != held.size()) error = errno ? errno : EIO;
  if (std::fflush(f) != 0 && error == 0) error = errno;
  if (::fsync(::fileno(f)) != 0 && error == 0) error = errno;
  if (std::fclose(f) != 0 && error == 0) error = errno;
  if (error != 0) {
    std::remove(tmp.c_str());
    throw CheckpointError(path + ": cannot write the checkpoint (" + std::strerror(error) +
                          "); the previous checkpoint, if any, is unchanged");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw CheckpointError(path + ": cannot move the written checkpoint into place");
  }
}

CheckpointWriter::~CheckpointWriter() {
  if (write_.valid()) write_.wait();
}

void CheckpointWriter::requireIdle() const {
  if (write_.valid()) throw std::logic_error("CheckpointWriter: a checkpoint write is unfinished or its outcome untaken");
}

void CheckpointWriter::start(std::string path, std::string bytes) {
  requireIdle();
  write_ = std::async(std::launch::async, [path = std::move(path), bytes = std::move(bytes)]() mutable {
    const auto t0 = std::chrono::steady_clock::now();
    Outcome o;
    try {
      writeCheckpointFile(path, std::move(bytes));
    } catch (const std::exception& e) {
      o.error = e.what();
    }
    o.seconds = secondsSince(t0);
    return o;
  });
}

double CheckpointWriter::write(const std::string& path, std::string bytes) {
  requireIdle();
  const auto t0 = std::chrono::steady_clock::now();
  writeCheckpointFile(path, std::move(bytes));
  return secondsSince(t0);
}

std::optional<CheckpointWriter::Outcome> CheckpointWriter::finished(bool wait) {
  if (!write_.valid()) return std::nullopt;
  if (!wait && write_.wait_for(std::chrono::seconds(0)) != std::future_status::ready) return std::nullopt;
  return write_.get();
}

}  // namespace uav_dqn::learner

// Build-time helper of the tests: a run directory with an untrained checkpoint of an algorithm.
//   make_test_checkpoint ALGORITHM.yaml OUT_DIR  ->  OUT_DIR/checkpoint.pt, OUT_DIR/algorithm.yaml
#include <cstdio>
#include <filesystem>

#include "learner/dqn.h"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: make_test_checkpoint ALGORITHM.yaml OUT_DIR\n");
    return 2;
  }
  try {
    namespace fs = std::filesystem;
    fs::create_directories(argv[2]);
    fs::copy_file(argv[1], fs::path(argv[2]) / "algorithm.yaml", fs::copy_options::overwrite_existing);
    uav_dqn::learner::DqnLearner learner(uav_dqn::learner::loadLearnerConfig(argv[1]));
    learner.saveCheckpoint((fs::path(argv[2]) / "checkpoint.pt").string(), false);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "make_test_checkpoint: %s\n", e.what());
    return 1;
  }
  return 0;
}

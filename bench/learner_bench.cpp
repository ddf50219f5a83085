// Learner benchmark: updates per second of the traditional and improved variants at the default
// configuration (batch 32, 103x103; improved with L = 1 and L = 8), acting latency at batch 1, the
// same updates in Python (python3-torch, the same LibTorch) as the baseline, and a matmul for the
// machine's reachable GFLOP/s. All on `threads` torch threads (default 1).
// Usage: rosrun uav_dqn learner_bench [seconds_per_config] [threads]
#include <chrono>
#include <cstdio>
#include <cstring>
#include <map>
#include <random>
#include <string>

#include "args.h"
#include "learner/dqn.h"

using namespace uav_dqn::learner;

namespace {

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

// FLOPs of one forward pass of one frame (2 per multiply-add), from the layer shapes.
double forwardFlops(const NetworkConfig& c) {
  auto conv = [](double out_hw, double cout, double k, double cin) { return 2 * out_hw * out_hw * cout * k * k * cin; };
  const double s1 = (c.input_size - 7) / 4 + 1, p1 = (s1 - 3) / 2 + 1, p2 = (p1 - 2) / 2 + 1;
  double f = conv(std::floor(s1), 96, 7, 3) + conv(std::floor(p1), 64, 5, 96) + conv(std::floor(p2), 64, 3, 64);
  const double feat = std::floor(p2) * std::floor(p2) * 64;
  double head_in = feat;
  if (c.recurrent) f += 2 * 4.0 * c.lstm_units * (feat + c.lstm_units), head_in = c.lstm_units;
  return f + 2 * head_in * c.fc_units + 2 * c.fc_units * c.num_actions;
}

double matmulGflops(double seconds) {
  const torch::Tensor a = torch::randn({1024, 1024}), b = torch::randn({1024, 1024});
  torch::mm(a, b);
  int n = 0;
  const double t0 = now();
  while (now() - t0 < seconds) torch::mm(a, b), ++n;
  return 2.0 * 1024 * 1024 * 1024 * n / (now() - t0) / 1e9;
}

}  // namespace

int main(int argc, char** argv) {
  const char* usage = "learner_bench [seconds_per_config] [threads]";
  const double seconds = uav_dqn::bench::positiveArg(argc, argv, 1, 5.0, usage);
  const int threads = static_cast<int>(uav_dqn::bench::positiveArg(argc, argv, 2, 1, usage));
  const std::string dir = std::string(UAV_DQN_SOURCE_DIR);
  tuneProcess(threads);
  // Which BLAS LibTorch runs on (DESIGN.md: OpenBLAS, not the reference BLAS).
  if (FILE* maps = std::fopen("/proc/self/maps", "r")) {
    char line[512];
    std::string blas = "(none found)";
    while (std::fgets(line, sizeof(line), maps))
      if (std::strstr(line, "libblas") || std::strstr(line, "openblas")) blas = std::strchr(line, '/');
    std::fclose(maps);
    std::printf("BLAS: %s", blas.back() == '\n' ? blas.c_str() : (blas + "\n").c_str());
  }
  const double peak = matmulGflops(2.0);
  std::printf("matmul 1024x1024 on %d thread(s): %.1f GFLOP/s\n", threads, peak);

  // The baseline: Python as it runs by default; for reference also with glibc's malloc tuned by
  // environment variables (the same thresholds this process sets with mallopt).
  auto runPython = [&](const std::string& env) {
    std::map<std::string, double> ups;
    const std::string cmd = env + "/usr/bin/python3 " + dir + "/bench/learner_bench.py " + std::to_string(seconds) +
                            " " + std::to_string(threads);
    if (FILE* p = popen(cmd.c_str(), "r")) {
      char line[256], name[64];
      double v;
      while (std::fgets(line, sizeof(line), p))
        if (std::sscanf(line, "config=%63s updates_per_s=%lf", name, &v) == 2) ups[name] = v;
      pclose(p);
    }
    return ups;
  };
  std::map<std::string, double> python = runPython("");
  std::map<std::string, double> python_tuned =
      runPython("MALLOC_MMAP_THRESHOLD_=1073741824 MALLOC_TRIM_THRESHOLD_=1073741824 ");

  struct Case {
    std::string name, file;
    int seq;
  };
  double min_ratio = 1e9, min_fraction = 1e9, improved_ups = 0;
  for (const Case& k : {Case{"traditional", "traditional", 1}, Case{"improved_L1", "improved", 1},
                        Case{"improved_L8", "improved", 8}}) {
    LearnerConfig c = loadLearnerConfig(dir + "/config/algorithms/" + k.file + ".yaml");
    c.replay.sequence_length = k.seq;
    c.replay.capacity = 2000;
    c.torch_threads = threads;
    DqnLearner learner(c);
    std::mt19937_64 rng(1);
    std::vector<uint8_t> px(103 * 103 * 3);
    std::vector<float> h(c.network.lstm_units, 0.1f);
    for (int i = 0; i < 2000; ++i) {
      for (auto& v : px) v = static_cast<uint8_t>(rng());
      ObservationRecord o;
      o.episode = i / 50, o.step = i % 50, o.pixels = px.data(), o.reward = 0.3f;
      o.action = o.step == 49 ? -1 : static_cast<int>(rng() % 25);
      o.terminal = o.step == 49;
      o.h = h.data(), o.c = h.data();
      learner.observe(o);
    }
    learner.update();
    int n = 0;
    const double t0 = now();
    while (now() - t0 < seconds) learner.update(), ++n;
    const double ups = n / (now() - t0);
    // Work per update, in forward passes of one frame: the online forward over the L + 1 frames,
    // its backward (~2 forwards) over the L frames with gradient, the target forward (all L + 1
    // frames when recurrent, else the L next-state frames).
    const double passes = 32.0 * ((k.seq + 1) + 2.0 * k.seq + (c.network.recurrent ? k.seq + 1 : k.seq));
    const double gflops = ups * passes * forwardFlops(c.network) / 1e9;
    Policy policy(c.network, 0);
    RecurrentState s;
    for (int i = 0; i < 5; ++i) policy.act(px.data(), s, 1.0, false);
    const double a0 = now();
    for (int i = 0; i < 100; ++i) policy.act(px.data(), s, 1.0, false);
    const double act_ms = (now() - a0) * 10.0;
    const double py = python.count(k.name) ? python[k.name] : 0.0;
    const double ratio = py > 0 ? ups / py : 0.0;
    std::printf("%-12s C++ %6.2f updates/s  python %6.2f (ratio %.2f), python with tuned malloc %6.2f (ratio %.2f)  "
                "%5.1f GFLOP/s (%.0f %% of matmul)  act %.2f ms\n",
                k.name.c_str(), ups, py, ratio, python_tuned[k.name],
                python_tuned[k.name] > 0 ? ups / python_tuned[k.name] : 0.0, gflops, 100 * gflops / peak, act_ms);
    min_ratio = std::min(min_ratio, ratio);
    min_fraction = std::min(min_fraction, gflops / peak);
    if (k.name == "improved_L1") improved_ups = ups;
  }
  std::printf("learner_bench: updates_per_s_improved=%.2f python_ratio=%.2f flops_fraction=%.2f\n", improved_ups,
              min_ratio, min_fraction);
  return 0;
}

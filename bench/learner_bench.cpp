// Learner benchmark: updates per second of the presets (traditional, improved with L = 1 and as
// shipped, tuned, and the depth-input improved_depth) in float32 and bfloat16 side by side, float32 without the target-feature cache
// beside them, in a scaled-down steady state of a training (learner_rate.h), acting latency at
// batch 1, baseline rows of the old padded float32 network (speedup_vs_baseline) and the ratio of
// their work per update to the presets' (work_ratio: the speedup if every layer ran as fast in
// both), the same float32 updates in Python (python3-torch, the same LibTorch), and matmuls for
// the machine's reachable GFLOP/s in each precision, and the LSTM's recurrence against the same
// steps in LibTorch's operations, and the periodic checkpoint of the depth preset with its full
// replay (its serialisation, which the updates wait for, and its write beside them). All on `threads` torch threads (default 1).
// Usage: rosrun uav_dqn learner_bench [seconds_per_config] [threads]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <unistd.h>

#include <torch/torch.h>

#include "args.h"
#include "learner_rate.h"
#include "learner/checkpoint_file.h"
#include "learner/dqn.h"
#include "learner/lstm.h"

using namespace uav_dqn::learner;

namespace {

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

// FLOPs (2 per multiply-add) of one frame through the network's parts, from the layer shapes.
struct FrameFlops {
  double conv1 = 0, backbone = 0;     // the first convolution, and the rest of the backbone
  double projection = 0, after = 0;   // the LSTM's input projection, and the recurrence with the head
  double forward() const { return conv1 + backbone + projection + after; }  // the cache keeps all but `after`
};

FrameFlops frameFlops(const NetworkConfig& c) {
  auto conv = [](double out_hw, double cout, double k, double cin) { return 2 * out_hw * out_hw * cout * k * k * cin; };
  const double s1 = std::floor((c.input_size - 7) / 4.0) + 1, p1 = std::floor((s1 - 3) / 2) + 1;
  const double c2 = c.backbone == "same5" ? p1 : p1 - 4, p2 = std::floor((c2 - 2) / 2) + 1;
  const double feat = p2 * p2 * 64, head_in = c.recurrent ? c.lstm_units : feat;
  FrameFlops f;
  f.conv1 = conv(s1, 96, 7, 3);
  f.backbone = conv(c2, 64, 5, 96) + conv(p2, 64, 3, 64);
  const double head = 2 * head_in * c.fc_units + 2 * c.fc_units * c.num_actions * (c.dueling ? 2 : 1);
  if (c.recurrent) f.projection = 2 * 4.0 * c.lstm_units * feat, f.after = 2 * 4.0 * c.lstm_units * c.lstm_units + head;
  else f.backbone += head;  // a feed-forward network's Q-values are all per frame
  return f;
}

// FLOPs of one update: the online forward over every frame of the batch, its backward (twice the
// forward, the first convolution once: no gradient for the images) over the frames with gradient,
// and the target's forward over the frames after the first, its per-frame part counted as cached
// where the cache is on (as it is for most frames in the steady state).
double updateFlops(const LearnerConfig& c) {
  const FrameFlops f = frameFlops(c.network);
  const ReplayConfig layout = replayLayout(c);
  const double L = layout.sequence_length, B = c.network.recurrent ? layout.burn_in : 0;
  const double frames = c.network.recurrent ? B + L + 1 : 2, with_grad = c.network.recurrent ? L : 1;
  const double target_frames = c.network.recurrent ? frames : 1;
  const double target = c.update.target_feature_cache ? f.after : f.forward();
  return c.update.batch_size *
         (frames * f.forward() + with_grad * (f.conv1 + 2 * (f.forward() - f.conv1)) + target_frames * target);
}

double matmulGflops(double seconds, torch::ScalarType dtype = torch::kFloat32) {
  const torch::Tensor a = torch::randn({1024, 1024}).to(dtype), b = torch::randn({1024, 1024}).to(dtype);
  torch::mm(a, b);
  int n = 0;
  const double t0 = now();
  while (now() - t0 < seconds) torch::mm(a, b), ++n;
  return 2.0 * 1024 * 1024 * 1024 * n / (now() - t0) / 1e9;
}

}  // namespace

// The LSTM's recurrence of one improved update at the preset's sizes (lstmRecurrence, its own
// products and gate loops), against the same steps in LibTorch's operations differentiated by
// autograd (linear, sigmoid, tanh: OpenBLAS and LibTorch's kernels), timed in turns: the online
// network's 13 steps (4 burn-in, 8 with gradient, 1 after) with their backward, and the target's
// 13 without. Milliseconds for both together.
struct RecurrenceTimes {
  double ours_ms, libtorch_ms;
};

RecurrenceTimes recurrenceTimes(const LearnerConfig& c, double seconds) {
  const int64_t N = c.update.batch_size, U = c.network.lstm_units, B = c.replay.burn_in, L = c.replay.sequence_length;
  const int64_t T = B + L + 1;
  torch::manual_seed(1);
  const torch::Tensor xp = torch::randn({T, N, 4 * U}).requires_grad_();
  const torch::Tensor w = (1.0 / std::sqrt(static_cast<double>(U)) * torch::randn({4 * U, U})).requires_grad_();
  const torch::Tensor b = torch::randn({4 * U}).requires_grad_();
  const torch::Tensor zeros = torch::zeros({N, U}), reset = torch::zeros({T, N}, torch::kBool);
  auto ours = [&] {
    torch::Tensor h = zeros, c = zeros;
    lstmRecurrence(xp, h, c, reset, zeros, zeros, w, b, B, B + L).sum().backward();
    torch::NoGradGuard no_grad;
    h = zeros, c = zeros;
    lstmRecurrence(xp, h, c, reset, zeros, zeros, w, b, 0, 0);
  };
  auto libtorch = [&] {
    auto steps = [&](int64_t t0, int64_t t1, torch::Tensor& h, torch::Tensor& c, std::vector<torch::Tensor>& out) {
      for (int64_t t = t0; t < t1; ++t) {
        const auto g = (xp[t] + torch::linear(h, w, b)).chunk(4, 1);
        c = torch::sigmoid(g[1]) * c + torch::sigmoid(g[0]) * torch::tanh(g[2]);
        h = torch::sigmoid(g[3]) * torch::tanh(c);
        out.push_back(h);
      }
    };
    torch::Tensor h = zeros, c = zeros;
    std::vector<torch::Tensor> out;
    {
      torch::NoGradGuard no_grad;
      steps(0, B, h, c, out);
    }
    out.clear();
    steps(B, B + L, h, c, out);
    torch::stack(out).sum().backward();
    torch::NoGradGuard no_grad;
    h = zeros, c = zeros;
    steps(0, T, h, c, out);
  };
  double spent[2] = {0, 0};
  int runs[2] = {0, 0};
  ours(), libtorch();  // warm
  for (int round = 0; round < 3; ++round)
    for (int which = 0; which < 2; ++which) {
      const double t0 = now();
      do {
        which == 0 ? ours() : libtorch();
        ++runs[which];
      } while (now() - t0 < seconds / 6);
      spent[which] += now() - t0;
    }
  return {1e3 * spent[0] / runs[0], 1e3 * spent[1] / runs[1]};
}

// The learner's periodic checkpoint (learner_ros: the networks, Adam and the replay), which the
// scaled steady state of the rates above never holds: a learner of configuration c at its full
// replay capacity (SteadyLearner unscaled), saved four times into a temporary directory with 20
// updates between saves; the mean seconds of the last three (the first pays one-time costs) of
// its serialisation, which the updates wait for, and of the file's write, which learner_ros does
// on a thread of its own while they go on.
struct CheckpointTimes {
  double serialise_s = 0, write_s = 0;
};
CheckpointTimes checkpointTimes(const LearnerConfig& c) {
  uav_dqn::bench::SteadyLearner steady(c, /*scaled=*/false);
  DqnLearner& learner = steady.learner();
  char dir[] = "/tmp/learner_bench_XXXXXX";
  if (!mkdtemp(dir)) throw std::runtime_error("learner_bench: cannot create a temporary directory");
  const std::string path = std::string(dir) + "/checkpoint.pt";
  CheckpointTimes t;
  for (int i = 0; i < 4; ++i) {
    for (int u = 0; u < 20; ++u) learner.update();
    const double t0 = now();
    std::string bytes = learner.checkpointBytes(true);
    const double t1 = now();
    uav_dqn::learner::writeCheckpointFile(path, std::move(bytes));
    if (i > 0) t.serialise_s += (t1 - t0) / 3, t.write_s += (now() - t1) / 3;
  }
  std::remove(path.c_str());
  rmdir(dir);
  return t;
}

int main(int argc, char** argv) {
  const char* usage = "learner_bench [seconds_per_config] [threads]";
  const double seconds = uav_dqn::bench::positiveArg(argc, argv, 1, 5.0, usage);
  const int threads = static_cast<int>(uav_dqn::bench::positiveArg(argc, argv, 2, 1, usage));
  const std::string dir = std::string(UAV_DQN_SOURCE_DIR);
  tuneProcess(threads);
  // Which BLAS LibTorch runs on (docs/design.md: OpenBLAS, not the reference BLAS).
  if (FILE* maps = std::fopen("/proc/self/maps", "r")) {
    char line[512];
    std::string blas = "(none found)";
    while (std::fgets(line, sizeof(line), maps))
      if (std::strstr(line, "libblas") || std::strstr(line, "openblas")) blas = std::strchr(line, '/');
    std::fclose(maps);
    if (blas.back() == '\n') blas.pop_back();
    const std::string core = blasCore();
    std::printf("BLAS: %s%s\n", blas.c_str(), core.empty() ? "" : (", OpenBLAS core " + core).c_str());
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

  // Per configuration: float32 and bfloat16 side by side (bfloat16 only where the CPU has matrix
  // units for it), and the baseline rows: the old padded (same5) backbone in float32.
  const bool bf16 = cpuHasBf16MatrixUnits();
  const double peak_bf16 = bf16 ? matmulGflops(2.0, torch::kBFloat16) : 0.0;
  if (bf16) std::printf("matmul 1024x1024 bfloat16: %.1f GFLOP/s (the CPU has bfloat16 matrix units)\n", peak_bf16);
  else std::printf("this CPU has no bfloat16 matrix units (AMX-BF16, AVX512-BF16): float32 only\n");

  struct Case {
    std::string name, file;
    int seq, burn_in;  // -1: as in the preset
    std::string backbone;
    int batch = -1;    // -1: as in the preset
  };
  struct Measured {
    double ups, act_ms, gflop, gflops;  // gflop: the work of one update (updateFlops)
  };
  auto configure = [&](const Case& k, const std::string& precision, bool cache) {
    LearnerConfig c = loadLearnerConfig(dir + "/config/algorithms/" + k.file + ".yaml");
    if (k.seq > 0) c.replay.sequence_length = k.seq;
    if (k.burn_in >= 0) c.replay.burn_in = k.burn_in;
    if (!k.backbone.empty()) c.network.backbone = k.backbone;
    if (k.batch > 0) c.update.batch_size = k.batch;
    c.network.precision = precision;
    c.update.target_feature_cache = cache;
    c.torch_threads = threads;
    return c;
  };
  // Per case its configurations are timed in turns, kRounds slices of seconds / kRounds each
  // (SteadyLearner), so that the ratios between them are measured side by side.
  constexpr int kRounds = 3;
  auto measureInTurns = [&](const std::vector<LearnerConfig>& configs) {
    std::vector<std::unique_ptr<uav_dqn::bench::SteadyLearner>> learners;
    for (const auto& c : configs) learners.push_back(std::make_unique<uav_dqn::bench::SteadyLearner>(c));
    for (int round = 0; round < kRounds; ++round)
      for (auto& l : learners) l->run(seconds / kRounds);
    std::vector<Measured> out;
    for (size_t i = 0; i < configs.size(); ++i) {
      const LearnerConfig& c = configs[i];
      Measured m;
      m.ups = learners[i]->updatesPerSecond();
      m.gflop = updateFlops(c) / 1e9;
      m.gflops = m.ups * m.gflop;
      Policy policy(c.network, 0);
      RecurrentState s;
      std::vector<uint8_t> px(c.network.input_size * c.network.input_size * 3, 100);
      for (int j = 0; j < 5; ++j) policy.act(px.data(), s, 1.0, false);
      const double a0 = now();
      for (int j = 0; j < 100; ++j) policy.act(px.data(), s, 1.0, false);
      m.act_ms = (now() - a0) * 10.0;
      out.push_back(m);
    }
    return out;
  };

  // The baselines: the old padded (same5) backbone in float32, without the cache.
  const std::map<std::string, Case> baselines = {{"traditional", Case{"traditional", "traditional", -1, -1, "same5"}},
                                                 {"improved_L1", Case{"improved_L1", "improved", 1, 0, "same5", 32}}};
  double min_ratio = 1e9, min_fraction = 1e9, improved_ups = 0, min_speedup = 1e9, min_work = 1e9, depth_ups = 0;
  for (const Case& k : {Case{"traditional", "traditional", -1, -1, ""}, Case{"improved_L1", "improved", 1, 0, "", 32},
                        Case{"improved", "improved", -1, -1, ""}, Case{"tuned", "tuned", -1, -1, ""},
                        Case{"improved_depth", "ablations/improved_depth", -1, -1, ""}}) {
    std::vector<LearnerConfig> configs = {configure(k, "float32", true), configure(k, "float32", false)};
    if (bf16) configs.push_back(configure(k, "bfloat16", true));
    const bool with_baseline = baselines.count(k.name) > 0;
    if (with_baseline) configs.push_back(configure(baselines.at(k.name), "float32", false));
    const std::vector<Measured> m = measureInTurns(configs);
    const Measured &f = m[0], &uncached = m[1];
    const Measured b = bf16 ? m[2] : Measured{0, 0, 0, 0};
    const Measured& best = bf16 && b.ups > f.ups ? m[2] : f;
    const double py = python.count(k.name) ? python[k.name] : 0.0;
    const double ratio = py > 0 ? f.ups / py : 0.0;
    const double fraction = &best == &f ? f.gflops / peak : b.gflops / peak_bf16;
    if (with_baseline)
      std::printf("baseline %-12s (padded 5x5 conv, 2304 features, float32) %6.2f updates/s  act %.2f ms  %.2f GFLOP an update\n",
                  k.name.c_str(), m.back().ups, m.back().act_ms, m.back().gflop);
    // A row names only what was measured: bfloat16 where the CPU has its units, Python for the
    // presets learner_bench.py implements (traditional, improved L = 1).
    std::printf("%-12s float32 %6.2f updates/s (act %.2f ms; without the target-feature cache %6.2f, x%.2f)",
                k.name.c_str(), f.ups, f.act_ms, uncached.ups, f.ups / uncached.ups);
    if (bf16) std::printf("  bfloat16 %6.2f (act %.2f ms, x%.2f)", b.ups, b.act_ms, b.ups / f.ups);
    if (py > 0)
      std::printf("  python float32 %6.2f (C++ x%.2f), with tuned malloc %6.2f", py, ratio, python_tuned[k.name]);
    std::printf("  %5.1f GFLOP/s (%.0f %% of %s matmul)", best.gflops, 100 * fraction,
                &best == &f ? "float32" : "bfloat16");
    if (with_baseline) {
      // The work ratio: the speedup over the baseline if every layer ran as fast in both.
      const double speedup = best.ups / m.back().ups, work = m.back().gflop / f.gflop;
      std::printf("  x%.2f the baseline (%.2f GFLOP an update: x%.2f less work)", speedup, f.gflop, work);
      min_speedup = std::min(min_speedup, speedup);
      min_work = std::min(min_work, work);
    }
    std::printf("\n");
    if (py > 0) min_ratio = std::min(min_ratio, ratio);
    min_fraction = std::min(min_fraction, fraction);
    if (k.name == "improved_L1") improved_ups = best.ups;
    if (k.name == "improved_depth") depth_ups = best.ups;
  }
  // Its share of a training's learner time at train.launch's checkpoint_every_updates (1000).
  // The updates wait for the serialisation only (checkpoint_s); the write goes on beside them.
  const CheckpointTimes ck = checkpointTimes(configure(Case{"improved_depth", "ablations/improved_depth", -1, -1, ""},
                                                       bf16 ? "bfloat16" : "float32", true));
  const double checkpoint_s = ck.serialise_s, checkpoint_share = checkpoint_s / (checkpoint_s + 1000 / depth_ups);
  std::printf("checkpoint of improved_depth with its full replay: serialised in %.2f s (the updates wait: %.1f %% of "
              "the learner's time at one checkpoint per 1000 updates), written in %.2f s beside them\n",
              checkpoint_s, 100 * checkpoint_share, ck.write_s);
  // The same with ten times the replay (ablations/improved_depth_replay: 100,000 transitions).
  const CheckpointTimes big = checkpointTimes(configure(Case{"improved_depth_replay", "ablations/improved_depth_replay",
                                                             -1, -1, ""}, bf16 ? "bfloat16" : "float32", true));
  std::printf("checkpoint of improved_depth_replay (100,000 transitions): serialised in %.2f s, written in %.2f s\n",
              big.serialise_s, big.write_s);
  const RecurrenceTimes rec = recurrenceTimes(configure(Case{"improved", "improved", -1, -1, ""}, "float32", true), seconds);
  std::printf("recurrence of an improved update (online 13 steps with backward, target 13): %.2f ms, the same steps "
              "in LibTorch's operations with autograd %.2f ms (x%.2f)\n",
              rec.ours_ms, rec.libtorch_ms, rec.libtorch_ms / rec.ours_ms);
  std::printf("learner_bench: updates_per_s_improved=%.2f python_ratio=%.2f flops_fraction=%.2f "
              "speedup_vs_baseline=%.2f work_ratio=%.2f recurrence_speedup=%.2f checkpoint_s=%.2f checkpoint_share=%.3f checkpoint_write_s=%.2f checkpoint_replay100k_s=%.2f checkpoint_replay100k_write_s=%.2f\n",
              improved_ups, min_ratio, min_fraction, min_speedup, min_work, rec.libtorch_ms / rec.ours_ms, checkpoint_s,
              checkpoint_share, ck.write_s, big.serialise_s, big.write_s);
  return 0;
}

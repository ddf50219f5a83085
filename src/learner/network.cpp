#include "learner/network.h"

#include <cpuid.h>
#include <dlfcn.h>

#include <ATen/Parallel.h>
#include <ATen/autocast_mode.h>

#include <cmath>
#include <limits>

#include "learner/lstm.h"

namespace uav_dqn::learner {
namespace {

// bfloat16 autocast on the CPU for one forward pass: matmuls and convolutions in bfloat16.
// Autocast's cache of the weights' bfloat16 copies stays off. LibTorch 1.13 caches a cast made
// under no-grad too, and a later use with gradient in the same scope gets that copy, which has no
// link to the float32 weight: a recurrent update computes its burn-in frames without gradient
// first, so every convolution trained without a gradient in bfloat16 (Update.EveryParameterGets
// AGradient caught it on an AVX512-BF16 EPYC). Without the cache each use casts its weights again:
// a few hundred thousand values per use, nothing beside the convolutions themselves.
class Bf16Autocast {
 public:
  explicit Bf16Autocast(bool on) : on_(on) {
    if (!on_) return;
    was_enabled_ = at::autocast::is_cpu_enabled();
    was_dtype_ = at::autocast::get_autocast_cpu_dtype();
    was_caching_ = at::autocast::is_autocast_cache_enabled();
    at::autocast::set_cpu_enabled(true);
    at::autocast::set_autocast_cpu_dtype(at::kBFloat16);
    at::autocast::set_autocast_cache_enabled(false);
  }
  ~Bf16Autocast() {
    if (!on_) return;
    at::autocast::set_autocast_cache_enabled(was_caching_);
    at::autocast::set_cpu_enabled(was_enabled_);
    at::autocast::set_autocast_cpu_dtype(was_dtype_);
  }
  Bf16Autocast(const Bf16Autocast&) = delete;
  Bf16Autocast& operator=(const Bf16Autocast&) = delete;

 private:
  bool on_, was_enabled_ = false, was_caching_ = true;
  at::ScalarType was_dtype_ = at::kBFloat16;
};

}  // namespace

bool cpuHasBf16MatrixUnits() {
  unsigned a, b, c, d;
  if (__get_cpuid_max(0, nullptr) < 7) return false;
  __cpuid_count(7, 0, a, b, c, d);
  const bool amx_bf16 = (d >> 22) & 1u;
  __cpuid_count(7, 1, a, b, c, d);
  const bool avx512_bf16 = (a >> 5) & 1u;
  return amx_bf16 || avx512_bf16;
}

std::string blasCore() {
  using CoreName = char* (*)();
  const auto name = reinterpret_cast<CoreName>(dlsym(RTLD_DEFAULT, "openblas_get_corename"));
  return name ? name() : "";
}

Precision resolvePrecision(const std::string& s) {
  if (s == "float32") return Precision::kFloat32;
  if (s == "bfloat16") return Precision::kBFloat16;
  if (s == "auto") return cpuHasBf16MatrixUnits() ? Precision::kBFloat16 : Precision::kFloat32;
  throw ConfigError("network.precision must be auto, float32 or bfloat16, got '" + s + "'");
}

const char* precisionName(Precision p) { return p == Precision::kBFloat16 ? "bfloat16" : "float32"; }

namespace {

// One frame of n bytes, `channels` interleaved: its first `colour` channels standardised together
// (mean and std from exact integer sums of their bytes, then (x - mean) / std), the others scaled
// to [0, 1] (x / 255), written as T.
template <typename T>
void standardise(const uint8_t* in, int64_t n, int64_t channels, int64_t colour, T* out) {
  uint64_t sum = 0, squares = 0;
  int64_t count = 0;
  if (colour == channels) {  // the common case (rgb) in one plain pass
    for (int64_t i = 0; i < n; ++i) {
      const uint32_t v = in[i];
      sum += v, squares += v * v;
    }
    count = n;
  } else {
    for (int64_t i = 0; i < n; i += channels)
      for (int64_t c = 0; c < colour; ++c) {
        const uint32_t v = in[i + c];
        sum += v, squares += v * v;
      }
    count = n / channels * colour;
  }
  double mean = 0, sd = 1;
  if (count > 0) {
    mean = static_cast<double>(sum) / count;
    const double var = std::max(0.0, (static_cast<double>(squares) - static_cast<double>(sum) * mean) / count);
    sd = std::max(std::sqrt(var), 1.0 / std::sqrt(static_cast<double>(count)));
  }
  const float scale = static_cast<float>(1.0 / sd), offset = static_cast<float>(-mean / sd);
  if (colour == channels) {
    for (int64_t i = 0; i < n; ++i) out[i] = static_cast<T>(in[i] * scale + offset);
    return;
  }
  for (int64_t i = 0; i < n; i += channels)
    for (int64_t c = 0; c < channels; ++c)
      out[i + c] = static_cast<T>(c < colour ? in[i + c] * scale + offset : in[i + c] * (1.0f / 255.0f));
}

template <typename T>
void standardiseFrames(const uint8_t* in, int64_t frames, int64_t numel, int64_t channels, int64_t colour, T* out) {
  at::parallel_for(0, frames, 1, [&](int64_t begin, int64_t end) {
    for (int64_t f = begin; f < end; ++f) standardise(in + f * numel, numel, channels, colour, out + f * numel);
  });
}

}  // namespace

torch::Tensor preprocess(const torch::Tensor& frames_u8, torch::ScalarType dtype, int colour_channels) {
  // Standardise in the frames' own HWC layout, then view them as [..., C, S, S]: that view is the
  // channels-last memory format the convolutions want, so no copy is made on the way. One pass
  // per frame over its bytes (LibTorch's std_mean and casts took ~8x longer, measured), written
  // straight in the dtype the convolutions compute in.
  if (frames_u8.scalar_type() != torch::kUInt8) throw std::invalid_argument("preprocess: frames must be uint8");
  if (dtype != torch::kFloat32 && dtype != torch::kBFloat16)
    throw std::invalid_argument("preprocess: the output is float32 or bfloat16");
  const int64_t d = frames_u8.dim();
  if (d < 3) throw std::invalid_argument("preprocess: frames must be [..., S, S, C]");
  const int64_t channels = frames_u8.size(d - 1);
  const int64_t colour = colour_channels < 0 ? channels : std::min<int64_t>(colour_channels, channels);
  const int64_t numel = channels * frames_u8.size(d - 2) * frames_u8.size(d - 3);
  const torch::Tensor in = frames_u8.contiguous();
  torch::Tensor out = torch::empty(in.sizes(), in.options().dtype(dtype));
  const int64_t frames = numel > 0 ? in.numel() / numel : 0;
  const uint8_t* src = in.data_ptr<uint8_t>();
  if (dtype == torch::kFloat32) standardiseFrames(src, frames, numel, channels, colour, out.data_ptr<float>());
  else standardiseFrames(src, frames, numel, channels, colour, out.data_ptr<c10::BFloat16>());
  std::vector<int64_t> perm;
  for (int64_t i = 0; i < d - 3; ++i) perm.push_back(i);
  perm.insert(perm.end(), {d - 1, d - 3, d - 2});
  return out.permute(perm);
}

QNetworkImpl::QNetworkImpl(const NetworkConfig& c) : config_(c), precision_(resolvePrecision(c.precision)) {
  namespace nn = torch::nn;
  // PEDRA's C3F2 pads only the 3x3 conv; `same5` (the old backbone, kept for the benchmark's
  // baseline) pads the 5x5 conv too: 2304 features at 103x103 instead of 1024.
  const int pad5 = c.backbone == "same5" ? 2 : 0;
  conv1_ = register_module("conv1", nn::Conv2d(nn::Conv2dOptions(c.channels(), 96, 7).stride(4)));
  conv2_ = register_module("conv2", nn::Conv2d(nn::Conv2dOptions(96, 64, 5).padding(pad5)));
  conv3_ = register_module("conv3", nn::Conv2d(nn::Conv2dOptions(64, 64, 3).padding(1)));
  // Channels-last convolutions run oneDNN's fast kernels: about twice the forward speed (measured).
  for (auto* conv : {&conv1_, &conv2_, &conv3_})
    (*conv)->weight.set_data((*conv)->weight.contiguous(at::MemoryFormat::ChannelsLast));
  {
    torch::NoGradGuard no_grad;
    feature_size_ = features(torch::zeros({1, c.channels(), c.input_size, c.input_size})).size(1);
  }
  int64_t head_in = feature_size_;
  if (c.recurrent) {
    lstm_ = register_module("lstm", nn::LSTM(nn::LSTMOptions(feature_size_, c.lstm_units)));
    head_in = c.lstm_units;
  }
  fc1_ = register_module("fc1", nn::Linear(head_in, c.fc_units));
  fc2_ = register_module("fc2", nn::Linear(c.fc_units, c.num_actions));
  if (c.dueling) value_ = register_module("value", nn::Linear(c.fc_units, 1));
}

void QNetworkImpl::restoreLayout() {
  torch::NoGradGuard no_grad;
  for (auto& p : parameters())
    if (p.scalar_type() != torch::kFloat32) p.set_data(p.to(torch::kFloat32));
  for (auto* conv : {&conv1_, &conv2_, &conv3_})
    (*conv)->weight.set_data((*conv)->weight.contiguous(at::MemoryFormat::ChannelsLast));
}

torch::Tensor QNetworkImpl::features(const torch::Tensor& x) {
  namespace F = torch::nn::functional;
  // PEDRA's conv -> ReLU -> max-pool, computed as conv -> max-pool -> ReLU: the same values and
  // gradients (the ReLU is monotonic, and the gradient of a pooling window whose maximum is not
  // positive is zero either way) on a quarter of the elements (measured: the ReLU's backward was
  // 5 % of a traditional update). In-place ReLUs: max-pooling's backward needs its input and
  // indices, not its output (one copy less each).
  // conv1's output made channels-last whatever the input: with one input channel (a depth
  // image) the input is NCHW and NHWC at once, the convolution returns NCHW, and max-pooling NCHW
  // on the CPU is about 20x slower than channels-last (measured: 24 against 1.1 ms for 52 frames);
  // it was 31 % of an improved_depth update. A no-op for RGB (already channels-last).
  torch::Tensor y = F::max_pool2d(conv1_(x.contiguous(at::MemoryFormat::ChannelsLast)).contiguous(at::MemoryFormat::ChannelsLast),
                                  F::MaxPool2dFuncOptions(3).stride(2)).relu_();
  y = F::max_pool2d(conv2_(y), F::MaxPool2dFuncOptions(2).stride(2)).relu_();
  y = conv3_(y).relu_();
  return y.contiguous().flatten(1);  // the layout of the features does not depend on the conv's
}

torch::Tensor QNetworkImpl::head(const torch::Tensor& f) {
  const torch::Tensor h = torch::relu(fc1_(f));
  torch::Tensor q = fc2_(h);
  if (config_.dueling) q = value_(h) + q - q.mean(-1, true);
  return q.to(torch::kFloat32);
}

torch::Tensor QNetworkImpl::forward(const torch::Tensor& x, RecurrentState& state, bool noise,
                                    const torch::Tensor& reset, const RecurrentState& initial, int64_t grad_from,
                                    int64_t grad_until) {
  const Bf16Autocast autocast(precision_ == Precision::kBFloat16);
  const int64_t T = x.size(0), N = x.size(1);
  grad_from = std::clamp<int64_t>(grad_from, 0, T);
  grad_until = grad_until < 0 ? T : std::clamp<int64_t>(grad_until, grad_from, T);
  const bool all_grad = grad_from == 0 && grad_until == T;
  auto featuresOf = [&](int64_t t0, int64_t t1, bool grad) {
    const bool with_grad = grad && torch::GradMode::is_enabled();
    torch::AutoGradMode mode(with_grad);
    torch::Tensor f = features(x.slice(0, t0, t1).flatten(0, 1));
    if (with_grad || noise) {
      const double sd = f.detach().to(torch::kFloat32).std().item<double>();
      if (with_grad) last_feature_std_ = sd;
      // Relative noise: std feature_noise_std in units of the features' own spread.
      if (noise && config_.feature_noise_std > 0) f = f + torch::randn_like(f) * (config_.feature_noise_std * sd);
    }
    return f.view({t1 - t0, N, -1});
  };
  // Features of [0, grad_from) and [grad_until, T) without gradient, of the rest with.
  std::vector<torch::Tensor> parts;
  if (grad_from > 0) parts.push_back(featuresOf(0, grad_from, false));
  if (grad_until > grad_from) parts.push_back(featuresOf(grad_from, grad_until, true));
  if (T > grad_until) parts.push_back(featuresOf(grad_until, T, false));
  const torch::Tensor f_any = parts.size() == 1 ? parts[0] : torch::cat(parts, 0);
  return afterBackbone(f_any, state, reset, initial, grad_from, grad_until, all_grad);
}

torch::Tensor QNetworkImpl::frameOutputs(const torch::Tensor& x) {
  const Bf16Autocast autocast(precision_ == Precision::kBFloat16);
  torch::NoGradGuard no_grad;
  const torch::Tensor f = features(x);
  if (!config_.recurrent) return head(f);
  const c10::impl::ExcludeDispatchKeyGuard float32(c10::DispatchKey::AutocastCPU);  // as in training
  const auto& params = lstm_->named_parameters();
  return torch::linear(f.to(torch::kFloat32), params["weight_ih_l0"], params["bias_ih_l0"]);
}

torch::Tensor QNetworkImpl::forwardFromFrameOutputs(const torch::Tensor& o, RecurrentState& state,
                                                    const torch::Tensor& reset, const RecurrentState& initial) {
  torch::NoGradGuard no_grad;
  if (!config_.recurrent) return o;
  const Bf16Autocast autocast(precision_ == Precision::kBFloat16);
  return recurrence(o, state, reset, initial, 0, o.size(0));
}

torch::Tensor QNetworkImpl::afterBackbone(const torch::Tensor& f_any, RecurrentState& state, const torch::Tensor& reset,
                                          const RecurrentState& initial, int64_t grad_from, int64_t grad_until,
                                          bool all_grad) {
  const int64_t T = f_any.size(0), N = f_any.size(1);
  if (!config_.recurrent) return head(f_any.flatten(0, 1)).view({T, N, -1});
  const torch::Tensor f = f_any.to(torch::kFloat32);

  // The LSTM runs in float32 whatever the precision (in bfloat16 it fails the memory task of
  // test_learner, and so does a bfloat16 input projection); its state stays float32 between calls
  // (it is stored in the replay as float32).
  const c10::impl::ExcludeDispatchKeyGuard float32(c10::DispatchKey::AutocastCPU);
  if (!reset.defined() && all_grad) {  // acting: one fused unroll of LibTorch's LSTM
    const auto zeros = torch::zeros({1, N, config_.lstm_units}, f.options());
    auto [y, hc] = lstm_(f, std::make_tuple(state.defined() ? state.h : zeros, state.defined() ? state.c : zeros));
    state = {std::get<0>(hc), std::get<1>(hc)};
    return head(y.flatten(0, 1)).view({T, N, -1});
  }
  // Training: the input projection of every frame in one matmul (with gradient only for the frames
  // that have it), then the recurrence step by step, with the same weights and gate order (i, f,
  // g, o) as LibTorch's LSTM, which the fused path above runs.
  const auto& params = lstm_->named_parameters();
  std::vector<torch::Tensor> projected;
  auto project = [&](int64_t t0, int64_t t1, bool grad) {
    if (t1 <= t0) return;
    torch::AutoGradMode mode(grad && torch::GradMode::is_enabled());
    projected.push_back(torch::linear(f.slice(0, t0, t1), params["weight_ih_l0"], params["bias_ih_l0"]));
  };
  project(0, grad_from, false);
  project(grad_from, grad_until, true);
  project(grad_until, T, false);
  return recurrence(projected.size() == 1 ? projected[0] : torch::cat(projected, 0), state, reset, initial, grad_from,
                    grad_until);
}

torch::Tensor QNetworkImpl::recurrence(const torch::Tensor& xp, RecurrentState& state, const torch::Tensor& reset,
                                       const RecurrentState& initial, int64_t grad_from, int64_t grad_until) {
  const c10::impl::ExcludeDispatchKeyGuard float32(c10::DispatchKey::AutocastCPU);
  const int64_t N = xp.size(1), U = config_.lstm_units;
  const auto& params = lstm_->named_parameters();
  const auto zeros = torch::zeros({N, U}, xp.options().dtype(torch::kFloat32));
  torch::Tensor h = state.defined() ? state.h[0] : zeros, c = state.defined() ? state.c[0] : zeros;
  const torch::Tensor out = lstmRecurrence(xp, h, c, reset, initial.defined() ? initial.h[0] : zeros,
                                           initial.defined() ? initial.c[0] : zeros, params["weight_hh_l0"],
                                           params["bias_hh_l0"], grad_from, grad_until);
  state = {h.unsqueeze(0), c.unsqueeze(0)};
  return head(out.flatten(0, 1)).view({xp.size(0), N, -1});
}

torch::Tensor doubleDqnTargets(const torch::Tensor& q_online_next, const torch::Tensor& q_target_next,
                               const torch::Tensor& rewards, const torch::Tensor& terminals,
                               const torch::Tensor& discount) {
  const torch::Tensor best = q_online_next.argmax(-1, true);
  const torch::Tensor q_next = q_target_next.gather(-1, best).squeeze(-1);
  return rewards + discount * (1.0 - terminals) * q_next;
}

torch::Tensor doubleDqnTargets(const torch::Tensor& q_online_next, const torch::Tensor& q_target_next,
                               const torch::Tensor& rewards, const torch::Tensor& terminals, double gamma) {
  return doubleDqnTargets(q_online_next, q_target_next, rewards, terminals,
                          torch::full_like(rewards, gamma));
}

}  // namespace uav_dqn::learner

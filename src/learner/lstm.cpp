#include "learner/lstm.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <stdexcept>

namespace uav_dqn::learner {
namespace {

// e^x in float32, written so that the compiler vectorises the loops that call it (std::exp is a
// call per element: the gates' activations took most of a step's time): Cephes' expf, a reduction
// by ln 2 in two parts and a degree-5 polynomial; relative error under 1e-7 over [-87, 88] (the
// arguments are clamped to it: exp(88) is still finite); NaN or an infinite argument gives NaN.
// Vectorises only without -ftrapping-math (CMakeLists.txt compiles this file so).
inline float expFloat(float x) {
  const float y = x > -87.0f ? (x < 88.0f ? x : 88.0f) : -87.0f;  // NaN: -87
  const float t = y * 1.44269504088896341f + 0.5f;
  int32_t n = static_cast<int32_t>(t);
  n -= t < static_cast<float>(n) ? 1 : 0;  // floor(y / ln 2 + 1/2)
  const float fn = static_cast<float>(n);
  const float r = y - fn * 0.693359375f + fn * 2.12194440e-4f;
  float p = 1.9875691500e-4f;
  p = p * r + 1.3981999507e-3f;
  p = p * r + 8.3334519073e-3f;
  p = p * r + 4.1665795894e-2f;
  p = p * r + 1.6666665459e-1f;
  p = p * r + 5.0000001201e-1f;
  const float e = p * r * r + r + 1.0f;
  uint32_t bits;
  std::memcpy(&bits, &e, sizeof bits);
  bits += static_cast<uint32_t>(n) << 23;  // times 2^n
  float out;
  std::memcpy(&out, &bits, sizeof out);
  return out + (x - x);  // NaN where x is NaN or infinite
}
inline float sigmoid(float x) { return 1.0f / (1.0f + expFloat(-x)); }
inline float tanhFloat(float x) { return 2.0f / (1.0f + expFloat(-2.0f * x)) - 1.0f; }  // absolute error < 2e-7

// One step's cell for N rows: the gates [N, 4U] (x W_ih^T + b_ih + h W_hh^T + b_hh) replaced by
// their activations (i, f, g, o), the new cell state c_next = f c + i g, tanh_c = tanh(c_next), and
// h_next = o tanh_c.
__attribute__((target_clones("avx512f", "avx2", "default"))) void cellForward(int64_t N, int64_t U,
                                                                              float* __restrict gates,
                                                                              const float* __restrict c,
                                                                              float* __restrict c_next,
                                                                              float* __restrict tanh_c,
                                                                              float* __restrict h_next) {
  for (int64_t n = 0; n < N; ++n) {
    float* __restrict g = gates + n * 4 * U;
    for (int64_t u = 0; u < 2 * U; ++u) g[u] = sigmoid(g[u]);  // i, f
    for (int64_t u = 2 * U; u < 3 * U; ++u) g[u] = tanhFloat(g[u]);
    for (int64_t u = 3 * U; u < 4 * U; ++u) g[u] = sigmoid(g[u]);
    const float* __restrict cr = c + n * U;
    float *__restrict cn = c_next + n * U, *__restrict tc = tanh_c + n * U, *__restrict hn = h_next + n * U;
    for (int64_t u = 0; u < U; ++u) {
      cn[u] = g[U + u] * cr[u] + g[u] * g[2 * U + u];
      tc[u] = tanhFloat(cn[u]);
      hn[u] = g[3 * U + u] * tc[u];
    }
  }
}

// The same step backwards: from the gradient at its output (d_out + dh_next) and at its cell
// state (dc, replaced by the gradient at the cell state before the step), the gradient at the
// gates' inputs, d_gates [N, 4U].
__attribute__((target_clones("avx512f", "avx2", "default"))) void cellBackward(
    int64_t N, int64_t U, const float* __restrict gates, const float* __restrict tanh_c,
    const float* __restrict c_prev, const float* __restrict d_out, const float* __restrict dh_next,
    float* __restrict dc, float* __restrict d_gates) {
  for (int64_t n = 0; n < N; ++n) {
    const float* __restrict g = gates + n * 4 * U;
    float* __restrict dg = d_gates + n * 4 * U;
    const int64_t o = n * U;
    for (int64_t u = 0; u < U; ++u) {
      const float i = g[u], f = g[U + u], gg = g[2 * U + u], og = g[3 * U + u], tc = tanh_c[o + u];
      const float dh = d_out[o + u] + dh_next[o + u];
      const float dcell = dc[o + u] + dh * og * (1 - tc * tc);
      dg[u] = dcell * gg * i * (1 - i);
      dg[U + u] = dcell * c_prev[o + u] * f * (1 - f);
      dg[2 * U + u] = dcell * i * (1 - gg * gg);
      dg[3 * U + u] = dh * tc * og * (1 - og);
      dc[o + u] = dcell * f;  // to the cell state before the step
    }
  }
}

// y [N, M] += a [N, K] b [K, M] (row-major, contiguous), for the recurrence's products: a few rows
// (the batch's sequences) against a whole weight matrix. OpenBLAS packs all of b for each such
// product, which takes most of its time; this reads b once per 4 rows of a, with 4 x 64 sums held
// in registers (AVX-512: 16 of them) while it walks b's rows. Compiled for AVX-512, AVX2 and the
// baseline, chosen at load time by the CPU (docs/benchmarks.md has what it gives).
__attribute__((target_clones("avx512f", "avx2", "default"))) void addSmallMatmul(int64_t N, int64_t K, int64_t M,
                                                                                 const float* a, const float* b,
                                                                                 float* y) {
  constexpr int64_t R = 4, W = 64;
  for (int64_t n0 = 0; n0 < N; n0 += R) {
    const int64_t rows = std::min(R, N - n0);
    float ar[R];  // a's rows n0.. at column k; zeros past the last row
    for (int64_t j0 = 0; j0 < M; j0 += W) {
      const int64_t width = std::min(W, M - j0);
      float acc[R][W] = {};
      if (width == W) {  // a whole block: fixed sizes, all in vector registers
        for (int64_t k = 0; k < K; ++k) {
          for (int64_t r = 0; r < R; ++r) ar[r] = r < rows ? a[(n0 + r) * K + k] : 0.0f;
          const float* bk = b + k * M + j0;
          for (int64_t r = 0; r < R; ++r)
            for (int64_t j = 0; j < W; ++j) acc[r][j] += ar[r] * bk[j];
        }
      } else {
        for (int64_t k = 0; k < K; ++k) {
          const float* bk = b + k * M + j0;
          for (int64_t r = 0; r < rows; ++r)
            for (int64_t j = 0; j < width; ++j) acc[r][j] += a[(n0 + r) * K + k] * bk[j];
        }
      }
      for (int64_t r = 0; r < rows; ++r)
        for (int64_t j = 0; j < width; ++j) y[(n0 + r) * M + j0 + j] += acc[r][j];
    }
  }
}

// w [J, K] (float32, contiguous) into a new [K, J]: tiles of 8 rows of the result by 16 columns, so
// that the rows written at once (4 x J bytes apart: the same cache set when J is a power of two)
// fit the cache's ways. For the recurrent weight (4 MB) LibTorch's t().contiguous() takes ~1.5x as long.
torch::Tensor transposed(const torch::Tensor& w) {
  const int64_t J = w.size(0), K = w.size(1);
  torch::Tensor out = torch::empty({K, J}, w.options());
  const float* src = w.data_ptr<float>();
  float* dst = out.data_ptr<float>();
  for (int64_t k0 = 0; k0 < K; k0 += 8)
    for (int64_t j0 = 0; j0 < J; j0 += 16) {
      const int64_t k1 = std::min(K, k0 + 8), j1 = std::min(J, j0 + 16);
      for (int64_t k = k0; k < k1; ++k)
        for (int64_t j = j0; j < j1; ++j) dst[k * J + j] = src[j * K + k];
    }
  return out;
}

// What the backward needs of the steps it covers: the state before each step (after its reset),
// the gates' activations (i, f, g, o) and tanh of the new cell state.
struct Saved {
  torch::Tensor h_prev, c_prev, gates, tanh_c;  // [S, N, U], [S, N, U], [S, N, 4U], [S, N, U]
};

// The rows of (h, c) [N, U] where reset[n], replaced by those of (h0, c0); copies, never in place.
void applyReset(const bool* reset, torch::Tensor& h, torch::Tensor& c, const torch::Tensor& h0,
                const torch::Tensor& c0) {
  const int64_t N = h.size(0), U = h.size(1);
  bool any = false;
  for (int64_t n = 0; n < N; ++n) any = any || reset[n];
  if (!any) return;
  h = h.clone(), c = c.clone();
  for (int64_t n = 0; n < N; ++n)
    if (reset[n]) {
      std::memcpy(h.data_ptr<float>() + n * U, h0.data_ptr<float>() + n * U, sizeof(float) * U);
      std::memcpy(c.data_ptr<float>() + n * U, c0.data_ptr<float>() + n * U, sizeof(float) * U);
    }
}

// The steps over xp [S, N, 4U] (contiguous float32) from (h, c) [N, U], restarting rows from
// (h0, c0) where reset [S, N] (contiguous bool) is set; returns the outputs [S, N, U], and (h, c)
// become the last state. w_t is W_hh transposed ([U, 4U], contiguous). With `saved`, keeps what
// the backward needs.
torch::Tensor unroll(const torch::Tensor& xp, torch::Tensor& h, torch::Tensor& c, const torch::Tensor& reset,
                     const torch::Tensor& h0, const torch::Tensor& c0, const torch::Tensor& w_t,
                     const torch::Tensor& b_hh, Saved* saved) {
  torch::NoGradGuard no_grad;
  const int64_t S = xp.size(0), N = xp.size(1), U = xp.size(2) / 4;
  const auto options = xp.options();
  torch::Tensor out = torch::empty({S, N, U}, options);
  torch::Tensor gates = torch::empty({saved ? S : 1, N, 4 * U}, options);
  torch::Tensor tanh_c = torch::empty({saved ? S : 1, N, U}, options);
  if (saved) {
    saved->h_prev = torch::empty({S, N, U}, options), saved->c_prev = torch::empty({S, N, U}, options);
    saved->gates = gates, saved->tanh_c = tanh_c;
  }
  const torch::Tensor b = b_hh.detach();
  h = h.detach().contiguous(), c = c.detach().contiguous();
  for (int64_t t = 0; t < S; ++t) {
    applyReset(reset[t].data_ptr<bool>(), h, c, h0, c0);
    if (saved) saved->h_prev[t].copy_(h), saved->c_prev[t].copy_(c);
    torch::Tensor g = gates[saved ? t : 0];
    torch::add_out(g, xp[t], b);
    addSmallMatmul(N, U, 4 * U, h.data_ptr<float>(), w_t.data_ptr<float>(), g.data_ptr<float>());
    torch::Tensor c_next = torch::empty({N, U}, options), h_next = out[t], tc = tanh_c[saved ? t : 0];
    cellForward(N, U, g.data_ptr<float>(), c.data_ptr<float>(), c_next.data_ptr<float>(), tc.data_ptr<float>(),
                h_next.data_ptr<float>());
    h = h_next, c = c_next;
  }
  return out;
}

struct FinalState {
  torch::Tensor h, c;
};

// The steps with gradient: forward by unroll(), backward through the saved gates, the weights'
// gradient one matmul over all steps.
class Recurrence : public torch::autograd::Function<Recurrence> {
 public:
  static torch::autograd::variable_list forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& xp,
                                                const torch::Tensor& w_hh, const torch::Tensor& b_hh,
                                                torch::Tensor h, torch::Tensor c, const torch::Tensor& reset,
                                                const torch::Tensor& h0, const torch::Tensor& c0,
                                                const torch::Tensor& w_t, FinalState* last) {
    Saved s;
    const torch::Tensor out = unroll(xp, h, c, reset, h0, c0, w_t, b_hh, &s);
    last->h = h, last->c = c;
    ctx->save_for_backward({w_hh});
    ctx->saved_data["h_prev"] = s.h_prev, ctx->saved_data["c_prev"] = s.c_prev;
    ctx->saved_data["gates"] = s.gates, ctx->saved_data["tanh_c"] = s.tanh_c, ctx->saved_data["reset"] = reset;
    return {out};
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grad) {
    const torch::Tensor w_hh = ctx->get_saved_variables()[0].contiguous();
    const torch::Tensor h_prev = ctx->saved_data["h_prev"].toTensor(), c_prev = ctx->saved_data["c_prev"].toTensor();
    const torch::Tensor gates = ctx->saved_data["gates"].toTensor(), tanh_c = ctx->saved_data["tanh_c"].toTensor();
    const torch::Tensor reset = ctx->saved_data["reset"].toTensor();
    const torch::Tensor d_out = grad[0].contiguous();  // [S, N, U]
    const int64_t S = gates.size(0), N = gates.size(1), U = gates.size(2) / 4;
    torch::Tensor d_gates = torch::empty_like(gates);
    torch::Tensor dh_next = torch::zeros({N, U}, gates.options()), dc = torch::zeros({N, U}, gates.options());
    for (int64_t t = S - 1; t >= 0; --t) {
      float* dg = d_gates[t].data_ptr<float>();
      cellBackward(N, U, gates[t].data_ptr<float>(), tanh_c[t].data_ptr<float>(), c_prev[t].data_ptr<float>(),
                   d_out[t].data_ptr<float>(), dh_next.data_ptr<float>(), dc.data_ptr<float>(), dg);
      dh_next.zero_();  // to the output before step t
      addSmallMatmul(N, 4 * U, U, dg, w_hh.data_ptr<float>(), dh_next.data_ptr<float>());
      const bool* r = reset[t].data_ptr<bool>();  // rows that restarted at t: no gradient before
      for (int64_t n = 0; n < N; ++n)
        if (r[n]) dh_next[n].zero_(), dc[n].zero_();
    }
    const torch::Tensor flat = d_gates.view({S * N, 4 * U});
    return {d_gates, torch::mm(flat.t(), h_prev.view({S * N, U})), flat.sum(0), torch::Tensor(), torch::Tensor(),
            torch::Tensor(), torch::Tensor(), torch::Tensor(), torch::Tensor(), torch::Tensor()};
  }
};

}  // namespace

torch::Tensor lstmRecurrence(const torch::Tensor& xp, torch::Tensor& h, torch::Tensor& c, const torch::Tensor& reset,
                             const torch::Tensor& h0, const torch::Tensor& c0, const torch::Tensor& w_hh,
                             const torch::Tensor& b_hh, int64_t grad_from, int64_t grad_until) {
  if (xp.scalar_type() != torch::kFloat32 || xp.dim() != 3 || xp.size(2) % 4 != 0)
    throw std::invalid_argument("lstmRecurrence: xp must be float32 [T, N, 4U]");
  const int64_t T = xp.size(0), N = xp.size(1);
  grad_from = std::clamp<int64_t>(grad_from, 0, T);
  grad_until = std::clamp<int64_t>(grad_until, grad_from, T);
  const torch::Tensor x = xp.contiguous();
  const torch::Tensor r = reset.defined() ? reset.to(torch::kBool).contiguous() : torch::zeros({T, N}, torch::kBool);
  const torch::Tensor start_h = h0.contiguous(), start_c = c0.contiguous();
  if (w_hh.scalar_type() != torch::kFloat32 || w_hh.dim() != 2 || w_hh.size(0) != xp.size(2) ||
      w_hh.size(1) != xp.size(2) / 4)
    throw std::invalid_argument("lstmRecurrence: w_hh must be float32 [4U, U]");
  const torch::Tensor w_t = transposed(w_hh.detach().contiguous());  // once for every step of the call
  std::vector<torch::Tensor> parts;
  auto steps = [&](int64_t t0, int64_t t1, bool grad) {
    if (t1 <= t0) return;
    const torch::Tensor xs = x.slice(0, t0, t1), rs = r.slice(0, t0, t1);
    if (grad && torch::GradMode::is_enabled() && (xs.requires_grad() || w_hh.requires_grad() || b_hh.requires_grad())) {
      FinalState last;
      parts.push_back(Recurrence::apply(xs, w_hh, b_hh, h, c, rs, start_h, start_c, w_t, &last)[0]);
      h = last.h, c = last.c;
    } else {
      parts.push_back(unroll(xs, h, c, rs, start_h, start_c, w_t, b_hh, nullptr));
    }
  };
  steps(0, grad_from, false);
  steps(grad_from, grad_until, true);
  steps(grad_until, T, false);
  return parts.size() == 1 ? parts[0] : torch::cat(parts, 0);
}

}  // namespace uav_dqn::learner

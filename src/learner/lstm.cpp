#include "learner/lstm.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace uav_dqn::learner {
namespace {

float sigmoid(float x) { return 1.0f / (1.0f + std::exp(-x)); }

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
// become the last state. With `saved`, keeps what the backward needs.
torch::Tensor unroll(const torch::Tensor& xp, torch::Tensor& h, torch::Tensor& c, const torch::Tensor& reset,
                     const torch::Tensor& h0, const torch::Tensor& c0, const torch::Tensor& w_hh,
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
  const torch::Tensor w_t = w_hh.detach().t(), b = b_hh.detach();
  h = h.detach().contiguous(), c = c.detach().contiguous();
  for (int64_t t = 0; t < S; ++t) {
    applyReset(reset[t].data_ptr<bool>(), h, c, h0, c0);
    if (saved) saved->h_prev[t].copy_(h), saved->c_prev[t].copy_(c);
    torch::Tensor g = gates[saved ? t : 0];
    torch::addmm_out(g, b, h, w_t);
    g.add_(xp[t]);
    torch::Tensor c_next = torch::empty({N, U}, options), h_next = out[t], tc = tanh_c[saved ? t : 0];
    float* gp = g.data_ptr<float>();
    const float* cp = c.data_ptr<float>();
    float *cn = c_next.data_ptr<float>(), *hn = h_next.data_ptr<float>(), *tp = tc.data_ptr<float>();
    for (int64_t n = 0; n < N; ++n) {
      float* gn = gp + n * 4 * U;
      for (int64_t u = 0; u < U; ++u) {
        const float i = sigmoid(gn[u]), f = sigmoid(gn[U + u]), gg = std::tanh(gn[2 * U + u]),
                    o = sigmoid(gn[3 * U + u]);
        gn[u] = i, gn[U + u] = f, gn[2 * U + u] = gg, gn[3 * U + u] = o;
        const int64_t k = n * U + u;
        cn[k] = f * cp[k] + i * gg;
        tp[k] = std::tanh(cn[k]);
        hn[k] = o * tp[k];
      }
    }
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
                                                const torch::Tensor& h0, const torch::Tensor& c0, FinalState* last) {
    Saved s;
    const torch::Tensor out = unroll(xp, h, c, reset, h0, c0, w_hh, b_hh, &s);
    last->h = h, last->c = c;
    ctx->save_for_backward({w_hh});
    ctx->saved_data["h_prev"] = s.h_prev, ctx->saved_data["c_prev"] = s.c_prev;
    ctx->saved_data["gates"] = s.gates, ctx->saved_data["tanh_c"] = s.tanh_c, ctx->saved_data["reset"] = reset;
    return {out};
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grad) {
    const torch::Tensor w_hh = ctx->get_saved_variables()[0];
    const torch::Tensor h_prev = ctx->saved_data["h_prev"].toTensor(), c_prev = ctx->saved_data["c_prev"].toTensor();
    const torch::Tensor gates = ctx->saved_data["gates"].toTensor(), tanh_c = ctx->saved_data["tanh_c"].toTensor();
    const torch::Tensor reset = ctx->saved_data["reset"].toTensor();
    const torch::Tensor d_out = grad[0].contiguous();  // [S, N, U]
    const int64_t S = gates.size(0), N = gates.size(1), U = gates.size(2) / 4;
    torch::Tensor d_gates = torch::empty_like(gates);
    torch::Tensor dh_next = torch::zeros({N, U}, gates.options()), dc = torch::zeros({N, U}, gates.options());
    for (int64_t t = S - 1; t >= 0; --t) {
      const float *g = gates[t].data_ptr<float>(), *tc = tanh_c[t].data_ptr<float>(), *cp = c_prev[t].data_ptr<float>();
      const float *dout = d_out[t].data_ptr<float>(), *dhn = dh_next.data_ptr<float>();
      float *dg = d_gates[t].data_ptr<float>(), *dcp = dc.data_ptr<float>();
      for (int64_t n = 0; n < N; ++n)
        for (int64_t u = 0; u < U; ++u) {
          const int64_t k = n * U + u, q = n * 4 * U + u;
          const float i = g[q], f = g[q + U], gg = g[q + 2 * U], o = g[q + 3 * U];
          const float dh = dout[k] + dhn[k];
          const float dcell = dcp[k] + dh * o * (1 - tc[k] * tc[k]);
          dg[q] = dcell * gg * i * (1 - i);
          dg[q + U] = dcell * cp[k] * f * (1 - f);
          dg[q + 2 * U] = dcell * i * (1 - gg * gg);
          dg[q + 3 * U] = dh * tc[k] * o * (1 - o);
          dcp[k] = dcell * f;  // to the cell state before step t
        }
      dh_next = torch::mm(d_gates[t], w_hh);  // to the output before step t
      const bool* r = reset[t].data_ptr<bool>();  // rows that restarted at t: no gradient before
      for (int64_t n = 0; n < N; ++n)
        if (r[n]) dh_next[n].zero_(), dc[n].zero_();
    }
    const torch::Tensor flat = d_gates.view({S * N, 4 * U});
    return {d_gates, torch::mm(flat.t(), h_prev.view({S * N, U})), flat.sum(0), torch::Tensor(), torch::Tensor(),
            torch::Tensor(), torch::Tensor(), torch::Tensor(), torch::Tensor()};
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
  std::vector<torch::Tensor> parts;
  auto steps = [&](int64_t t0, int64_t t1, bool grad) {
    if (t1 <= t0) return;
    const torch::Tensor xs = x.slice(0, t0, t1), rs = r.slice(0, t0, t1);
    if (grad && torch::GradMode::is_enabled() && (xs.requires_grad() || w_hh.requires_grad() || b_hh.requires_grad())) {
      FinalState last;
      parts.push_back(Recurrence::apply(xs, w_hh, b_hh, h, c, rs, start_h, start_c, &last)[0]);
      h = last.h, c = last.c;
    } else {
      parts.push_back(unroll(xs, h, c, rs, start_h, start_c, w_hh, b_hh, nullptr));
    }
  };
  steps(0, grad_from, false);
  steps(grad_from, grad_until, true);
  steps(grad_until, T, false);
  return parts.size() == 1 ? parts[0] : torch::cat(parts, 0);
}

}  // namespace uav_dqn::learner

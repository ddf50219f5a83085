#include "learner/adam.h"

#include <ATen/Parallel.h>

#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

namespace uav_dqn::learner {
namespace {

// t in the memory layout of p (the moments of a loaded checkpoint are contiguous, a convolution's
// weight is channels-last).
torch::Tensor inLayoutOf(const torch::Tensor& p, const torch::Tensor& t) {
  if (t.scalar_type() == torch::kFloat32 && t.strides() == p.strides()) return t;
  return torch::empty_like(p).copy_(t);
}

}  // namespace

void adamStep(torch::optim::Adam& adam) {
  torch::NoGradGuard no_grad;
  for (auto& group : adam.param_groups()) {
    const auto& o = static_cast<const torch::optim::AdamOptions&>(group.options());
    if (o.amsgrad()) throw std::invalid_argument("adamStep: amsgrad is not supported");
    const double beta1 = std::get<0>(o.betas()), beta2 = std::get<1>(o.betas());
    for (const torch::Tensor& p : group.params()) {
      if (!p.grad().defined()) continue;
      if (p.scalar_type() != torch::kFloat32 || !p.is_non_overlapping_and_dense())
        throw std::invalid_argument("adamStep: parameters must be dense float32 tensors");
      auto& slot = adam.state()[c10::guts::to_string(p.unsafeGetTensorImpl())];
      if (!slot) {  // as Adam::step starts a parameter's state
        auto fresh = std::make_unique<torch::optim::AdamParamState>();
        fresh->step(0);
        fresh->exp_avg(torch::zeros_like(p, torch::MemoryFormat::Preserve));
        fresh->exp_avg_sq(torch::zeros_like(p, torch::MemoryFormat::Preserve));
        slot = std::move(fresh);
      }
      auto& s = static_cast<torch::optim::AdamParamState&>(*slot);
      s.exp_avg(inLayoutOf(p, s.exp_avg()));
      s.exp_avg_sq(inLayoutOf(p, s.exp_avg_sq()));
      torch::Tensor g = inLayoutOf(p, p.grad());
      if (o.weight_decay() != 0) g = g.add(p, o.weight_decay());
      s.step(s.step() + 1);
      const double bias1 = 1 - std::pow(beta1, static_cast<double>(s.step()));
      const double bias2 = 1 - std::pow(beta2, static_cast<double>(s.step()));
      const float b1 = static_cast<float>(beta1), b2 = static_cast<float>(beta2);
      const float a1 = static_cast<float>(1 - beta1), a2 = static_cast<float>(1 - beta2);
      const float sqrt_bias2 = static_cast<float>(std::sqrt(bias2)), eps = static_cast<float>(o.eps());
      const float neg_step = static_cast<float>(-o.lr() / bias1);
      float* __restrict pw = p.data_ptr<float>();
      const float* __restrict gw = g.data_ptr<float>();
      float* __restrict m = s.exp_avg().data_ptr<float>();
      float* __restrict v = s.exp_avg_sq().data_ptr<float>();
      at::parallel_for(0, p.numel(), 1 << 15, [&](int64_t begin, int64_t end) {
        for (int64_t i = begin; i < end; ++i) {
          const float gi = gw[i];
          const float mi = m[i] * b1 + a1 * gi;
          const float vi = v[i] * b2 + a2 * (gi * gi);
          m[i] = mi, v[i] = vi;
          pw[i] += neg_step * (mi / (std::sqrt(vi) / sqrt_bias2 + eps));
        }
      });
    }
  }
}

}  // namespace uav_dqn::learner

// What the learner's acting and training API shares with its callers without the network's modules
// (learner/network.h, which needs <torch/torch.h>: about 28 s of compile time in every file that
// includes it): the LSTM state, on ATen's tensor alone, and the arithmetic precision with the CPU
// facts behind it.
#pragma once

#include <string>

#include <ATen/core/Tensor.h>

namespace uav_dqn::learner {

// The LSTM state, [1, batch, lstm_units] each; undefined tensors mean zeros.
struct RecurrentState {
  at::Tensor h, c;
  bool defined() const { return h.defined() && c.defined(); }
};

enum class Precision { kFloat32, kBFloat16 };

// Whether this CPU has bfloat16 matrix units (AMX-BF16 or AVX512-BF16), read from cpuid at run time.
bool cpuHasBf16MatrixUnits();
// The OpenBLAS core ("Haswell", "SkylakeX", ...) LibTorch's float32 matrix products run on (chosen
// by OpenBLAS, or by OPENBLAS_CORETYPE), "" where the BLAS is not OpenBLAS.
std::string blasCore();
// "auto" (bfloat16 only where cpuHasBf16MatrixUnits()), "float32" or "bfloat16"; throws ConfigError.
Precision resolvePrecision(const std::string& setting);
const char* precisionName(Precision p);

}  // namespace uav_dqn::learner
